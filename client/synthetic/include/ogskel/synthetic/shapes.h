// ogskel/synthetic/shapes.h: synthetic scans of tube-like shapes (and one
// plate) with known skeletons, for the demo, the tests and the benchmarks. Deterministic for a
// given seed on every platform (own PRNG and distributions, no std:: ones).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace ogskel::synthetic {

enum class Shape {
  kTube,    // straight tube: skeleton one path, 2 ends
  kRing,    // torus: one cycle
  kY,       // three tubes from one junction: 3 ends, 1 junction
  kGenus2,  // two tori fused side by side (figure eight): 2 cycles
  kTree,    // a branching tree (trunk, branches, twigs): leaves = tips
  // Several loops and junctions (issue 8):
  kWindows,      // "windows": a 2x2 window frame of straight bars: 4 cycles
  kEightBridge,  // "eight_bridge": two separate rings joined by a short bar: 2 cycles
  kPretzel,      // "pretzel": three tori fused in a row: 3 cycles
  kTree3,        // "tree3": binary tree of 3 levels above the trunk, twigs under 2 diameters long
  kPlate,        // "plate": a flat plate with 3x3 round through-holes: 9 cycles (not capsules)
};

// Every shape, in enum order.
inline constexpr Shape kAllShapes[] = {Shape::kTube,    Shape::kRing,        Shape::kY,
                                       Shape::kGenus2,  Shape::kTree,        Shape::kWindows,
                                       Shape::kEightBridge, Shape::kPretzel, Shape::kTree3,
                                       Shape::kPlate};

// Names: "tube", "ring", "y", "genus2", "tree", "windows", "eight_bridge",
// "pretzel", "tree3", "plate".
absl::StatusOr<Shape> ParseShape(std::string_view name);
std::string_view ShapeName(Shape shape);

struct ScanOptions {
  std::uint64_t points = 20000;   // points on the surface (before outliers)
  double noise = 0.0;             // Gaussian noise sigma, relative to the tube radius
  int holes = 0;                  // number of random holes cut into the surface
  double hole_radius = 1.0;       // hole radius relative to the tube radius
  double outliers = 0.0;          // extra uniform points in the bounding box, fraction of points
  bool one_sided = false;         // single-station scan: only surface facing +view_direction
  std::array<double, 3> view_direction{0, 0, 1};  // from the object towards the scanner
  double density_gradient = 0.0;  // 0 uniform; g > 0: density varies by (1+g) : 1 along the shape
  bool random_rotation = false;   // rotate the whole scan by a random rotation
  std::uint64_t seed = 1;
  double radius = 1.0;            // tube radius (plate: thickness / 2); shapes are about 10-25 radii long
};

// The ground truth: the curve skeleton as polylines, in the output frame.
struct GroundTruth {
  std::vector<std::vector<std::array<double, 3>>> curves;
  int cycles = 0;     // independent cycles of the true skeleton
  int endpoints = 0;  // free ends
  int junctions = 0;  // branching points
};

struct Scan {
  std::vector<float> xyz;  // interleaved x, y, z
  GroundTruth truth;
};

// GenerateScan samples the surface area-uniformly and returns exactly
// options.points surface points (one-sided, density-gradient and union
// rejections are redrawn), minus those cut by holes, followed by
// round(outliers * points) outliers. Each random decision has its own stream:
// switching noise, rotation, holes or outliers on leaves the other samples as
// they were (holes only remove points; rotation only rotates them).
Scan GenerateScan(Shape shape, const ScanOptions& options);

}  // namespace ogskel::synthetic
