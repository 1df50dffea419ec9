#include "geometry/orientation.h"

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/mesh_io.h"
#include "geometry/test_meshes.h"
#include "geometry/topology.h"
#include "objects/procedural.h"

namespace dtgrasp::geometry {
namespace {

using testing::BoxMesh;

void Reverse(TriangleMesh& mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

TriangleMesh Translated(TriangleMesh mesh, const Eigen::Vector3d& d) {
  for (auto& v : mesh.vertices) v += d;
  return mesh;
}

MassProperties Mass(const TriangleMesh& mesh) { return ComputeMassProperties(mesh, AnalyzeTopology(mesh)); }

// A ball of radius 5 cm with a hollow of radius 3 cm 1 cm off its centre along +x; the
// hollow's shell wound inward (normals into the hollow: out of the material).
TriangleMesh HollowBall() {
  TriangleMesh ball = objects::MakeSphere(0.05, 3);
  TriangleMesh hollow = Translated(objects::MakeSphere(0.03, 3), {0.01, 0, 0});
  Reverse(hollow);
  Append(ball, hollow);
  return ball;
}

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

TEST(OrientationTest, AClosedRodWoundInsideOutIsTurnedOutwardHoweverLittleOfItsBoxItFills) {
  // 1 cm x 1 cm x 20 cm along the diagonal: its volume is about 1% of its bounding box,
  // but it is closed, so the sign of its volume decides.
  TriangleMesh rod = BoxMesh({-0.005, -0.005, -0.1}, {0.005, 0.005, 0.1});
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 1)).toRotationMatrix();
  for (auto& v : rod.vertices) v = R * v;
  Reverse(rod);
  ASSERT_LT(2e-5, kInsideOutVolumeFraction * rod.Bounds().volume() * 0.5);  // the case the box rule misses
  ASSERT_TRUE(Mass(rod).inverted);
  EXPECT_EQ(OrientOutward(rod), 12u);
  const MassProperties mp = Mass(rod);
  EXPECT_FALSE(mp.inverted);
  EXPECT_NEAR(mp.volume, 2e-5, 1e-12);
}

TEST(OrientationTest, ACorrectlyWoundCavityKeepsItsWinding) {
  TriangleMesh ball = HollowBall();
  const MassProperties before = Mass(ball);
  ASSERT_FALSE(before.inverted);
  // The hollow is off-centre toward +x, so the centre of mass is off toward -x:
  // -(V_hollow / (V_ball - V_hollow)) x 1 cm = -2.76 mm for ideal spheres.
  ASSERT_NEAR(before.p_OCm.x(), -0.0027551, 2e-4);
  EXPECT_EQ(OrientOutward(ball), 0u);
  const MassProperties after = Mass(ball);
  EXPECT_EQ(after.volume, before.volume);
  EXPECT_EQ(after.p_OCm, before.p_OCm);
}

TEST(OrientationTest, ACavityWoundInsideOutOrMisWoundEndsAsTheCorrectFile) {
  const TriangleMesh correct = HollowBall();
  TriangleMesh inside_out = correct;  // every shell reversed
  Reverse(inside_out);
  EXPECT_EQ(OrientOutward(inside_out), correct.triangles.size());
  EXPECT_EQ(inside_out.triangles, correct.triangles);

  // The hollow's shell wound outward like the ball's: the nesting says it is a cavity.
  TriangleMesh both_out = objects::MakeSphere(0.05, 3);
  const std::size_t outer = both_out.triangles.size();
  Append(both_out, Translated(objects::MakeSphere(0.03, 3), {0.01, 0, 0}));
  EXPECT_EQ(OrientOutward(both_out), both_out.triangles.size() - outer);
  EXPECT_EQ(both_out.triangles, correct.triangles);
}

TEST(OrientationTest, NestedShellsAlternateOutwardInwardOutward) {
  // A box in a box in a box, all wound outward in the file: material, cavity, material.
  TriangleMesh nest = BoxMesh({0, 0, 0}, {10, 10, 10});
  Append(nest, BoxMesh({2, 2, 2}, {8, 8, 8}));
  Append(nest, BoxMesh({4, 4, 4}, {6, 6, 6}));
  EXPECT_EQ(OrientOutward(nest), 12u);
  const MassProperties mp = Mass(nest);
  EXPECT_FALSE(mp.inverted);
  EXPECT_NEAR(mp.volume, 1000.0 - 216.0 + 8.0, 1e-9);
  for (std::size_t t = 12; t < 24; ++t) {  // the middle shell's normals point at its centre
    const Eigen::Vector3d c = (nest.vertices[nest.triangles[t][0]] + nest.vertices[nest.triangles[t][1]] +
                               nest.vertices[nest.triangles[t][2]]) / 3.0;
    EXPECT_LT(nest.AreaNormal(t).dot(c - Eigen::Vector3d(5, 5, 5)), 0.0) << t;
  }
}

TEST(OrientationTest, IntersectingShellsAreNotNested) {
  // Two overlapping boxes (a union written as two shells): neither encloses the other,
  // so both face outward, whichever way the file winds them.
  TriangleMesh two = BoxMesh({0, 0, 0}, {10, 10, 10});
  Append(two, BoxMesh({1, 1, 1}, {9, 9, 12}));  // pokes out of the top
  const TriangleMesh outward = two;
  EXPECT_EQ(OrientOutward(two), 0u);
  Reverse(two);
  EXPECT_EQ(OrientOutward(two), 24u);
  EXPECT_EQ(two.triangles, outward.triangles);
}

}  // namespace
}  // namespace dtgrasp::geometry
