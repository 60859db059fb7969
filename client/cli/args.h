// args.h: a small strict option parser for the ogskel commands.
//
// Accepted: `--name value`, `--name=value`, `-x value`, `-xvalue` for options
// that take a value; `--name`, `-x` for switches (`--name=value` too for
// switches with inline_value); `--` ends the options. In long names '_' and
// '-' are the same (`--slab_width` is `--slab-width`). Unknown
// options, a missing value, a value given to a switch and an option given
// twice are errors (the caller reports them as usage errors, exit code 2).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace ogskel::cli {

struct OptionSpec {
  std::string name;      // long name without the dashes, e.g. "output"
  char short_name = 0;   // e.g. 'o'; 0 for none
  bool takes_value = false;
  // A switch that may also be given a value inline: `--recenter` is "true",
  // `--recenter=false` is "false" (never the next word, which stays a
  // positional argument; a next word of exactly `true` or `false` is an error
  // that says to write it after '=').
  bool inline_value = false;
};

class Args {
 public:
  static absl::StatusOr<Args> Parse(const std::vector<OptionSpec>& specs,
                                    const std::vector<std::string>& argv);

  bool Has(std::string_view name) const { return values_.count(std::string(name)) > 0; }
  // The value of an option that takes one; nullopt when absent.
  std::optional<std::string> Value(std::string_view name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

  // Typed accessors: `fallback` when absent, InvalidArgument naming the option
  // when the value is malformed or outside [min, max].
  absl::StatusOr<std::uint64_t> GetUint(std::string_view name, std::uint64_t fallback,
                                        std::uint64_t min, std::uint64_t max) const;
  absl::StatusOr<double> GetDouble(std::string_view name, double fallback, double min,
                                   double max) const;

 private:
  std::map<std::string, std::string, std::less<>> values_;  // switches map to ""
  std::vector<std::string> positionals_;
};

// Strict number parsing (whole string, no sign for unsigned, finite doubles).
std::optional<std::uint64_t> ParseUint(std::string_view text);
std::optional<double> ParseDouble(std::string_view text);

}  // namespace ogskel::cli
