#include "ogskel/options/option_table.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace ogskel::options {
namespace {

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

}  // namespace

// One entry per field of SkeletonizeOptions and of its stage structs, in
// declaration order. The docs are short: the stage headers
// (core/include/ogskel/core/*.h) have the full explanation, the defaults and
// the ranges.
const std::vector<OptionInfo>& OptionTable() {
  static const std::vector<OptionInfo> table = {
      {"raw", "raw", OptionType::kBool, OGSKEL_OPTION_FIELD(raw),
       "the paper's method exactly (octree, Eq. 2.2, E/V reduction); the other stages are not used"},
      {"octree.max_points_per_leaf", "octree_max_points_per_leaf", OptionType::kUint32,
       OGSKEL_OPTION_FIELD(octree.max_points_per_leaf), "raw: K, the most points per octree leaf; 0 = ceil(sqrt(N))",
       "max_points_per_leaf"},
      {"octree.max_depth", "octree_max_depth", OptionType::kInt, OGSKEL_OPTION_FIELD(octree.max_depth),
       "raw: deepest octree level (root = 0)"},
      {"octree_graph.degenerate_floor", "octree_graph_degenerate_floor", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(octree_graph.degenerate_floor), "raw: floor of a cell's spread in Eq. 2.2, in cell widths"},
      {"sampling.max_working_points", "sampling_max_working_points", OptionType::kUint32,
       OGSKEL_OPTION_FIELD(sampling.max_working_points), "clouds of up to this many distinct points are used whole"},
      {"sampling.reduced_working_points", "sampling_reduced_working_points", OptionType::kUint32,
       OGSKEL_OPTION_FIELD(sampling.reduced_working_points), "larger clouds are reduced to this many samples"},
      {"neighbors.spacing_neighbors", "neighbors_spacing_neighbors", OptionType::kInt,
       OGSKEL_OPTION_FIELD(neighbors.spacing_neighbors), "the spacing is the distance to this nearest sample"},
      {"neighbors.edge_radius", "neighbors_edge_radius", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(neighbors.edge_radius), "samples closer than this many spacings are neighbours"},
      {"neighbors.stray_factor", "neighbors_stray_factor", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(neighbors.stray_factor), "drop samples whose spacing exceeds this many median spacings (0 = keep)"},
      {"neighbors.local_stray_factor", "neighbors_local_stray_factor", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(neighbors.local_stray_factor),
       "drop samples whose spacing exceeds this many times their nearest samples' median spacing (0 = keep)"},
      {"reeb.slab_width", "reeb_slab_width", OptionType::kDouble, OGSKEL_OPTION_FIELD(reeb.slab_width),
       "slab thickness of the Reeb graph, in median spacings"},
      {"reeb.slab_phase", "reeb_slab_phase", OptionType::kDouble, OGSKEL_OPTION_FIELD(reeb.slab_phase),
       "shift every slab boundary by this fraction of a slab (to check a skeleton's stability)"},
      {"reeb.gap_fill_straightness", "reeb_gap_fill_straightness", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(reeb.gap_fill_straightness), "join slab pieces through a sample between them (0 = off)"},
      {"reeb.min_component_fraction", "reeb_min_component_fraction", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(reeb.min_component_fraction), "no nodes for components under this fraction of the points"},
      {"kisses.enabled", "kisses_enabled", OptionType::kBool, OGSKEL_OPTION_FIELD(kisses.enabled),
       "split tubes that touch side by side"},
      {"kisses.pinch_ratio", "kisses_pinch_ratio", OptionType::kDouble, OGSKEL_OPTION_FIELD(kisses.pinch_ratio),
       "a piece is pinched below this centroid gap ratio"},
      {"kisses.half_ratio", "kisses_half_ratio", OptionType::kDouble, OGSKEL_OPTION_FIELD(kisses.half_ratio),
       "each half of a split piece must reach this centroid gap ratio"},
      {"kisses.max_chain", "kisses_max_chain", OptionType::kInt, OGSKEL_OPTION_FIELD(kisses.max_chain),
       "longest chain of touching pieces that is split"},
      {"loops.min_width", "loops_min_width", OptionType::kDouble, OGSKEL_OPTION_FIELD(loops.min_width),
       "loops around gaps narrower than this many spacings are removed"},
      {"loops.inside_winding", "loops_inside_winding", OptionType::kDouble, OGSKEL_OPTION_FIELD(loops.inside_winding),
       "winding number above which a loop's inside counts as the shape's"},
      {"loops.coherence_residual", "loops_coherence_residual", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(loops.coherence_residual), "merged loop branches must fit a circle this well"},
      {"loops.facing_arcs", "loops_facing_arcs", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(loops.facing_arcs), "loop branches facing each other more than this are a hole (1: off)"},
      {"loops.reveal_hidden", "loops_reveal_hidden", OptionType::kBool, OGSKEL_OPTION_FIELD(loops.reveal_hidden),
       "find tunnels that lie inside one slab piece"},
      {"loops.whole_branches", "loops_whole_branches", OptionType::kBool, OGSKEL_OPTION_FIELD(loops.whole_branches),
       "in a closed scan, a loop whose branches are at no level both half a ring is an opening"},
      {"bridges.max_gap", "bridges_max_gap", OptionType::kDouble, OGSKEL_OPTION_FIELD(bridges.max_gap),
       "join components this close, in median spacings (0 = off)"},
      {"bridges.max_gap_radii", "bridges_max_gap_radii", OptionType::kDouble,
       OGSKEL_OPTION_FIELD(bridges.max_gap_radii),
       "or this close in radii of the wider end (0 = off)"},
      {"spurs.min_slabs", "spurs_min_slabs", OptionType::kDouble, OGSKEL_OPTION_FIELD(spurs.min_slabs),
       "remove branches spanning fewer slabs"},
      {"spurs.min_reach", "spurs_min_reach", OptionType::kDouble, OGSKEL_OPTION_FIELD(spurs.min_reach),
       "remove branches whose tip lies within this many junction radii"},
      {"spurs.defer_thin_limbs", "spurs_defer_thin_limbs", OptionType::kBool,
       OGSKEL_OPTION_FIELD(spurs.defer_thin_limbs), "judge short limbs off thick junctions on the skeleton"},
      {"embedding.boundary_nodes", "embedding_boundary_nodes", OptionType::kBool,
       OGSKEL_OPTION_FIELD(embedding.boundary_nodes), "a node where two pieces meet, on every edge"},
      {"embedding.medial_nodes", "embedding_medial_nodes", OptionType::kBool,
       OGSKEL_OPTION_FIELD(embedding.medial_nodes), "nodes at the deepest inside point of their piece"},
      {"embedding.bend_edges", "embedding_bend_edges", OptionType::kBool,
       OGSKEL_OPTION_FIELD(embedding.bend_edges), "edges that leave the shape go through an inside point"},
      {"embedding.trim_capped_tips", "embedding_trim_capped_tips", OptionType::kBool,
       OGSKEL_OPTION_FIELD(embedding.trim_capped_tips), "branches end a limb's last inscribed ball from a flat end"},
      {"embedding.trim_folded_tips", "embedding_trim_folded_tips", OptionType::kBool,
       OGSKEL_OPTION_FIELD(embedding.trim_folded_tips), "branches do not fold back at their tips"},
      {"compute_labels", "compute_labels", OptionType::kBool, OGSKEL_OPTION_FIELD(compute_labels),
       "label each point with the node that absorbed it", "return_labels", true},
  };
  return table;
}

