// Skeleton JSON:
//   {"format": "ogskel-skeleton", "version": 1,
//    "nodes": [{"id": 0, "position": [x, y, z], "weight": w, "radius": r}, ...],
//    "edges": [[a, b], ...],
//    "stats": {"points": ..., ... every SkeletonStats count by name ...}}
// (no timings: the file depends on the cloud and the options only)
#include <cstdint>
#include <limits>

#include "common.h"
#include "json.h"
#include "skeleton_internal.h"

namespace ogskel::io::internal {
namespace {

using Type = JsonValue::Type;

struct U64Field {
  std::string_view name;
  std::uint64_t SkeletonStats::*field;
};
struct U32Field {
  std::string_view name;
  std::uint32_t SkeletonStats::*field;
};
struct DoubleField {
  std::string_view name;
  double SkeletonStats::*field;
};

// In the order of the struct, which is the order written.
constexpr U64Field kU64Fields[] = {
    {"points", &SkeletonStats::points},
    {"stray_points", &SkeletonStats::stray_points},
    {"leaves", &SkeletonStats::leaves},
    {"graph_vertices", &SkeletonStats::graph_vertices},
    {"graph_edges", &SkeletonStats::graph_edges},
    {"candidate_edges", &SkeletonStats::candidate_edges},
    {"reduced_vertices", &SkeletonStats::reduced_vertices},
    {"reduced_edges", &SkeletonStats::reduced_edges},
    {"e_merges", &SkeletonStats::e_merges},
    {"v_merges", &SkeletonStats::v_merges},
    {"skeleton_nodes", &SkeletonStats::skeleton_nodes},
    {"skeleton_edges", &SkeletonStats::skeleton_edges},
    {"components", &SkeletonStats::components},
    {"cycles", &SkeletonStats::cycles},
};
constexpr U32Field kU32Fields[] = {
    {"max_points_per_leaf", &SkeletonStats::max_points_per_leaf},
    {"octree_depth", &SkeletonStats::octree_depth},
};
// Timings are read (files from before they were dropped) but never written:
// the same cloud must give the same file byte for byte (the CLI prints them
// on stderr with --timings).
constexpr DoubleField kDoubleFields[] = {
    {"seconds_validate", &SkeletonStats::seconds_validate},
    {"seconds_octree", &SkeletonStats::seconds_octree},
    {"seconds_graph", &SkeletonStats::seconds_graph},
    {"seconds_reduce", &SkeletonStats::seconds_reduce},
    {"seconds_refine", &SkeletonStats::seconds_refine},
    {"seconds_total", &SkeletonStats::seconds_total},
};

void AppendKey(std::string* out, std::string_view key) {
  AppendJsonString(out, key);
  *out += ": ";
}

// A number, or null (written for NaN/inf) read back as NaN.
bool ReadReal(const JsonValue& v, double* out) {
  if (v.type == Type::kNumber) {
    *out = v.number;
    return true;
  }
  if (v.type == Type::kNull) {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return false;
}

}  // namespace

std::string SerializeSkeletonJson(const Skeleton& skeleton) {
  std::string out;
  out.reserve(128 + skeleton.nodes.size() * 100 + skeleton.edges.size() * 20);
  out += "{\n  \"format\": \"ogskel-skeleton\",\n  \"version\": 1,\n  \"nodes\": [";
  for (std::size_t i = 0; i < skeleton.nodes.size(); ++i) {
    const SkeletonNode& n = skeleton.nodes[i];
    out += i == 0 ? "\n    " : ",\n    ";
    out += "{\"id\": ";
    AppendInt(&out, static_cast<std::int64_t>(i));
    out += ", \"position\": [";
    for (int a = 0; a < 3; ++a) {
      if (a) out += ", ";
      AppendJsonNumber(&out, n.position[static_cast<std::size_t>(a)]);
    }
    out += "], \"weight\": ";
    AppendJsonNumber(&out, n.weight);
    out += ", \"radius\": ";
    AppendJsonNumber(&out, n.radius);
    out += "}";
  }
  out += skeleton.nodes.empty() ? "],\n" : "\n  ],\n";
  out += "  \"edges\": [";
  for (std::size_t i = 0; i < skeleton.edges.size(); ++i) {
    out += i == 0 ? "\n    [" : ",\n    [";
    AppendInt(&out, skeleton.edges[i][0]);
    out += ", ";
    AppendInt(&out, skeleton.edges[i][1]);
    out += "]";
  }
  out += skeleton.edges.empty() ? "],\n" : "\n  ],\n";
  out += "  \"stats\": {";
  const SkeletonStats& st = skeleton.stats;
  bool first = true;
  auto sep = [&]() {
    out += first ? "\n    " : ",\n    ";
    first = false;
  };
  // Struct order: points, max_points_per_leaf, octree_depth, then the rest.
  sep();
  AppendKey(&out, "points");
  out += Cat(st.points);
  for (const U32Field& f : kU32Fields) {
    sep();
    AppendKey(&out, f.name);
    AppendInt(&out, st.*f.field);
  }
  for (const U64Field& f : kU64Fields) {
    if (f.name == "points") continue;
    sep();
    AppendKey(&out, f.name);
    // uint64 beyond int64: write the digits directly.
    out += Cat(st.*f.field);
  }
  out += "\n  }\n}\n";
  return out;
}

absl::StatusOr<Skeleton> ParseSkeletonJson(std::string_view bytes, std::string_view name) {
  absl::StatusOr<JsonValue> doc = ParseJson(bytes);
  if (!doc.ok()) return Invalid(name, "invalid JSON: ", doc.status().message());
  if (doc->type != Type::kObject) return Invalid(name, "skeleton JSON must be an object");
  const JsonValue* format = doc->Get("format");
  if (!format || format->type != Type::kString || format->text != "ogskel-skeleton") {
    return Invalid(name, "not an ogskel skeleton: \"format\" must be \"ogskel-skeleton\"");
  }
  const JsonValue* version = doc->Get("version");
  std::uint64_t ver = 0;
  if (!version || !version->AsU64(&ver)) return Invalid(name, "\"version\" must be an integer");
  if (ver != 1) return Unsupported(name, "skeleton JSON version ", ver, " is not supported (only 1)");

  Skeleton sk;
  const JsonValue* nodes = doc->Get("nodes");
  if (!nodes || nodes->type != Type::kArray) return Invalid(name, "\"nodes\" must be an array");
  if (nodes->items.size() >= Skeleton::kNoNode) return Invalid(name, "too many nodes");
  sk.nodes.resize(nodes->items.size());
  for (std::size_t i = 0; i < nodes->items.size(); ++i) {
    const JsonValue& n = nodes->items[i];
    if (n.type != Type::kObject) return Invalid(name, "node ", i, " must be an object");
    if (const JsonValue* id = n.Get("id")) {
      std::uint64_t idv = 0;
      if (!id->AsU64(&idv) || idv != i) {
        return Invalid(name, "node ", i, ": \"id\" must equal its index in \"nodes\"");
      }
    }
    const JsonValue* pos = n.Get("position");
    if (!pos || pos->type != Type::kArray || pos->items.size() != 3) {
      return Invalid(name, "node ", i, ": \"position\" must be an array of 3 numbers");
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!ReadReal(pos->items[a], &sk.nodes[i].position[a])) {
        return Invalid(name, "node ", i, ": \"position\" must be an array of 3 numbers");
      }
    }
    if (const JsonValue* w = n.Get("weight"); w && !ReadReal(*w, &sk.nodes[i].weight)) {
      return Invalid(name, "node ", i, ": \"weight\" must be a number");
    }
    if (const JsonValue* r = n.Get("radius"); r && !ReadReal(*r, &sk.nodes[i].radius)) {
      return Invalid(name, "node ", i, ": \"radius\" must be a number");
    }
  }
  const JsonValue* edges = doc->Get("edges");
  if (!edges || edges->type != Type::kArray) return Invalid(name, "\"edges\" must be an array");
  sk.edges.resize(edges->items.size());
  for (std::size_t i = 0; i < edges->items.size(); ++i) {
    const JsonValue& e = edges->items[i];
    std::uint64_t a = 0, b = 0;
    if (e.type != Type::kArray || e.items.size() != 2 || !e.items[0].AsU64(&a) ||
        !e.items[1].AsU64(&b)) {
      return Invalid(name, "edge ", i, " must be an array of 2 node indices");
    }
    if (a >= sk.nodes.size() || b >= sk.nodes.size()) {
      return Invalid(name, "edge ", i, " [", a, ", ", b, "] names a node beyond the ",
                     sk.nodes.size(), " nodes");
    }
    sk.edges[i] = {static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)};
  }
  absl::Status s = NormalizeEdges(&sk, name);
  if (!s.ok()) return s;

  if (const JsonValue* stats = doc->Get("stats")) {
    if (stats->type != Type::kObject) return Invalid(name, "\"stats\" must be an object");
    for (const U64Field& f : kU64Fields) {
      if (const JsonValue* v = stats->Get(f.name)) {
        if (!v->AsU64(&(sk.stats.*f.field))) {
          return Invalid(name, "stats.", f.name, " must be a non-negative integer");
        }
      }
    }
    for (const U32Field& f : kU32Fields) {
      if (const JsonValue* v = stats->Get(f.name)) {
        std::uint64_t x = 0;
        if (!v->AsU64(&x) || x > 0xffffffffu) {
          return Invalid(name, "stats.", f.name, " must be an integer in 0..4294967295");
        }
        sk.stats.*f.field = static_cast<std::uint32_t>(x);
      }
    }
    for (const DoubleField& f : kDoubleFields) {
      if (const JsonValue* v = stats->Get(f.name)) {
        if (!ReadReal(*v, &(sk.stats.*f.field))) {
          return Invalid(name, "stats.", f.name, " must be a number");
        }
      }
    }
  }
  return sk;
}

}  // namespace ogskel::io::internal
