#include "ogskel/v1/convert.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>

#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "ogskel/options/option_table.h"

namespace ogskel::v1 {

static_assert(std::endian::native == std::endian::little,
              "the wire format is little-endian; add byte swapping for this platform");
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Reflection;

// The JobOptions field of a table entry; nullptr when the proto lacks it
// (tests/options checks that none is missing).
const FieldDescriptor* FieldOf(const options::OptionInfo& info) {
  const std::string_view name = options::ProtoFieldName(info);
  return JobOptions::descriptor()->FindFieldByName(std::string(name));
}

}  // namespace

absl::StatusOr<SkeletonizeOptions> ToCoreOptions(const JobOptions& message) {
  SkeletonizeOptions out;
  const Reflection* reflection = message.GetReflection();
  for (const options::OptionInfo& info : options::OptionTable()) {
    const FieldDescriptor* field = FieldOf(info);
    if (field == nullptr || !reflection->HasField(message, field)) continue;
    options::OptionValue value;
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_BOOL: value = reflection->GetBool(message, field); break;
      case FieldDescriptor::CPPTYPE_UINT32:
        value = static_cast<std::int64_t>(reflection->GetUInt32(message, field));
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        value = static_cast<std::int64_t>(reflection->GetInt32(message, field));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE: value = reflection->GetDouble(message, field); break;
      default:
        return absl::InternalError(absl::StrCat("JobOptions.", field->name(), " has a type ",
                                                "the option table cannot hold"));
    }
    if (absl::Status s = options::SetValue(info, value, &out); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("JobOptions.", field->name(), ": ", s.message()));
    }
  }
  if (absl::Status s = options::ValidateNamed(out, [](const options::OptionInfo& info) {
        return absl::StrCat("JobOptions.", std::string(options::ProtoFieldName(info)));
      });
      !s.ok()) {
    return s;
  }
  if (absl::StatusOr<std::array<double, 3>> origin = OriginOf(message); !origin.ok()) {
    return origin.status();
  }
  return out;
}

JobOptions ToProtoOptions(const SkeletonizeOptions& options) {
  JobOptions message;
  const Reflection* reflection = message.GetReflection();
  for (const options::OptionInfo& info : options::OptionTable()) {
    const FieldDescriptor* field = FieldOf(info);
    if (field == nullptr || options::IsDefault(info, options)) continue;
    const options::OptionValue value = options::GetValue(info, options);
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_BOOL:
        reflection->SetBool(&message, field, std::get<bool>(value));
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        reflection->SetUInt32(&message, field,
                              static_cast<std::uint32_t>(std::get<std::int64_t>(value)));
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        reflection->SetInt32(&message, field, static_cast<std::int32_t>(std::get<std::int64_t>(value)));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        reflection->SetDouble(&message, field, std::get<double>(value));
        break;
      default: break;
    }
  }
  return message;
}

absl::StatusOr<std::array<double, 3>> OriginOf(const JobOptions& options) {
  const std::array<double, 3> origin = {options.origin().x(), options.origin().y(),
                                        options.origin().z()};
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(origin[axis])) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "JobOptions.origin.%c is %f; the origin must be finite", "xyz"[axis], origin[axis]));
    }
  }
  return origin;
}

void SetOrigin(const std::array<double, 3>& origin, JobOptions* options) {
  if (origin == std::array<double, 3>{0, 0, 0}) {
    options->clear_origin();
    return;
  }
  options->mutable_origin()->set_x(origin[0]);
  options->mutable_origin()->set_y(origin[1]);
  options->mutable_origin()->set_z(origin[2]);
}

void EncodePoints(const float* xyz, std::size_t count, std::string* out) {
  const std::size_t old = out->size();
  out->resize(old + count * kBytesPerPoint);
  if (count > 0) std::memcpy(out->data() + old, xyz, count * kBytesPerPoint);
}

absl::Status DecodePoints(std::string_view bytes, std::uint64_t first_index,
                          std::vector<float>* xyz) {
  if (bytes.size() % kBytesPerPoint != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "points chunk of %d bytes is not a multiple of 12 (3 little-endian float32 per "
        "point); the cloud so far has %d points",
        bytes.size(), first_index));
  }
  const std::size_t floats = bytes.size() / sizeof(float);
  const std::size_t old = xyz->size();
  xyz->resize(old + floats);
  float* dst = xyz->data() + old;
  if (floats > 0) std::memcpy(dst, bytes.data(), bytes.size());
  for (std::size_t i = 0; i < floats; ++i) {
    if (!std::isfinite(dst[i])) {
      const float bad = dst[i];
      xyz->resize(old);
      return absl::InvalidArgumentError(absl::StrFormat(
          "point %d has a non-finite %c coordinate (%s); every coordinate must be finite",
          first_index + i / 3, "xyz"[i % 3], std::isnan(bad) ? "NaN" : "Inf"));
    }
  }
  return absl::OkStatus();
}

void ToProto(const ogskel::SkeletonStats& s, v1::SkeletonStats* o) {
  o->set_points(s.points);
  o->set_stray_points(s.stray_points);
  o->set_max_points_per_leaf(s.max_points_per_leaf);
  o->set_octree_depth(s.octree_depth);
  o->set_leaves(s.leaves);
  o->set_graph_vertices(s.graph_vertices);
  o->set_graph_edges(s.graph_edges);
  o->set_candidate_edges(s.candidate_edges);
  o->set_reduced_vertices(s.reduced_vertices);
  o->set_reduced_edges(s.reduced_edges);
  o->set_e_merges(s.e_merges);
  o->set_v_merges(s.v_merges);
  o->set_skeleton_nodes(s.skeleton_nodes);
  o->set_skeleton_edges(s.skeleton_edges);
  o->set_components(s.components);
  o->set_cycles(s.cycles);
  o->set_seconds_validate(s.seconds_validate);
  o->set_seconds_octree(s.seconds_octree);
  o->set_seconds_graph(s.seconds_graph);
  o->set_seconds_reduce(s.seconds_reduce);
  o->set_seconds_refine(s.seconds_refine);
  o->set_seconds_total(s.seconds_total);
}

