#include "geometry/ring_stack.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/topology.h"

namespace dtgrasp::geometry {
namespace {

// A unit-radius "bicone": south pole, rings of 8, 16, 8 vertices on the unit circle at
// z = -0.5, 0, 0.5 (counter-clockwise seen from +z), north pole.
Eigen::Vector3d Bicone(int ring, int k, const std::vector<int>& count) {
  if (ring == 0) return {0, 0, -1};
  if (ring == static_cast<int>(count.size()) - 1) return {0, 0, 1};
  const double phi = 2.0 * std::numbers::pi * k / count[static_cast<std::size_t>(ring)];
  const double r = ring == 2 ? 1.0 : 0.5;
  return {r * std::cos(phi), r * std::sin(phi), 0.5 * (ring - 2)};
}

TEST(RingStackTest, AStackOfRingsIsClosedAndWoundOutward) {
  const std::vector<int> count = {1, 8, 16, 8, 1};
  const RingStack s = BuildRingStack(count, [&](int ring, int k) { return Bicone(ring, k, count); });
  EXPECT_EQ(s.mesh.vertices.size(), 34u);
  // Poles: 8 triangles each; 8 -> 16 and 16 -> 8: 3 per cell of the smaller ring.
  EXPECT_EQ(s.mesh.triangles.size(), 8u + 24u + 24u + 8u);
  const Topology topology = AnalyzeTopology(s.mesh);
  EXPECT_TRUE(topology.Watertight());
  EXPECT_TRUE(topology.ConsistentlyOriented());
  EXPECT_FALSE(ComputeMassProperties(s.mesh, topology).inverted);
  EXPECT_EQ(s.Vertex(2, 16), s.Vertex(2, 0));  // k modulo the ring's count
  EXPECT_EQ(s.Vertex(2, -1), s.Vertex(2, 15));
}

TEST(RingStackTest, CountsThatBreakTheRulesAreRefused) {
  const auto at = [](int, int) { return Eigen::Vector3d::Zero(); };
  DTGRASP_EXPECT_THROWS_MESSAGE(BuildRingStack({8}, at), std::invalid_argument, "1 rings");
  DTGRASP_EXPECT_THROWS_MESSAGE(BuildRingStack({8, 1, 8}, at), std::invalid_argument, "ring 1 has 1 vertices");
  DTGRASP_EXPECT_THROWS_MESSAGE(BuildRingStack({1, 1}, at), std::invalid_argument, "two poles");
  DTGRASP_EXPECT_THROWS_MESSAGE(BuildRingStack({8, 24}, at), std::invalid_argument, "factor 2");
}

TEST(RingStackTest, RingCountsHalveTowardThePoles) {
  // Relative sizes 0 (pole), 0.3, 1, 0.3, 0: the small rings get fewer vertices, but
  // neighbours stay within a factor 2 and the poles get one.
  const std::vector<int> count = RingCounts({0.0, 0.3, 1.0, 0.3, 0.0}, 32);
  ASSERT_EQ(count.size(), 5u);
  EXPECT_EQ(count[0], 1);
  EXPECT_EQ(count[2], 32);
  EXPECT_EQ(count[4], 1);
  EXPECT_LT(count[1], 32);
  EXPECT_GE(count[1], 16);  // at most a factor 2 from its neighbour
  EXPECT_EQ(count[1], count[3]);
}

}  // namespace
}  // namespace dtgrasp::geometry
