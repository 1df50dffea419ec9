#include "bench_objects.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "objects/procedural.h"

namespace dtgrasp::bench {
namespace {

constexpr double kGap = 0.0005;  // m between a part and the body it is set against

// A box of edge lengths `size` whose lower corner is at `low`.
geometry::TriangleMesh BoxAt(const Eigen::Vector3d& size, const Eigen::Vector3d& low) {
  geometry::TriangleMesh box = objects::MakeBox(size.x(), size.y(), size.z(), 8);
  geometry::Transform(box, Eigen::Affine3d(Eigen::Translation3d(low + 0.5 * size)));
  return box;
}

// The polyline through `corners`, with points about `step` apart on each side.
std::vector<Eigen::Vector2d> Polyline(const std::vector<Eigen::Vector2d>& corners, double step) {
  std::vector<Eigen::Vector2d> out{corners.front()};
  for (std::size_t i = 1; i < corners.size(); ++i) {
    const Eigen::Vector2d a = corners[i - 1], b = corners[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

geometry::TriangleMesh ThinMug() {
  objects::MugParams p;
  p.outer_radius = 0.045;
  p.height = 0.10;
  p.handle_z = 0.055;
  p.handle_reach = 0.022;
  p.handle_bend_radius = 0.02;
  p.handle_thickness = 0.005;
  p.handle_width = 0.007;
  return objects::MakeMug(p);
}

geometry::TriangleMesh Pan() {
  constexpr double kRadius = 0.09, kHeight = 0.045, kWall = 0.003, kBase = 0.004;
  constexpr int kSegments = 96;
  // The cross-section with the axis: the base's underside, the outer wall, the rim, the
  // inner wall and the inside of the base.
  const std::vector<Eigen::Vector2d> profile =
      Polyline({{0.0, 0.0}, {kRadius, 0.0}, {kRadius, kHeight}, {kRadius - kWall, kHeight},
                {kRadius - kWall, kBase}, {0.0, kBase}},
               0.8 * 2.0 * std::numbers::pi * kRadius / kSegments);
  geometry::TriangleMesh pan = objects::MakeRevolution(profile, kSegments);
  // The handle: its end face kGap off the wall's outermost point (the ring's vertices
  // lie on the radius, the facets between them inside it).
  geometry::Append(pan, BoxAt({0.13, 0.022, 0.01}, {kRadius + kGap, -0.011, 0.028}));
  return pan;
}

geometry::TriangleMesh SprayBottle() {
  constexpr double kRadius = 0.03, kHeight = 0.16, kNeck = 0.012;
  geometry::TriangleMesh bottle = objects::MakeBottle(kRadius, kHeight, kNeck, 96);
  // The head on the lip, reaching forward (+x) over the trigger.
  geometry::Append(bottle, BoxAt({0.055, 0.03, 0.03}, {-0.02, -0.015, kHeight + kGap}));
  // The trigger hangs below the head, in front of the neck (radius 0.012 there, the lip
  // 0.014, the shoulder's rounding ends below z = 0.125).
  geometry::Append(bottle, BoxAt({0.01, 0.016, 0.03}, {0.021, -0.008, kHeight - 0.03}));
  return bottle;
}

}  // namespace

std::vector<BenchObject> HardObjects() {
  return {{"thin_mug", ThinMug()},
          {"pan", Pan()},
          {"spray_bottle", SprayBottle()},
          {"plate", objects::MakeBox(0.16, 0.11, 0.006, 40)}};
}

}  // namespace dtgrasp::bench
