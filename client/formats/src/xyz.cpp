// XYZ / TXT / CSV: one point per line, columns separated by whitespace, commas
// or semicolons. An optional header line (first content line whose first
// token is not a number) is skipped; when it names columns x, y and z
// (any case, a leading "//" allowed) those columns are used, otherwise the
// first three. Extra columns are ignored; '#' starts a comment; blank lines
// are skipped.
#include <algorithm>
#include <array>

#include "common.h"
#include "formats_internal.h"

namespace ogskel::io::internal {
namespace {

inline bool IsSep(char c) { return IsSpace(c) || c == ',' || c == ';'; }

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace

absl::StatusOr<PointCloud> ParseXyz(std::string_view bytes, std::string_view name,
                                    CloudFileInfo* info, std::uint64_t max_points) {
  // Text is read in double precision, then made relative to the origin
  // (local_frame.h) before it becomes float.
  std::vector<double> xyz;
  // One point per line; a point line has at least 6 bytes ("1 2 3\n").
  std::size_t lines = static_cast<std::size_t>(std::count(bytes.begin(), bytes.end(), '\n')) + 1;
  std::size_t cap = std::min(lines, bytes.size() / 6 + 1);
  if (max_points > 0) cap = static_cast<std::size_t>(std::min<std::uint64_t>(cap, max_points));
  xyz.reserve(3 * cap);
  std::array<std::size_t, 3> col = {0, 1, 2};
  std::size_t last_col = 2;
  bool first_content = true;
  bool had_header = false;
  std::string_view rest = bytes;
  std::size_t line_no = 0;
  std::array<std::string_view, 3> tok;
  while (!rest.empty()) {
    std::string_view line = NextLine(rest);
    ++line_no;
    std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    // Scan tokens up to the last column needed.
    std::size_t i = 0, c = 0;
    const std::size_t len = line.size();
    std::size_t first_begin = 0, first_end = 0;
    while (i < len && c <= last_col) {
      while (i < len && IsSep(line[i])) ++i;
      if (i >= len) break;
      std::size_t b = i;
      while (i < len && !IsSep(line[i])) ++i;
      if (c == 0) first_begin = b, first_end = i;
      for (std::size_t a = 0; a < 3; ++a) {
        if (col[a] == c) tok[a] = line.substr(b, i - b);
      }
      ++c;
    }
    if (c == 0) continue;  // blank or comment-only
    if (first_content) {
      first_content = false;
      float probe;
      if (!ParseFloat(line.substr(first_begin, first_end - first_begin), &probe)) {
        // A header line: look for named x, y, z columns.
        had_header = true;
        std::string_view h = StripSpace(line);
        if (h.substr(0, 2) == "//") h.remove_prefix(2);
        std::vector<std::string> names;
        std::size_t j = 0;
        while (j < h.size()) {
          while (j < h.size() && IsSep(h[j])) ++j;
          std::size_t b = j;
          while (j < h.size() && !IsSep(h[j])) ++j;
          if (j > b) names.push_back(Lower(h.substr(b, j - b)));
        }
        std::array<std::size_t, 3> named;
        bool all = true;
        for (std::size_t a = 0; a < 3; ++a) {
          const char* want[3] = {"x", "y", "z"};
          auto it = std::find(names.begin(), names.end(), want[a]);
          all = all && it != names.end();
          if (it != names.end()) named[a] = static_cast<std::size_t>(it - names.begin());
        }
        if (all) {
          col = named;
          last_col = *std::max_element(col.begin(), col.end());
        }
        continue;
      }
    }
    if (c <= last_col) {
      return Invalid(name, "line ", line_no, ": expected at least ", last_col + 1,
                     " columns (x y z), found ", c);
    }
    if (max_points > 0 && xyz.size() / 3 == max_points) {
      return CheckPointLimit(name, max_points + 1, max_points);
    }
    for (std::size_t a = 0; a < 3; ++a) {
      double v;
      if (!ParseDouble(tok[a], &v)) {
        return Invalid(name, "line ", line_no, ": ", std::string(1, "xyz"[a]), " is not a number: ", Quote(tok[a]));
      }
      xyz.push_back(v);
    }
  }
  PointCloud cloud;
  ReserveFloats(&cloud.xyz, xyz.size());
  cloud.xyz.resize(xyz.size());
  cloud.origin = LocalizeDoubles(xyz.data(), xyz.size() / 3, cloud.xyz.data());
  if (info) {
    info->format = CloudFormat::kXyz;
    info->variant = had_header ? "ascii with header" : "ascii";
  }
  return cloud;
}

absl::StatusOr<std::string> SerializeXyz(PointCloudView cloud, CloudEncoding encoding) {
  if (encoding != CloudEncoding::kBinary && encoding != CloudEncoding::kAscii) {
    return absl::InvalidArgumentError("XYZ is ascii only");
  }
  std::string out;
  out.reserve(cloud.size * 30);
  for (std::size_t i = 0; i < cloud.size; ++i) {
    const float* p = cloud.point(i);
    AppendFloat(&out, p[0]);
    out += ' ';
    AppendFloat(&out, p[1]);
    out += ' ';
    AppendFloat(&out, p[2]);
    out += '\n';
  }
  return out;
}

}  // namespace ogskel::io::internal
