// output_plan.h: where `ogskel skeletonize` writes each input's skeleton, and
// the checks that keep it from writing over its own inputs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ogskel/formats/skeleton_io.h"

namespace ogskel::cli {

struct OutputPlan {
  std::vector<std::string> outputs;  // one per input
  std::vector<io::SkeletonFormat> formats;
  std::optional<std::string> directory;  // -o DIR, created if missing
  std::optional<std::string> labels, labels_ply;
};

// PlanOutputs decides the outputs: -o FILE for one input; -o DIR (several
// inputs, an existing directory or a trailing '/') gets DIR/<stem>.skeleton.<ext>;
// no -o gives INPUT with .skeleton.<ext> ("-" for standard input). Usage
// errors (InvalidArgument): several inputs without -o DIR, --labels or
// --labels-ply with several inputs, "-" among several inputs, two inputs
// writing the same file, an unknown --format, and any output (skeleton or
// labels) that is one of the inputs or another output (issue: `-o same.ply`
// used to overwrite the input).
absl::StatusOr<OutputPlan> PlanOutputs(const std::vector<std::string>& inputs,
                                       const std::optional<std::string>& output,
                                       const std::optional<std::string>& format,
                                       const std::optional<std::string>& labels,
                                       const std::optional<std::string>& labels_ply);

// CreateOutputDirectory makes plan.directory (and its parents) if needed;
// the error names it.
absl::Status CreateOutputDirectory(const OutputPlan& plan);

// OutputsExist: the skeleton file of input i exists, and so do the labels
// files when asked for (--skip-existing).
bool OutputsExist(const OutputPlan& plan, std::size_t i);

// SameFile: whether two paths name one file: the same existing file (also
// through links) or the same normalised path. "-" is never a file.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace ogskel::cli
