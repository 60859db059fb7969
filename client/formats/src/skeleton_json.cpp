// Skeleton JSON:
//   {"format": "ogskel-skeleton", "version": 1,
//    "nodes": [{"id": 0, "position": [x, y, z], "weight": w, "radius": r}, ...],
//    "edges": [[a, b], ...],
//    "stats": {"points": ..., ... every SkeletonStats count by name ...}}
// (no timings: the file depends on the cloud and the options only). Reading is
// nlohmann/json's (Debian's nlohmann-json3-dev); writing is the fixed layout
// below.
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common.h"
#include "skeleton_internal.h"

namespace ogskel::io::internal {
namespace {

using nlohmann::json;

// The deepest nesting a skeleton file needs is 4 (document, nodes, node,
// position); deeper input is refused before it costs anything.
constexpr int kMaxDepth = 64;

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

// A number, or null (written for NaN/inf) read back as NaN.
bool ReadReal(const json& v, double* out) {
  if (v.is_number()) {
    *out = v.get<double>();
    return true;
  }
  if (v.is_null()) {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return false;
}

// A non-negative integer written as one (not 1.0, not -1).
bool ReadU64(const json& v, std::uint64_t* out) {
  if (!v.is_number_unsigned()) return false;
  *out = v.get<std::uint64_t>();
  return true;
}

const json* Get(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// The writer is ours (a fixed layout, one node per line; 4x faster than
// building nlohmann objects): keys are constants, so nothing needs escaping.
void AppendKey(std::string* out, std::string_view key) {
  *out += '"';
  *out += key;
  *out += "\": ";
}

// The shortest text that reads back to the same double; null for NaN and
// infinities (read back as NaN).
void AppendJsonNumber(std::string* out, double v) {
  if (!std::isfinite(v)) {
    *out += "null";
    return;
  }
  AppendDouble(out, v);
}

// Strictness beyond RFC 8259's "should", checked by a SAX pass before the
// document is built: a key twice in one object is an error (which one would
// count?), and so is nesting deeper than kMaxDepth. (A parser callback would
// do the same in one pass, but nlohmann 3.11.2's callback parser is
// quadratic in the length of an array of objects.)
class StrictnessCheck final : public nlohmann::json_sax<json> {
 public:
  std::string problem;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    keys_.emplace_back();
    return Deeper();
  }
  bool key(string_t& k) override {
    if (keys_.back().insert(k).second) return true;
    problem = Cat("duplicate key \"", k, "\"");
    return false;
  }
  bool end_object() override {
    keys_.pop_back();
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override { return Deeper(); }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // "[json.exception.parse_error.101] parse error at line 1, column 5: ..."
    const std::string what = e.what();
    const std::size_t at = what.find("] ");
    problem = at == std::string::npos ? what : what.substr(at + 2);
    return false;
  }

 private:
  bool Deeper() {
    if (++depth_ <= kMaxDepth) return true;
    problem = Cat("nesting deeper than ", kMaxDepth, " levels");
    return false;
  }
  std::vector<std::set<std::string>> keys_;
  int depth_ = 0;
};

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
  StrictnessCheck check;
  if (!json::sax_parse(bytes.begin(), bytes.end(), &check)) {
    return Invalid(name, "invalid JSON: ", check.problem);
  }
  const json doc = json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Invalid(name, "invalid JSON");  // the SAX pass saw it first
  if (!doc.is_object()) return Invalid(name, "skeleton JSON must be an object");
  const json* format = Get(doc, "format");
  if (!format || !format->is_string() || format->get<std::string>() != "ogskel-skeleton") {
    return Invalid(name, "not an ogskel skeleton: \"format\" must be \"ogskel-skeleton\"");
  }
  const json* version = Get(doc, "version");
  std::uint64_t ver = 0;
  if (!version || !ReadU64(*version, &ver)) return Invalid(name, "\"version\" must be an integer");
  if (ver != 1) return Unsupported(name, "skeleton JSON version ", ver, " is not supported (only 1)");

  Skeleton sk;
  const json* nodes = Get(doc, "nodes");
  if (!nodes || !nodes->is_array()) return Invalid(name, "\"nodes\" must be an array");
  if (nodes->size() >= Skeleton::kNoNode) return Invalid(name, "too many nodes");
  sk.nodes.resize(nodes->size());
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    const json& n = (*nodes)[i];
    if (!n.is_object()) return Invalid(name, "node ", i, " must be an object");
    if (const json* id = Get(n, "id")) {
      std::uint64_t idv = 0;
      if (!ReadU64(*id, &idv) || idv != i) {
        return Invalid(name, "node ", i, ": \"id\" must equal its index in \"nodes\"");
      }
    }
    const json* pos = Get(n, "position");
    if (!pos || !pos->is_array() || pos->size() != 3) {
      return Invalid(name, "node ", i, ": \"position\" must be an array of 3 numbers");
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!ReadReal((*pos)[a], &sk.nodes[i].position[a])) {
        return Invalid(name, "node ", i, ": \"position\" must be an array of 3 numbers");
      }
    }
    if (const json* w = Get(n, "weight"); w && !ReadReal(*w, &sk.nodes[i].weight)) {
      return Invalid(name, "node ", i, ": \"weight\" must be a number");
    }
    if (const json* r = Get(n, "radius"); r && !ReadReal(*r, &sk.nodes[i].radius)) {
      return Invalid(name, "node ", i, ": \"radius\" must be a number");
    }
  }
  const json* edges = Get(doc, "edges");
  if (!edges || !edges->is_array()) return Invalid(name, "\"edges\" must be an array");
  sk.edges.resize(edges->size());
  for (std::size_t i = 0; i < edges->size(); ++i) {
    const json& e = (*edges)[i];
    std::uint64_t a = 0, b = 0;
    if (!e.is_array() || e.size() != 2 || !ReadU64(e[0], &a) || !ReadU64(e[1], &b)) {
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

  if (const json* stats = Get(doc, "stats")) {
    if (!stats->is_object()) return Invalid(name, "\"stats\" must be an object");
    for (const U64Field& f : kU64Fields) {
      if (const json* v = Get(*stats, std::string(f.name).c_str())) {
        if (!ReadU64(*v, &(sk.stats.*f.field))) {
          return Invalid(name, "stats.", f.name, " must be a non-negative integer");
        }
      }
    }
    for (const U32Field& f : kU32Fields) {
      if (const json* v = Get(*stats, std::string(f.name).c_str())) {
        std::uint64_t x = 0;
        if (!ReadU64(*v, &x) || x > 0xffffffffu) {
          return Invalid(name, "stats.", f.name, " must be an integer in 0..4294967295");
        }
        sk.stats.*f.field = static_cast<std::uint32_t>(x);
      }
    }
    for (const DoubleField& f : kDoubleFields) {
      if (const json* v = Get(*stats, std::string(f.name).c_str())) {
        if (!ReadReal(*v, &(sk.stats.*f.field))) {
          return Invalid(name, "stats.", f.name, " must be a number");
        }
      }
    }
  }
  return sk;
}

}  // namespace ogskel::io::internal
