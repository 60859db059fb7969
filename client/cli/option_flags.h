// option_flags.h: the core's options as `ogskel skeletonize` flags, one per
// entry of the option table (ogskel/options/option_table.h): --slab-width
// for slab_width, and so on. Nothing here names an option: a new entry in
// the table is a new flag.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "args.h"
#include "ogskel/core/skeletonize.h"

namespace ogskel::cli {

// The flags' specs: bools are switches that take an inline value
// (`--recenter=false`), the others take a value. Also `--k`, the short name
// of --max-points-per-leaf.
std::vector<OptionSpec> CoreOptionSpecs();

// The help lines of those flags, with each default as SkeletonizeOptions{}
// has it.
std::string CoreOptionHelp();

// CoreOptionsFromArgs sets every option given on the command line and
// validates the whole set the one way (options::ValidateNamed): errors name
// the flag ("--slab-width: slab_width must be in [0.25, 100], got 0.1").
absl::StatusOr<SkeletonizeOptions> CoreOptionsFromArgs(const Args& args);

}  // namespace ogskel::cli
