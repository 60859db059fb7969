#include "output_plan.h"

#include <filesystem>
#include <set>

#include "absl/strings/str_cat.h"

namespace ogskel::cli {
namespace {

namespace fs = std::filesystem;

const char* ExtensionOf(io::SkeletonFormat format) {
  switch (format) {
    case io::SkeletonFormat::kPly: return "ply";
    case io::SkeletonFormat::kObj: return "obj";
    case io::SkeletonFormat::kSwc: return "swc";
    default: return "json";
  }
}

}  // namespace

bool SameFile(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return false;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return pa == pb;
}

absl::StatusOr<OutputPlan> PlanOutputs(const std::vector<std::string>& inputs,
                                       const std::optional<std::string>& output,
                                       const std::optional<std::string>& format_name,
                                       const std::optional<std::string>& labels,
                                       const std::optional<std::string>& labels_ply) {
  OutputPlan plan;
  plan.labels = labels;
  plan.labels_ply = labels_ply;
  std::optional<io::SkeletonFormat> format;
  if (format_name) {
    auto parsed = io::ParseSkeletonFormat(*format_name);
    if (!parsed.ok() || *parsed == io::SkeletonFormat::kAuto)
      return absl::InvalidArgumentError(
          absl::StrCat("unknown --format '", *format_name, "' (expected json, ply, obj or swc)"));
    format = *parsed;
  }
  std::error_code ec;
  if (inputs.size() > 1) {
    if (!output) return absl::InvalidArgumentError("several inputs need -o DIR");
    if (labels) return absl::InvalidArgumentError("--labels takes one input only");
    if (labels_ply) return absl::InvalidArgumentError("--labels-ply takes one input only");
    for (const std::string& in : inputs) {
      if (in == "-") return absl::InvalidArgumentError("standard input (-) must be the only input");
    }
  }
  const bool to_dir = output && *output != "-" &&
                      (inputs.size() > 1 || fs::is_directory(*output, ec) || output->back() == '/');
  if (to_dir) {
    if (fs::exists(*output, ec) && !fs::is_directory(*output, ec))
      return absl::InvalidArgumentError(
          absl::StrCat("-o ", *output, ": not a directory (several inputs need -o DIR)"));
    const io::SkeletonFormat f = format.value_or(io::SkeletonFormat::kJson);
    std::set<std::string> seen;
    for (const std::string& in : inputs) {
      const std::string out =
          (fs::path(*output) / (fs::path(in).stem().string() + ".skeleton." + ExtensionOf(f))).string();
      if (!seen.insert(out).second)
        return absl::InvalidArgumentError(absl::StrCat("two inputs would both write ", out));
      plan.outputs.push_back(out);
      plan.formats.push_back(f);
    }
    plan.directory = *output;
  } else if (output) {
    io::SkeletonFormat f = io::SkeletonFormat::kJson;
    if (format) {
      f = *format;
    } else if (*output != "-") {
      auto from_path = io::SkeletonFormatFromPath(*output);
      if (!from_path.ok())
        return absl::InvalidArgumentError(absl::StrCat(
            "cannot tell the skeleton format of '", *output,
            "' from its extension; use --format json|ply|obj|swc"));
      f = *from_path;
    }
    plan.outputs.push_back(*output);
    plan.formats.push_back(f);
  } else {
    const io::SkeletonFormat f = format.value_or(io::SkeletonFormat::kJson);
    plan.outputs.push_back(inputs[0] == "-" ? "-"
                                            : fs::path(inputs[0])
                                                  .replace_extension(std::string(".skeleton.") +
                                                                     ExtensionOf(f))
                                                  .string());
    plan.formats.push_back(f);
  }

  // No output may be an input, or another output.
  std::vector<std::pair<std::string, std::string>> written;  // flag, path
  for (const std::string& out : plan.outputs) written.emplace_back("-o", out);
  if (labels) written.emplace_back("--labels", *labels);
  if (labels_ply) written.emplace_back("--labels-ply", *labels_ply);
  for (const auto& [flag, path] : written) {
    for (const std::string& in : inputs) {
      if (SameFile(path, in)) {
        return absl::InvalidArgumentError(absl::StrCat(
            flag == "-o" ? "the output " : absl::StrCat(flag, " "), path,
            " is the input file ", in, "; refusing to overwrite it (choose another output)"));
      }
    }
  }
  for (std::size_t a = 0; a < written.size(); ++a) {
    for (std::size_t b = a + 1; b < written.size(); ++b) {
      if (written[a].second == "-" && written[b].second == "-") {
        return absl::InvalidArgumentError(absl::StrCat(written[a].first, " and ", written[b].first,
                                                       " cannot both write standard output"));
      }
      if (SameFile(written[a].second, written[b].second)) {
        return absl::InvalidArgumentError(absl::StrCat(written[a].first, " and ", written[b].first,
                                                       " both name ", written[b].second));
      }
    }
  }
  return plan;
}

absl::Status CreateOutputDirectory(const OutputPlan& plan) {
  if (!plan.directory) return absl::OkStatus();
  std::error_code ec;
  if (fs::is_directory(*plan.directory, ec)) return absl::OkStatus();
  fs::create_directories(*plan.directory, ec);
  if (ec) {
    return absl::UnavailableError(
        absl::StrCat(*plan.directory, ": cannot create directory: ", ec.message()));
  }
  return absl::OkStatus();
}

bool OutputsExist(const OutputPlan& plan, std::size_t i) {
  std::error_code ec;
  if (plan.outputs[i] == "-" || !fs::exists(plan.outputs[i], ec)) return false;
  if (plan.labels && !fs::exists(*plan.labels, ec)) return false;
  if (plan.labels_ply && !fs::exists(*plan.labels_ply, ec)) return false;
  return true;
}

}  // namespace ogskel::cli
