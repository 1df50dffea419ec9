#include "geometry/orientation.h"

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/mesh_io.h"
#include "geometry/test_meshes.h"
#include "geometry/topology.h"

namespace dtgrasp::geometry {
namespace {

using testing::BoxMesh;

TEST(OrientationTest, AConsistentOutwardMeshIsLeftAlone) {
  TriangleMesh box = BoxMesh({0, 0, 0}, {1, 2, 3});
  const TriangleMesh before = box;
  EXPECT_EQ(OrientOutward(box), 0u);
  EXPECT_EQ(box.triangles, before.triangles);
}

TEST(OrientationTest, OneFlippedFaceIsTurnedBack) {
  for (int face = 0; face < 6; ++face) {  // whichever face the search starts from
    TriangleMesh box = BoxMesh({0, 0, 0}, {1, 2, 3});
    std::swap(box.triangles[2 * face][1], box.triangles[2 * face][2]);
    std::swap(box.triangles[2 * face + 1][1], box.triangles[2 * face + 1][2]);
    ASSERT_FALSE(AnalyzeTopology(box).ConsistentlyOriented());
    EXPECT_EQ(OrientOutward(box), 2u) << face;
    const Topology topo = AnalyzeTopology(box);
    EXPECT_TRUE(topo.ConsistentlyOriented()) << face;
    const MassProperties mp = ComputeMassProperties(box, topo);
    EXPECT_FALSE(mp.inverted) << face;
    EXPECT_NEAR(mp.volume, 6.0, 1e-12) << face;
  }
}

TEST(OrientationTest, EachComponentIsTurnedOutward) {
  TriangleMesh two = BoxMesh({0, 0, 0}, {1, 1, 1});
  TriangleMesh inside_out = BoxMesh({3, 0, 0}, {4, 1, 1});
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  Append(two, inside_out);
  EXPECT_EQ(OrientOutward(two), 12u);
  const MassProperties mp = ComputeMassProperties(two, AnalyzeTopology(two));
  EXPECT_NEAR(mp.volume, 2.0, 1e-12);
  EXPECT_FALSE(mp.inverted);
}

TEST(OrientationTest, AnOpenScanWoundInsideOutIsTurnedOutward) {
  TriangleMesh wuson = LoadMesh(testing::AssimpModels() / "OFF" / "Wuson.off").mesh;
  ASSERT_TRUE(ComputeMassProperties(wuson, AnalyzeTopology(wuson)).inverted);
  EXPECT_GT(OrientOutward(wuson), 0u);
  EXPECT_FALSE(ComputeMassProperties(wuson, AnalyzeTopology(wuson)).inverted);
  // A flat patch has no inside: its winding is kept.
  TriangleMesh patch;
  patch.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  patch.triangles = {{0, 2, 1}, {1, 2, 3}};
  EXPECT_EQ(OrientOutward(patch), 0u);
}

}  // namespace
}  // namespace dtgrasp::geometry
