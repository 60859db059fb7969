#include "option_flags.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "ogskel/options/option_table.h"

namespace ogskel::cli {
namespace {

using options::OptionInfo;
using options::OptionTable;
using options::OptionType;

constexpr const char* kShortK = "k";

std::string SpecName(const OptionInfo& info) { return options::FlagName(info).substr(2); }

}  // namespace

std::vector<OptionSpec> CoreOptionSpecs() {
  std::vector<OptionSpec> specs;
  for (const OptionInfo& info : OptionTable()) {
    if (info.cli_custom) continue;
    const bool is_bool = info.type == OptionType::kBool;
    specs.push_back({SpecName(info), 0, !is_bool, is_bool});
  }
  specs.push_back({kShortK, 0, true});
  return specs;
}

std::string CoreOptionHelp() {
  std::string out;
  const SkeletonizeOptions defaults;
  for (const OptionInfo& info : OptionTable()) {
    if (info.cli_custom) continue;
    std::string flag = options::FlagName(info);
    switch (info.type) {
      case OptionType::kBool: absl::StrAppend(&flag, "[=B]"); break;
      case OptionType::kDouble: absl::StrAppend(&flag, " X"); break;
      default: absl::StrAppend(&flag, " N"); break;
    }
    absl::StrAppend(&out, absl::StrFormat("  %-36s %s (default %s)\n", flag,
                                          std::string(info.doc),
                                          options::FormatValue(info, defaults)));
  }
  absl::StrAppend(&out, absl::StrFormat("  %-36s %s\n", "--k N", "the same as --octree-max-points-per-leaf (the paper's K, with --raw)"));
  return out;
}

absl::StatusOr<SkeletonizeOptions> CoreOptionsFromArgs(const Args& args) {
  SkeletonizeOptions out;
  for (const OptionInfo& info : OptionTable()) {
    if (info.cli_custom) continue;
    std::optional<std::string> text = args.Value(SpecName(info));
    std::string flag = options::FlagName(info);
    if (info.path == "octree.max_points_per_leaf" && args.Has(kShortK)) {
      if (text) return absl::InvalidArgumentError("give --k or --octree-max-points-per-leaf, not both");
      text = args.Value(kShortK);
      flag = "--k";
    }
    if (!text) continue;
    if (absl::Status s = options::SetFromText(info, *text, &out); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(flag, ": ", s.message()));
    }
  }
  if (absl::Status s = options::ValidateNamed(
          out, [&](const OptionInfo& info) {
            if (info.path == "octree.max_points_per_leaf" && args.Has(kShortK)) return std::string("--k");
            return options::FlagName(info);
          });
      !s.ok()) {
    return s;
  }
  return out;
}

}  // namespace ogskel::cli