const OptionInfo* FindOption(std::string_view name) {
  const std::string wanted = Normalized(name);
  for (const OptionInfo& info : OptionTable()) {
    if (info.name == wanted || Normalized(info.path) == wanted || info.path == name) return &info;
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
      *std::get<OptionAccessor<bool>>(info.field)(*options) = std::get<bool>(value);
      return absl::OkStatus();
    case OptionType::kUint32: {
      std::int64_t v = 0;
      if (absl::Status s = whole(0, std::numeric_limits<std::uint32_t>::max(), &v); !s.ok()) return s;
      *std::get<OptionAccessor<std::uint32_t>>(info.field)(*options) = static_cast<std::uint32_t>(v);
      return absl::OkStatus();
    }
    case OptionType::kInt: {
      std::int64_t v = 0;
      if (absl::Status s = whole(std::numeric_limits<int>::min(), std::numeric_limits<int>::max(), &v);
          !s.ok()) {
        return s;
      }
      *std::get<OptionAccessor<int>>(info.field)(*options) = static_cast<int>(v);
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
      *std::get<OptionAccessor<double>>(info.field)(*options) = v;
      return absl::OkStatus();
    }
  }
  return absl::InternalError("unknown option type");
}

OptionValue GetValue(const OptionInfo& info, const SkeletonizeOptions& options) {
  // The accessors take a mutable struct; they only return the field's address.
  SkeletonizeOptions& o = const_cast<SkeletonizeOptions&>(options);
  switch (info.type) {
    case OptionType::kBool: return *std::get<OptionAccessor<bool>>(info.field)(o);
    case OptionType::kUint32:
      return static_cast<std::int64_t>(*std::get<OptionAccessor<std::uint32_t>>(info.field)(o));
    case OptionType::kInt: return static_cast<std::int64_t>(*std::get<OptionAccessor<int>>(info.field)(o));
    case OptionType::kDouble: return *std::get<OptionAccessor<double>>(info.field)(o);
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
  // The core's messages start with the field's path ("reeb.slab_width must ...").
  const std::string_view message(status.message().data(), status.message().size());
  const OptionInfo* named = nullptr;
  for (const OptionInfo& info : OptionTable()) {
    if (message.substr(0, info.path.size()) == info.path &&
        (message.size() == info.path.size() || message[info.path.size()] == ' ')) {
      if (named == nullptr || info.path.size() > named->path.size()) named = &info;
    }
  }
  if (named == nullptr) return status;
  return absl::InvalidArgumentError(absl::StrCat(name_of(*named), ": ", View(message)));
}

}  // namespace ogskel::options
