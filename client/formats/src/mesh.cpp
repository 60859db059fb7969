// Mesh files read as point clouds (their vertices), for CGAL, MeshLab and
// Blender users: Wavefront OBJ (`v x y z` lines), STL (ascii `vertex x y z`
// and binary triangles) and OFF (Object File Format: the vertex block).
// Faces are ignored. STL repeats each vertex in every triangle that has it:
// exact duplicates are kept once, in order of first appearance, so a vertex
// weighs as much as any other.
#include <algorithm>
#include <cstring>
#include <unordered_set>

#include "common.h"
#include "formats_internal.h"

namespace ogskel::io::internal {
namespace {

PointCloud FromDoubles(const std::vector<double>& xyz) {
  PointCloud cloud;
  ReserveFloats(&cloud.xyz, xyz.size());
  cloud.xyz.resize(xyz.size());
  cloud.origin = LocalizeDoubles(xyz.data(), xyz.size() / 3, cloud.xyz.data());
  return cloud;
}

// Three numbers from `words` starting at `first`, for "NAME: line L: ...".
absl::Status ParseXyzWords(std::string_view name, std::size_t line_no,
                           const std::vector<std::string_view>& words, std::size_t first,
                           std::vector<double>* out) {
  if (words.size() < first + 3) {
    return Invalid(name, "line ", line_no, ": expected x y z, found ", words.size() - first,
                   " values");
  }
  for (std::size_t a = 0; a < 3; ++a) {
    double v;
    if (!ParseDouble(words[first + a], &v)) {
      return Invalid(name, "line ", line_no, ": ", std::string(1, "xyz"[a]),
                     " is not a number: ", Quote(words[first + a]));
    }
    out->push_back(v);
  }
  return absl::OkStatus();
}

// Exact duplicates by their bits (so -0 and 0, or two NaNs, stay apart).
struct BitsHash {
  template <typename T>
  std::size_t operator()(const std::array<T, 3>& k) const {
    return (static_cast<std::size_t>(k[0]) * 0x9E3779B97F4A7C15ull) ^
           (static_cast<std::size_t>(k[1]) * 0xC2B2AE3D27D4EB4Full) ^ static_cast<std::size_t>(k[2]);
  }
};

}  // namespace

bool LooksLikeOff(std::string_view bytes) {
  std::string_view rest = bytes.substr(0, 64);
  const std::string_view first = StripSpace(NextLine(rest));
  return first == "OFF" || first == "COFF" || first == "NOFF" || first == "CNOFF" ||
         (first.size() > 3 && first.substr(0, 3) == "OFF" && IsSpace(first[3]));
}

bool LooksLikeStl(std::string_view bytes) {
  if (bytes.size() >= 84 && bytes.substr(0, 5) != "solid") {
    const std::uint64_t n = LoadLE<std::uint32_t>(bytes.data() + 80);
    if (n > 0 && bytes.size() == 84 + 50 * n) return true;
  }
  return bytes.substr(0, 6) == "solid " && bytes.substr(0, 1024).find("facet") != std::string_view::npos;
}

absl::StatusOr<PointCloud> ParseObj(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  std::vector<double> xyz;
  std::string_view rest = bytes;
  std::size_t line_no = 0;
  while (!rest.empty()) {
    const std::string_view line = StripSpace(NextLine(rest));
    ++line_no;
    if (line.size() < 2 || line[0] != 'v' || !IsSpace(line[1])) continue;  // vt, vn, f, #, ...
    if (max_points > 0 && xyz.size() / 3 == max_points) return CheckPointLimit(name, max_points + 1, max_points);
    if (absl::Status s = ParseXyzWords(name, line_no, SplitWords(line), 1, &xyz); !s.ok()) return s;
  }
  if (xyz.empty()) return Invalid(name, "OBJ file has no vertex (`v x y z`) lines");
  if (info) *info = CloudFileInfo{CloudFormat::kObj, "OBJ vertices"};
  return FromDoubles(xyz);
}

absl::StatusOr<PointCloud> ParseOff(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  std::string_view rest = bytes;
  std::size_t line_no = 0;
  // The keyword, then (comments and blank lines skipped) "V F E", then V
  // vertex lines; colours or normals after x y z are ignored.
  auto next_content = [&](std::string_view* line) {
    while (!rest.empty()) {
      *line = NextLine(rest);
      ++line_no;
      const std::size_t hash = line->find('#');
      if (hash != std::string_view::npos) *line = line->substr(0, hash);
      *line = StripSpace(*line);
      if (!line->empty()) return true;
    }
    return false;
  };
  std::string_view line;
  if (!next_content(&line) || !LooksLikeOff(line)) return Invalid(name, "not an OFF file (no OFF line)");
  std::vector<std::string_view> words = SplitWords(line);
  words.erase(words.begin());  // "OFF 8 6 12" on one line is allowed too
  if (words.empty()) {
    if (!next_content(&line)) return Invalid(name, "OFF header ends before the vertex count");
    words = SplitWords(line);
  }
  std::uint64_t vertices = 0;
  if (words.empty() || !ParseU64(words[0], &vertices)) {
    return Invalid(name, "line ", line_no, ": expected the vertex count, found ",
                   words.empty() ? std::string("nothing") : Quote(words[0]));
  }
  if (absl::Status s = CheckPointLimit(name, vertices, max_points); !s.ok()) return s;
  std::vector<double> xyz;
  xyz.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(vertices, bytes.size() / 6 + 1)) * 3);
  for (std::uint64_t i = 0; i < vertices; ++i) {
    if (!next_content(&line)) {
      return Invalid(name, "OFF data truncated: header announces ", vertices,
                     " vertices, the file ends at vertex ", i);
    }
    if (absl::Status s = ParseXyzWords(name, line_no, SplitWords(line), 0, &xyz); !s.ok()) return s;
  }
  if (info) *info = CloudFileInfo{CloudFormat::kOff, "OFF vertices"};
  return FromDoubles(xyz);
}