ogskel::SkeletonStats FromProto(const v1::SkeletonStats& o) {
  ogskel::SkeletonStats s;
  s.points = o.points();
  s.stray_points = o.stray_points();
  s.max_points_per_leaf = o.max_points_per_leaf();
  s.octree_depth = o.octree_depth();
  s.leaves = o.leaves();
  s.graph_vertices = o.graph_vertices();
  s.graph_edges = o.graph_edges();
  s.candidate_edges = o.candidate_edges();
  s.reduced_vertices = o.reduced_vertices();
  s.reduced_edges = o.reduced_edges();
  s.e_merges = o.e_merges();
  s.v_merges = o.v_merges();
  s.skeleton_nodes = o.skeleton_nodes();
  s.skeleton_edges = o.skeleton_edges();
  s.components = o.components();
  s.cycles = o.cycles();
  s.seconds_validate = o.seconds_validate();
  s.seconds_octree = o.seconds_octree();
  s.seconds_graph = o.seconds_graph();
  s.seconds_reduce = o.seconds_reduce();
  s.seconds_refine = o.seconds_refine();
  s.seconds_total = o.seconds_total();
  return s;
}

void ToProto(const Skeleton& skeleton, SkeletonizeResponse* r) {
  ToProto(skeleton, {0, 0, 0}, r);
}

void ToProto(const Skeleton& skeleton, const std::array<double, 3>& origin,
             SkeletonizeResponse* r) {
  const int n = static_cast<int>(skeleton.nodes.size());
  r->clear_positions();
  r->clear_weights();
  r->clear_radii();
  r->clear_edges();
  r->clear_labels();
  r->mutable_positions()->Reserve(3 * n);
  r->mutable_weights()->Reserve(n);
  r->mutable_radii()->Reserve(n);
  for (const SkeletonNode& node : skeleton.nodes) {
    // An axis whose origin is 0 is copied as is (0 + -0.0 would be +0.0).
    for (int axis = 0; axis < 3; ++axis) {
      r->add_positions(origin[axis] == 0 ? node.position[axis] : origin[axis] + node.position[axis]);
    }
    r->add_weights(node.weight);
    r->add_radii(node.radius);
  }
  r->mutable_edges()->Reserve(2 * static_cast<int>(skeleton.edges.size()));
  for (const auto& e : skeleton.edges) {
    r->add_edges(e[0]);
    r->add_edges(e[1]);
  }
  if (!skeleton.point_labels.empty()) {
    r->mutable_labels()->Add(skeleton.point_labels.begin(), skeleton.point_labels.end());
  }
  ToProto(skeleton.stats, r->mutable_stats());
}

absl::StatusOr<Skeleton> FromProto(const SkeletonizeResponse& r) {
  if (r.positions_size() % 3 != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "response has %d position values, not 3 per node", r.positions_size()));
  }
  const int n = r.positions_size() / 3;
  if (r.weights_size() != n || r.radii_size() != n) {
    return absl::InvalidArgumentError(
        absl::StrFormat("response has %d nodes but %d weights and %d radii", n,
                        r.weights_size(), r.radii_size()));
  }
  if (r.edges_size() % 2 != 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("response has an odd number (%d) of edge indices", r.edges_size()));
  }
  Skeleton s;
  s.nodes.resize(n);
  for (int i = 0; i < n; ++i) {
    s.nodes[i].position = {r.positions(3 * i), r.positions(3 * i + 1), r.positions(3 * i + 2)};
    s.nodes[i].weight = r.weights(i);
    s.nodes[i].radius = r.radii(i);
  }
  s.edges.resize(r.edges_size() / 2);
  for (std::size_t i = 0; i < s.edges.size(); ++i) {
    const std::uint32_t a = r.edges(2 * i), b = r.edges(2 * i + 1);
    if (a >= b || b >= static_cast<std::uint32_t>(n)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("response edge %d (%d, %d) is not a < b < %d nodes", i, a, b, n));
    }
    s.edges[i] = {a, b};
  }
  s.point_labels.assign(r.labels().begin(), r.labels().end());
  for (std::size_t i = 0; i < s.point_labels.size(); ++i) {
    const std::uint32_t l = s.point_labels[i];
    if (l != Skeleton::kNoNode && l >= static_cast<std::uint32_t>(n)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("response label of point %d is %d, not a node index (< %d)", i, l, n));
    }
  }
  s.stats = FromProto(r.stats());
  return s;
}

v1::Phase ToProto(ogskel::Phase phase) {
  switch (phase) {
    case ogskel::Phase::kValidate: return PHASE_VALIDATE;
    case ogskel::Phase::kOctree: return PHASE_OCTREE;
    case ogskel::Phase::kGraph: return PHASE_GRAPH;
    case ogskel::Phase::kReduce: return PHASE_REDUCE;
    case ogskel::Phase::kRefine: return PHASE_REFINE;
  }
  return PHASE_UNSPECIFIED;
}

ogskel::Phase FromProto(v1::Phase phase) {
  switch (phase) {
    case PHASE_OCTREE: return ogskel::Phase::kOctree;
    case PHASE_GRAPH: return ogskel::Phase::kGraph;
    case PHASE_REDUCE: return ogskel::Phase::kReduce;
    case PHASE_REFINE: return ogskel::Phase::kRefine;
    default: return ogskel::Phase::kValidate;
  }
}

}  // namespace ogskel::v1
