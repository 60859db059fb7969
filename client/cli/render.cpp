#include "render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "font.h"

namespace ogskel::cli {
namespace {

constexpr Rgb kBackground{255, 255, 255};
constexpr Rgb kChrome{242, 243, 246};
constexpr Rgb kFrame{200, 203, 210};
constexpr Rgb kText{40, 44, 52};
constexpr Rgb kMuted{110, 115, 125};
constexpr Rgb kPoints{45, 50, 62};
constexpr Rgb kEdge{214, 36, 36};
constexpr Rgb kNode{120, 10, 10};
constexpr Rgb kEndpoint{25, 95, 225};
constexpr Rgb kJunction{10, 160, 70};
constexpr Rgb kIsolated{235, 140, 0};
constexpr Rgb kWhite{255, 255, 255};

struct Rect {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
};

void Blend(Image& img, const Rect& clip, int x, int y, Rgb c, double alpha) {
  if (x < clip.x0 || y < clip.y0 || x >= clip.x1 || y >= clip.y1 || alpha <= 0) return;
  alpha = std::min(alpha, 1.0);
  std::uint8_t* p = img.at(x, y);
  for (int k = 0; k < 3; ++k)
    p[k] = static_cast<std::uint8_t>(std::lround(p[k] * (1 - alpha) + c[k] * alpha));
}

void FillRect(Image& img, const Rect& r, Rgb c) {
  for (int y = std::max(0, r.y0); y < std::min(img.height, r.y1); ++y)
    for (int x = std::max(0, r.x0); x < std::min(img.width, r.x1); ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
}

void StrokeRect(Image& img, const Rect& r, Rgb c) {
  FillRect(img, {r.x0, r.y0, r.x1, r.y0 + 1}, c);
  FillRect(img, {r.x0, r.y1 - 1, r.x1, r.y1}, c);
  FillRect(img, {r.x0, r.y0, r.x0 + 1, r.y1}, c);
  FillRect(img, {r.x1 - 1, r.y0, r.x1, r.y1}, c);
}

// Anti-aliased thick segment (round caps) of half-width hw.
void DrawLine(Image& img, const Rect& clip, double ax, double ay, double bx, double by, double hw,
              Rgb c) {
  const int x0 = static_cast<int>(std::floor(std::min(ax, bx) - hw - 1));
  const int x1 = static_cast<int>(std::ceil(std::max(ax, bx) + hw + 1));
  const int y0 = static_cast<int>(std::floor(std::min(ay, by) - hw - 1));
  const int y1 = static_cast<int>(std::ceil(std::max(ay, by) + hw + 1));
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  for (int y = std::max(y0, clip.y0); y <= std::min(y1, clip.y1 - 1); ++y)
    for (int x = std::max(x0, clip.x0); x <= std::min(x1, clip.x1 - 1); ++x) {
      const double px = x + 0.5 - ax, py = y + 0.5 - ay;
      const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
      const double d = std::hypot(px - t * dx, py - t * dy);
      Blend(img, clip, x, y, c, hw + 0.5 - d);
    }
}

void DrawDisc(Image& img, const Rect& clip, double cx, double cy, double r, Rgb c) {
  DrawLine(img, clip, cx, cy, cx, cy, r, c);
}

struct Projection {
  int u, v;          // axes shown right and up
  double v_sign;     // +1: the v axis points up on screen, -1: down
  const char* label;
};

Projection ProjectionOf(View view) {
  switch (view) {
    case View::kFront: return {0, 1, 1, "FRONT  X-Y"};
    case View::kSide: return {2, 1, 1, "SIDE  Z-Y"};
    case View::kTop: return {0, 2, -1, "TOP  X-Z"};
  }
  return {0, 1, 1, "?"};
}

std::string Plural(std::uint64_t n, std::string_view one, std::string_view many) {
  return absl::StrCat(n, " ", std::string(n == 1 ? one : many));
}

}  // namespace

std::string_view ViewName(View view) {
  switch (view) {
    case View::kFront: return "front";
    case View::kSide: return "side";
    case View::kTop: return "top";
  }
  return "?";
}

absl::StatusOr<std::vector<View>> ParseViews(std::string_view text) {
  if (text == "all") return std::vector<View>{View::kFront, View::kSide, View::kTop};
  std::vector<View> views;
  const std::string joined(text);
  for (absl::string_view piece : absl::StrSplit(joined, ',')) {
    const std::string word(piece);
    bool found = false;
    for (View v : {View::kFront, View::kSide, View::kTop}) {
      if (word != ViewName(v)) continue;
      if (std::find(views.begin(), views.end(), v) != views.end())
        return absl::InvalidArgumentError(absl::StrCat("view '", word, "' given twice"));
      views.push_back(v);
      found = true;
    }
    if (!found)
      return absl::InvalidArgumentError(absl::StrCat(
          "unknown view '", word, "' (expected front, side, top or all)"));
  }
  return views;
}

Image Render(PointCloudView cloud, const Skeleton* skeleton, const RenderOptions& options) {
  std::vector<View> views = options.views;
  if (views.empty()) views = {View::kFront, View::kSide, View::kTop};
  const int n = static_cast<int>(views.size());
  const int pw = std::max(64, options.width) / n;  // panel width = panel height
  const int fs = std::max(1, pw / 200);             // font scale
  const int header = 11 * fs;
  const int footer = 13 * fs;
  Image img(pw * n, header + pw + footer, kBackground[0], kBackground[1], kBackground[2]);
  FillRect(img, {0, 0, img.width, header}, kChrome);
  FillRect(img, {0, header + pw, img.width, img.height}, kChrome);

  // Common bounds of points and nodes.
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  auto extend = [&](double x, double y, double z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  };
  for (std::size_t i = 0; i < cloud.size; ++i)
    extend(cloud.point(i)[0], cloud.point(i)[1], cloud.point(i)[2]);
  if (skeleton)
    for (const SkeletonNode& node : skeleton->nodes)
      extend(node.position[0], node.position[1], node.position[2]);
  if (!(lo[0] <= hi[0])) lo = hi = {0, 0, 0};
  double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(extent > 0)) extent = 1;
  const double margin = 0.07 * pw;
  const double scale = (pw - 2 * margin) / extent;
  const std::array<double, 3> centre{(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2,
                                     (lo[2] + hi[2]) / 2};

  // Splat size from the point density: sparse clouds get larger dots.
  const double spacing = cloud.size > 0 ? pw / std::sqrt(double(cloud.size)) : 1.0;
  const double splat = std::clamp(0.3 * spacing, 0.7, 3.0);
  const double line_hw = std::max(1.2, pw / 400.0);

  std::vector<std::uint32_t> degree;
  if (skeleton) {
    degree.assign(skeleton->nodes.size(), 0);
    for (const auto& e : skeleton->edges)
      if (e[0] < degree.size() && e[1] < degree.size()) ++degree[e[0]], ++degree[e[1]];
  }

  for (int vi = 0; vi < n; ++vi) {
    const Projection proj = ProjectionOf(views[vi]);
    const int x0 = vi * pw;
    const Rect panel{x0, header, x0 + pw, header + pw};
    auto to_screen = [&](double pu, double pv, double& sx, double& sy) {
      sx = x0 + pw / 2.0 + (pu - centre[proj.u]) * scale;
      sy = header + pw / 2.0 - proj.v_sign * (pv - centre[proj.v]) * scale;
    };

    // Points: accumulate splat coverage, then shade by density.
    std::vector<float> density(std::size_t(pw) * pw, 0.f);
    const int reach = static_cast<int>(std::ceil(splat + 0.5));
    for (std::size_t i = 0; i < cloud.size; ++i) {
      const float* p = cloud.point(i);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      double sx, sy;
      to_screen(p[proj.u], p[proj.v], sx, sy);
      sx -= x0;
      sy -= header;
      const int cx = static_cast<int>(std::floor(sx)), cy = static_cast<int>(std::floor(sy));
      for (int y = cy - reach; y <= cy + reach; ++y) {
        if (y < 0 || y >= pw) continue;
        for (int x = cx - reach; x <= cx + reach; ++x) {
          if (x < 0 || x >= pw) continue;
          const double d = std::hypot(x + 0.5 - sx, y + 0.5 - sy);
          const double w = std::clamp(splat + 0.5 - d, 0.0, 1.0);
          if (w > 0) density[std::size_t(y) * pw + x] += static_cast<float>(w);
        }
      }
    }
    double sum = 0;
    std::size_t covered = 0;
    for (float d : density)
      if (d > 0) sum += d, ++covered;
    const double d0 = covered > 0 ? 0.8 * sum / covered : 1.0;
    for (int y = 0; y < pw; ++y)
      for (int x = 0; x < pw; ++x) {
        const float d = density[std::size_t(y) * pw + x];
        if (d > 0) Blend(img, panel, x0 + x, header + y, kPoints, 0.9 * (1 - std::exp(-d / d0)));
      }

    // Skeleton: edges, then plain nodes, then endpoints and junctions on top.
    if (skeleton) {
      const auto& nodes = skeleton->nodes;
      auto screen_of = [&](std::uint32_t i, double& sx, double& sy) {
        to_screen(nodes[i].position[proj.u], nodes[i].position[proj.v], sx, sy);
      };
      for (const auto& e : skeleton->edges) {
        if (e[0] >= nodes.size() || e[1] >= nodes.size()) continue;
        double ax, ay, bx, by;
        screen_of(e[0], ax, ay);
        screen_of(e[1], bx, by);
        DrawLine(img, panel, ax, ay, bx, by, line_hw, kEdge);
      }
      for (int pass = 0; pass < 3; ++pass)  // plain nodes, endpoints, junctions
        for (std::uint32_t i = 0; i < nodes.size(); ++i) {
          double sx, sy;
          screen_of(i, sx, sy);
          const std::uint32_t deg = degree[i];
          const bool special = deg != 2;
          if (pass != (deg == 2 ? 0 : deg < 3 ? 1 : 2)) continue;
          if (!special) {
            DrawDisc(img, panel, sx, sy, line_hw * 1.1, kNode);
            continue;
          }
          const Rgb c = deg == 0 ? kIsolated : deg == 1 ? kEndpoint : kJunction;
          const double r = line_hw * (deg >= 3 ? 2.6 : 2.2);
          DrawDisc(img, panel, sx, sy, r + 1.2, kWhite);
          DrawDisc(img, panel, sx, sy, r, c);
        }
    }

    // Axis gizmo in a corner: the u axis to the right, the v axis up (or down).
    {
      const double len = 0.06 * pw;
      const double ox = x0 + 0.5 * margin;
      const double oy = proj.v_sign > 0 ? header + pw - 0.5 * margin : header + 0.5 * margin;
      const double vy = oy - proj.v_sign * len;
      const double hw = std::max(0.8, fs * 0.5);
      DrawLine(img, panel, ox, oy, ox + len, oy, hw, kMuted);
      DrawLine(img, panel, ox + len, oy, ox + len - 0.3 * len, oy - 0.18 * len, hw, kMuted);
      DrawLine(img, panel, ox + len, oy, ox + len - 0.3 * len, oy + 0.18 * len, hw, kMuted);
      DrawLine(img, panel, ox, oy, ox, vy, hw, kMuted);
      const double back = proj.v_sign * 0.3 * len;
      DrawLine(img, panel, ox, vy, ox - 0.18 * len, vy + back, hw, kMuted);
      DrawLine(img, panel, ox, vy, ox + 0.18 * len, vy + back, hw, kMuted);
      const char names[3][2] = {"X", "Y", "Z"};
      DrawText(img, static_cast<int>(ox + len + 2 * fs), static_cast<int>(oy - 3.5 * fs),
               names[proj.u], fs, kMuted);
      DrawText(img, static_cast<int>(ox - 2.5 * fs),
               static_cast<int>(proj.v_sign > 0 ? vy - 9 * fs : vy + 2 * fs), names[proj.v], fs,
               kMuted);
    }

    StrokeRect(img, {panel.x0 + 1, panel.y0, panel.x1 - 1, panel.y1}, kFrame);
    const int tw = TextWidth(proj.label, fs);
    DrawText(img, x0 + (pw - tw) / 2, 2 * fs, proj.label, fs, kText);
  }

  // Footer: what is shown, and the legend.
  const int ffs = std::max(1, (2 * fs + 1) / 3);  // footer font scale
  std::string summary = options.title.empty() ? "" : options.title + "  |  ";
  summary += Plural(cloud.size, "POINT", "POINTS");
  if (skeleton) {
    const SkeletonTopology t = ComputeTopology(*skeleton);
    summary += absl::StrCat("  |  ", Plural(skeleton->nodes.size(), "NODE", "NODES"), ", ",
                            Plural(skeleton->edges.size(), "EDGE", "EDGES"), ", ",
                            Plural(t.cycles, "CYCLE", "CYCLES"), ", ",
                            Plural(t.components, "COMPONENT", "COMPONENTS"));
  }
  const int ty = header + pw + (footer - TextHeight(ffs)) / 2;
  int legend_x = img.width;
  if (skeleton) {
    const std::pair<Rgb, const char*> items[] = {
        {kEdge, "EDGE"}, {kEndpoint, "ENDPOINT"}, {kJunction, "JUNCTION"}};
    int x = img.width - 3 * ffs;
    const Rect all{0, 0, img.width, img.height};
    for (int k = 2; k >= 0; --k) {
      x -= TextWidth(items[k].second, ffs);
      DrawText(img, x, ty, items[k].second, ffs, kText);
      x -= 6 * ffs;
      DrawDisc(img, all, x + 2 * ffs, ty + 3.5 * ffs, 2.4 * ffs, items[k].first);
      x -= 8 * ffs;
    }
    legend_x = x;
  }
  const int max_chars = std::max(0, (legend_x - 8 * ffs) / (6 * ffs));
  if (static_cast<int>(summary.size()) > max_chars)
    summary = max_chars > 3 ? summary.substr(0, max_chars - 3) + "..." : "";
  DrawText(img, 3 * ffs, ty, summary, ffs, kText);
  return img;
}

}  // namespace ogskel::cli