absl::StatusOr<PointCloud> ParseStl(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  // Binary when the size is exactly 84 + 50 * triangles (some binary headers
  // start with "solid" too), else ascii when it starts with "solid".
  bool binary = false;
  if (bytes.size() >= 84) {
    const std::uint64_t n = LoadLE<std::uint32_t>(bytes.data() + 80);
    binary = bytes.size() == 84 + 50 * n;
  }
  if (!binary && bytes.substr(0, 5) == "solid") {
    std::vector<double> xyz;
    std::unordered_set<std::array<std::uint64_t, 3>, BitsHash> seen;
    std::string_view rest = bytes;
    std::size_t line_no = 0;
    std::vector<double> v;
    while (!rest.empty()) {
      const std::string_view line = StripSpace(NextLine(rest));
      ++line_no;
      if (line.size() < 7 || line.substr(0, 6) != "vertex" || !IsSpace(line[6])) continue;
      v.clear();
      if (absl::Status s = ParseXyzWords(name, line_no, SplitWords(line), 1, &v); !s.ok()) return s;
      std::array<std::uint64_t, 3> bits;
      std::memcpy(bits.data(), v.data(), sizeof(bits));
      if (!seen.insert(bits).second) continue;
      if (max_points > 0 && xyz.size() / 3 == max_points) {
        return CheckPointLimit(name, max_points + 1, max_points);
      }
      xyz.insert(xyz.end(), v.begin(), v.end());
    }
    if (xyz.empty()) return Invalid(name, "ascii STL file has no `vertex x y z` lines");
    if (info) *info = CloudFileInfo{CloudFormat::kStl, "ascii STL vertices"};
    return FromDoubles(xyz);
  }
  if (!binary) {
    return Invalid(name, "binary STL truncated or padded: ", bytes.size(),
                   " bytes is not 84 + 50 bytes per triangle");
  }
  const std::uint64_t triangles = LoadLE<std::uint32_t>(bytes.data() + 80);
  std::unordered_set<std::array<std::uint32_t, 3>, BitsHash> seen;
  PointCloud cloud;
  for (std::uint64_t t = 0; t < triangles; ++t) {
    const char* corner = bytes.data() + 84 + 50 * t + 12;  // after the normal
    for (int k = 0; k < 3; ++k, corner += 12) {
      std::array<std::uint32_t, 3> bits;
      std::memcpy(bits.data(), corner, sizeof(bits));
      if (!seen.insert(bits).second) continue;
      if (max_points > 0 && cloud.size() == max_points) {
        return CheckPointLimit(name, max_points + 1, max_points);
      }
      for (int a = 0; a < 3; ++a) cloud.xyz.push_back(LoadLE<float>(corner + 4 * a));
    }
  }
  if (info) *info = CloudFileInfo{CloudFormat::kStl, "binary STL vertices"};
  cloud.origin = LocalizeFloats(cloud.xyz.data(), cloud.size());
  return cloud;
}

}  // namespace ogskel::io::internal
