#include "ogskel/options/option_table.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace ogskel::options {
namespace {

using O = SkeletonizeOptions;

std::string Normalized(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    if (c == '-') c = '_';
  }
  return out;
}

absl::string_view View(std::string_view s) { return absl::string_view(s.data(), s.size()); }

template <typename T>
bool ParseWhole(std::string_view text, T* out) {
  if (text.empty() || text.front() == '+') return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

std::string ChoiceList(const OptionInfo& info) {
  std::vector<absl::string_view> names;
  for (std::string_view c : info.choices) names.push_back(View(c));
  return absl::StrJoin(names, ", ");
}

}  // namespace

// One entry per SkeletonizeOptions field, in declaration order. The docs are
// short: the header (core/include/ogskel/core/skeletonize.h) has the full
// explanation, the defaults and the ranges.
const std::vector<OptionInfo>& OptionTable() {
  static const std::vector<OptionInfo> table = {
      {"max_points_per_leaf", OptionType::kUint32, &O::max_points_per_leaf,
       "K, the most points per octree leaf; 0 = ceil(sqrt(N))"},
      {"max_depth", OptionType::kInt, &O::max_depth, "deepest octree level (root = 0)"},
      {"degenerate_floor", OptionType::kDouble, &O::degenerate_floor,
       "floor of a cell's spread, in cell widths (0 = none)"},
      {"reduction", OptionType::kEnum, &O::reduction,
       "graph reduction: geodesic_slabs, or the paper's ev_pairs",
       {"geodesic_slabs", "ev_pairs"}},
      {"slab_width", OptionType::kDouble, &O::slab_width,
       "slab thickness, in median leaf widths"},
      {"local_slab_width", OptionType::kDouble, &O::local_slab_width,
       "second slab pass, in local branch radii (0 = off)"},
      {"raw", OptionType::kBool, &O::raw, "the paper's plain output: no re-centring or clean-up"},
      {"recenter", OptionType::kBool, &O::recenter, "re-centre nodes on the local axis"},
      {"remove_stray_points", OptionType::kBool, &O::remove_stray_points,
       "drop stray points before the octree"},
      {"stray_min_neighbors", OptionType::kUint32, &O::stray_min_neighbors,
       "fewest neighbours of a kept point; 0 = max(4, K / 8)"},
      {"spur_length", OptionType::kDouble, &O::spur_length,
       "remove spurs shorter than this many junction radii (0 = off)"},
      {"spur_min_weight", OptionType::kDouble, &O::spur_min_weight,
       "remove spurs lighter than this fraction of the mean node weight"},
      {"bridge_gap", OptionType::kDouble, &O::bridge_gap,
       "join components this close, in median leaf widths (0 = off)"},
      {"min_component_fraction", OptionType::kDouble, &O::min_component_fraction,
       "drop components holding less than this fraction of the points"},
      {"long_edge_factor", OptionType::kDouble, &O::long_edge_factor,
       "cut edges longer than this times their nodes' spreads (0 = off)"},
      {"loop_collapse", OptionType::kDouble, &O::loop_collapse,
       "collapse loops shorter than this many mean radii (0 = off)"},
      {"node_spacing", OptionType::kDouble, &O::node_spacing,
       "node spacing along branches, in median leaf widths (0 = one per piece)"},
      {"smoothing_iterations", OptionType::kInt, &O::smoothing_iterations,
       "Laplacian smoothing passes of node positions"},
      {"compute_labels", OptionType::kBool, &O::compute_labels,
       "label each point with the node that absorbed it", {}, "return_labels", true},
  };
  return table;
}

const OptionInfo* FindOption(std::string_view name) {
  const std::string wanted = Normalized(name);
  for (const OptionInfo& info : OptionTable()) {
    if (info.name == wanted) return &info;
  }
  return nullptr;
}

std::string FlagName(const OptionInfo& info) {
  std::string flag = "--" + std::string(info.name);
  for (char& c : flag) {
    if (c == '_') c = '-';
  }
  return flag;
}

std::string_view ProtoFieldName(const OptionInfo& info) {
  return info.proto_name.empty() ? info.name : info.proto_name;
}

absl::Status SetFromText(const OptionInfo& info, std::string_view text, SkeletonizeOptions* options) {
  switch (info.type) {
    case OptionType::kBool:
      if (text == "true" || text == "1") return SetValue(info, true, options);
      if (text == "false" || text == "0") return SetValue(info, false, options);
      return absl::InvalidArgumentError(
          absl::StrCat("invalid value '", View(text), "' (expected true or false)"));
    case OptionType::kUint32:
    case OptionType::kInt: {
      std::int64_t v = 0;
      if (!ParseWhole(text, &v)) {
        return absl::InvalidArgumentError(
            absl::StrCat("invalid value '", View(text), "' (expected a whole number)"));
      }
      return SetValue(info, v, options);
    }
    case OptionType::kDouble: {
      double v = 0;
      if (!ParseWhole(text, &v) || !std::isfinite(v)) {
        return absl::InvalidArgumentError(
            absl::StrCat("invalid value '", View(text), "' (expected a number)"));
      }
      return SetValue(info, v, options);
    }
    case OptionType::kEnum:
      return SetValue(info, std::string(text), options);
  }
  return absl::InternalError("unknown option type");
}

