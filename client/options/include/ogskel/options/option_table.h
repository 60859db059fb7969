// ogskel/options/option_table.h: every field of ogskel::SkeletonizeOptions,
// described once, for the surfaces that set options by name: the CLI's flags,
// the JobOptions fields of the wire format (convert.cpp, by protobuf
// reflection) and the Python package's keyword arguments.
//
// The core owns the defaults (SkeletonizeOptions{}) and the valid ranges
// (ValidateOptions); this table only says how each field is named, typed and
// explained, so that none of them is written twice. Adding a core option:
// one entry in option_table.cpp and one field in skeletonizer.proto
// (tests/options checks that both are there).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel::options {

enum class OptionType { kBool, kUint32, kInt, kDouble };

// A value as the loosely typed surfaces give it: Python's bool, int, float or
// str, a protobuf scalar.
using OptionValue = std::variant<bool, std::int64_t, double, std::string>;

// The field, reached through the stage struct that holds it (options are
// nested: options.reeb.slab_width). Made by OGSKEL_OPTION_FIELD.
template <typename T>
using OptionAccessor = T* (*)(SkeletonizeOptions&);
using OptionField = std::variant<OptionAccessor<bool>, OptionAccessor<std::uint32_t>, OptionAccessor<int>,
                                 OptionAccessor<double>>;

struct OptionInfo {
  // The field's path in SkeletonizeOptions ("reeb.slab_width"), as the
  // core's ValidateOptions names it.
  std::string_view path;
  // The flat name: the path with '_' for '.' ("reeb_slab_width"), Python's
  // keyword; the CLI flag is "--reeb-slab-width".
  std::string_view name;
  OptionType type;
  OptionField field;
  std::string_view doc;  // one line for --help and Python's docs
  // The JobOptions field, when its name differs from `name`.
  std::string_view proto_name = {};
  // The CLI sets it with a flag of its own (compute_labels: --labels FILE),
  // not with the generic --NAME.
  bool cli_custom = false;
};

// Every option, in SkeletonizeOptions' declaration order.
const std::vector<OptionInfo>& OptionTable();

// OGSKEL_OPTION_FIELD(reeb.slab_width): the accessor of that field.
#define OGSKEL_OPTION_FIELD(path) (+[](::ogskel::SkeletonizeOptions& o) { return &o.path; })

// FindOption looks an option up by its flat name or its path; '-' and '_'
// are the same ("reeb-slab-width" and "reeb.slab_width" find reeb_slab_width).
// nullptr when there is none.
const OptionInfo* FindOption(std::string_view name);

// The CLI flag ("--reeb-slab-width") and the JobOptions field ("reeb_slab_width").
std::string FlagName(const OptionInfo& info);
std::string_view ProtoFieldName(const OptionInfo& info);

// SetFromText parses the CLI's text for `info` ("1.5", "true"; a bare bool
// flag passes "true"). InvalidArgument saying what was expected,
// without the option's name (callers prefix it). The range is not checked
// here: see ValidateNamed.
absl::Status SetFromText(const OptionInfo& info, std::string_view text, SkeletonizeOptions* options);

// SetValue stores a loosely typed value: bool for kBool; a whole number (or
// a double holding one) in the type's range for kUint32 / kInt; any number
// for kDouble. InvalidArgument otherwise, without the name.
absl::Status SetValue(const OptionInfo& info, const OptionValue& value, SkeletonizeOptions* options);

// GetValue reads the field; FormatValue as text.
OptionValue GetValue(const OptionInfo& info, const SkeletonizeOptions& options);
std::string FormatValue(const OptionInfo& info, const SkeletonizeOptions& options);

// IsDefault: whether the field has the value of SkeletonizeOptions{}.
bool IsDefault(const OptionInfo& info, const SkeletonizeOptions& options);

// ValidateNamed is the one validation of a complete set of options: the
// core's ValidateOptions, with the option it names shown as `name_of` gives
// it ("--reeb-slab-width: reeb.slab_width must be in [1, 100], got 0.1"). The
// core's message is kept as it is when it names no option of the table.
absl::Status ValidateNamed(const SkeletonizeOptions& options,
                           const std::function<std::string(const OptionInfo&)>& name_of);

}  // namespace ogskel::options
