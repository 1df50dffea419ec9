// The closest points of a triangle and a box (sim/closest.h), which GraspIt!'s contacts
// are made of, against brute force: the distance from a point to a box is convex and
// 1-Lipschitz in the point, so its minimum over a fine grid of the triangle bounds the
// true distance from above and, less the grid's spacing, from below.

#include <random>

#include <gtest/gtest.h>

#include "sim/closest.h"
#include "sim/overlap.h"

namespace dtgrasp::sim::internal {
namespace {

double PointToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  return (p - p.cwiseMax(-half).cwiseMin(half)).norm();
}

TEST(ClosestTest, TriangleAndBoxAgainstAGridOfTheTriangle) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), size(0.002, 0.03);
  int disjoint = 0, parallel_faces = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::Vector3d half(size(rng), size(rng), size(rng));
    std::array<Eigen::Vector3d, 3> t;
    for (auto& v : t) v = 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (trial % 4 == 0) {
      // A triangle lying parallel to the box's +z face, just above it: the closest
      // points are not unique, any pair at the least distance will do.
      for (auto& v : t) v.z() = half.z() + 0.0001;
      ++parallel_faces;
    }
    Obb box;
    box.half = half;
    if (ObbTriangleOverlap(box, t[0], t[1], t[2])) continue;
    ++disjoint;
    SCOPED_TRACE("trial " + std::to_string(trial));
    Eigen::Vector3d p, q;
    ClosestTriangleBox(t[0], t[1], t[2], half, p, q);
    // p on the triangle, q on the box, q the box's point nearest p.
    EXPECT_LT((ClosestOnTriangle(p, t[0], t[1], t[2]) - p).norm(), 1e-12);
    EXPECT_TRUE((q.cwiseAbs() - half).maxCoeff() <= 1e-12);
    EXPECT_LT((q - p.cwiseMax(-half).cwiseMin(half)).norm(), 1e-12);
    // The distance is the least over the triangle, to the grid's spacing.
    constexpr int kGrid = 200;
    double grid_min = 1e9;
    for (int i = 0; i <= kGrid; ++i) {
      for (int j = 0; i + j <= kGrid; ++j) {
        const double a = double(i) / kGrid, b = double(j) / kGrid;
        grid_min = std::min(grid_min, PointToBox(t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]), half));
      }
    }
    const double spacing = std::max({(t[1] - t[0]).norm(), (t[2] - t[0]).norm(), (t[2] - t[1]).norm()}) / kGrid;
    const double d = (p - q).norm();
    EXPECT_LE(d, grid_min + 1e-12);
    EXPECT_GE(d, grid_min - spacing);
  }
  EXPECT_GT(disjoint, 200);
  EXPECT_GT(parallel_faces, 50);
}

TEST(ClosestTest, SegmentsInGeneralParallelAndDegenerate) {
  Eigen::Vector3d c1, c2;
  // Skew: x axis segment and a segment along y, 1 above, crossing over x = 0.3.
  EXPECT_NEAR(ClosestOnSegments({0, 0, 0}, {1, 0, 0}, {0.3, -1, 1}, {0.3, 1, 1}, c1, c2), 1.0, 1e-15);
  EXPECT_TRUE(c1.isApprox(Eigen::Vector3d(0.3, 0, 0)));
  EXPECT_TRUE(c2.isApprox(Eigen::Vector3d(0.3, 0, 1)));
  // Past an end: the nearest end point.
  EXPECT_NEAR(ClosestOnSegments({0, 0, 0}, {1, 0, 0}, {2, -1, 0}, {2, 1, 0}, c1, c2), 1.0, 1e-15);
  EXPECT_TRUE(c1.isApprox(Eigen::Vector3d(1, 0, 0)));
  // Parallel, overlapping: some pair at the least distance.
  EXPECT_NEAR(ClosestOnSegments({0, 0, 0}, {1, 0, 0}, {0.5, 0, 2}, {3, 0, 2}, c1, c2), 4.0, 1e-15);
  // A point against a segment.
  EXPECT_NEAR(ClosestOnSegments({0.5, 1, 0}, {0.5, 1, 0}, {0, 0, 0}, {1, 0, 0}, c1, c2), 1.0, 1e-15);
  EXPECT_TRUE(c2.isApprox(Eigen::Vector3d(0.5, 0, 0)));
}

}  // namespace
}  // namespace dtgrasp::sim::internal