absl::Status SetValue(const OptionInfo& info, const OptionValue& value, SkeletonizeOptions* options) {
  // A whole number from an integer, or from a double holding one exactly.
  auto whole = [&](std::int64_t lo, std::int64_t hi, std::int64_t* out) -> absl::Status {
    if (const auto* i = std::get_if<std::int64_t>(&value)) {
      *out = *i;
    } else if (const auto* d = std::get_if<double>(&value);
               d != nullptr && std::isfinite(*d) && std::trunc(*d) == *d && std::fabs(*d) < 9e18) {
      *out = static_cast<std::int64_t>(*d);
    } else {
      return absl::InvalidArgumentError("expected a whole number");
    }
    if (*out < lo || *out > hi) {
      return absl::InvalidArgumentError(
          absl::StrCat(*out, " does not fit (expected ", lo, " .. ", hi, ")"));
    }
    return absl::OkStatus();
  };
  switch (info.type) {
    case OptionType::kBool:
      if (!std::holds_alternative<bool>(value)) {
        return absl::InvalidArgumentError("expected true or false");
      }
      options->*std::get<bool O::*>(info.field) = std::get<bool>(value);
      return absl::OkStatus();
    case OptionType::kUint32: {
      std::int64_t v = 0;
      if (absl::Status s = whole(0, std::numeric_limits<std::uint32_t>::max(), &v); !s.ok()) return s;
      options->*std::get<std::uint32_t O::*>(info.field) = static_cast<std::uint32_t>(v);
      return absl::OkStatus();
    }
    case OptionType::kInt: {
      std::int64_t v = 0;
      if (absl::Status s = whole(std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), &v);
          !s.ok()) {
        return s;
      }
      options->*std::get<int O::*>(info.field) = static_cast<int>(v);
      return absl::OkStatus();
    }
    case OptionType::kDouble: {
      double v = 0;
      if (const auto* d = std::get_if<double>(&value)) {
        v = *d;
      } else if (const auto* i = std::get_if<std::int64_t>(&value)) {
        v = static_cast<double>(*i);
      } else {
        return absl::InvalidArgumentError("expected a number");
      }
      if (!std::isfinite(v)) return absl::InvalidArgumentError("expected a finite number");
      options->*std::get<double O::*>(info.field) = v;
      return absl::OkStatus();
    }
    case OptionType::kEnum: {
      std::int64_t index = -1;
      if (const auto* s = std::get_if<std::string>(&value)) {
        for (std::size_t i = 0; i < info.choices.size(); ++i) {
          if (info.choices[i] == *s) index = static_cast<std::int64_t>(i);
        }
        if (index < 0) {
          return absl::InvalidArgumentError(
              absl::StrCat("invalid value '", *s, "' (expected one of ", ChoiceList(info), ")"));
        }
      } else if (const auto* i = std::get_if<std::int64_t>(&value);
                 i != nullptr && *i >= 0 && *i < static_cast<std::int64_t>(info.choices.size())) {
        index = *i;
      } else {
        return absl::InvalidArgumentError(absl::StrCat("expected one of ", ChoiceList(info)));
      }
      options->*std::get<O::Reduction O::*>(info.field) = static_cast<O::Reduction>(index);
      return absl::OkStatus();
    }
  }
  return absl::InternalError("unknown option type");
}

OptionValue GetValue(const OptionInfo& info, const SkeletonizeOptions& options) {
  switch (info.type) {
    case OptionType::kBool: return options.*std::get<bool O::*>(info.field);
    case OptionType::kUint32:
      return static_cast<std::int64_t>(options.*std::get<std::uint32_t O::*>(info.field));
    case OptionType::kInt: return static_cast<std::int64_t>(options.*std::get<int O::*>(info.field));
    case OptionType::kDouble: return options.*std::get<double O::*>(info.field);
    case OptionType::kEnum: {
      const auto index = static_cast<std::size_t>(options.*std::get<O::Reduction O::*>(info.field));
      return index < info.choices.size() ? std::string(info.choices[index]) : std::to_string(index);
    }
  }
  return false;
}

std::string FormatValue(const OptionInfo& info, const SkeletonizeOptions& options) {
  const OptionValue v = GetValue(info, options);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) {
    char buf[32];  // the shortest text that reads back to the same double
    const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), *d);
    return ec == std::errc() ? std::string(buf, end) : absl::StrCat(*d);
  }
  return std::get<std::string>(v);
}

bool IsDefault(const OptionInfo& info, const SkeletonizeOptions& options) {
  return GetValue(info, options) == GetValue(info, SkeletonizeOptions{});
}

absl::Status ValidateNamed(const SkeletonizeOptions& options,
                           const std::function<std::string(const OptionInfo&)>& name_of) {
  absl::Status status = ValidateOptions(options);
  if (status.ok()) return status;
  // The core's messages start with the field's name ("slab_width must ...").
  const std::string_view message(status.message().data(), status.message().size());
  const OptionInfo* named = nullptr;
  for (const OptionInfo& info : OptionTable()) {
    if (message.substr(0, info.name.size()) == info.name &&
        (message.size() == info.name.size() || message[info.name.size()] == ' ')) {
      if (named == nullptr || info.name.size() > named->name.size()) named = &info;
    }
  }
  if (named == nullptr) return status;
  return absl::InvalidArgumentError(absl::StrCat(name_of(*named), ": ", View(message)));
}

}  // namespace ogskel::options
