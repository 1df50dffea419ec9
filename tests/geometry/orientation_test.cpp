#include "geometry/orientation.h"

#include <array>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/mesh_io.h"
#include "geometry/summary.h"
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

TEST(OrientationTest, AShellPokingOutByALittleIsNotNested) {
  // A finely meshed ball (5120 triangles) that pokes 1 mm out of a box's face: about 2.5%
  // of it is outside, so sampling some of its triangles can miss that; every vertex counts.
  TriangleMesh two = BoxMesh({0, 0, 0}, {0.1, 0.1, 0.1});
  Append(two, Translated(objects::MakeSphere(0.02, 4), {0.081, 0.05, 0.05}));
  const TriangleMesh outward = two;
  EXPECT_EQ(OrientOutward(two), 0u);
  EXPECT_EQ(two.triangles, outward.triangles);
}

// An L-shaped prism (60 x 60 cm, a 30 x 30 cm notch cut out, 10 cm tall) and a box that
// overlaps it with one corner in the notch. The box's bottom is split into 30 x 30 cells
// over the part inside the L, with few, large triangles reaching into the notch: most of
// its triangles lie inside the L, but it is not enclosed.
TriangleMesh LWithAnOverlappingBox() {
  TriangleMesh m;
  auto add = [&m](double x, double y, double z) {
    m.vertices.emplace_back(x, y, z);
    return static_cast<std::uint32_t>(m.vertices.size() - 1);
  };
  const double poly[6][2] = {{0, 0}, {0.6, 0}, {0.6, 0.3}, {0.3, 0.3}, {0.3, 0.6}, {0, 0.6}};
  std::uint32_t b[6], t[6];
  for (int i = 0; i < 6; ++i) b[i] = add(poly[i][0], poly[i][1], 0.0);
  for (int i = 0; i < 6; ++i) t[i] = add(poly[i][0], poly[i][1], 0.1);
  for (const auto& c : {std::array<int, 3>{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}}) {
    m.triangles.push_back({b[c[0]], b[c[2]], b[c[1]]});
    m.triangles.push_back({t[c[0]], t[c[1]], t[c[2]]});
  }
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    m.triangles.push_back({b[i], b[j], t[j]});
    m.triangles.push_back({b[i], t[j], t[i]});
  }
  const int n = 30;
  const double x0 = 0.03, x1 = 0.45, z0 = 0.02, z1 = 0.08;
  std::vector<double> cs;
  for (int i = 0; i < n; ++i) cs.push_back(x0 + (0.299 - x0) * i / (n - 1));
  cs.push_back(x1);
  std::vector<std::vector<std::uint32_t>> g(n + 1, std::vector<std::uint32_t>(n + 1));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) g[i][j] = add(cs[i], cs[j], z0);
  const std::uint32_t t00 = add(x0, x0, z1), t10 = add(x1, x0, z1), t11 = add(x1, x1, z1), t01 = add(x0, x1, z1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({g[i][j], g[i + 1][j + 1], g[i + 1][j]});
      m.triangles.push_back({g[i][j], g[i][j + 1], g[i + 1][j + 1]});
    }
  m.triangles.push_back({t00, t10, t11});
  m.triangles.push_back({t00, t11, t01});
  for (int i = 0; i < n; ++i) m.triangles.push_back({g[i][0], g[i + 1][0], t00});
  m.triangles.push_back({g[n][0], t10, t00});
  for (int j = 0; j < n; ++j) m.triangles.push_back({g[n][j], g[n][j + 1], t10});
  m.triangles.push_back({g[n][n], t11, t10});
  for (int i = n; i > 0; --i) m.triangles.push_back({g[i][n], g[i - 1][n], t11});
  m.triangles.push_back({g[0][n], t01, t11});
  for (int j = n; j > 0; --j) m.triangles.push_back({g[0][j], g[0][j - 1], t01});
  m.triangles.push_back({g[0][0], t00, t01});
  return m;
}

TEST(OrientationTest, AShellReachingIntoANotchWithFewTrianglesIsNotNested) {
  TriangleMesh mesh = LWithAnOverlappingBox();
  ASSERT_TRUE(AnalyzeTopology(mesh).Watertight());
  const TriangleMesh outward = mesh;
  EXPECT_EQ(OrientOutward(mesh), 0u);
  EXPECT_EQ(mesh.triangles, outward.triangles);
}

TEST(OrientationTest, ManyCavitiesInAFineShellAreAllTurnedInward) {
  // 1000 small cube cavities in a 20k-triangle ball: nesting is decided per cavity from
  // its 8 vertices, each a walk of one grid cell of the ball (no all-pairs of triangles).
  TriangleMesh mesh = objects::MakeSphere(0.1, 5);
  const std::size_t ball = mesh.triangles.size();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k) {
        const Eigen::Vector3d lo(-0.05 + 0.01 * i, -0.05 + 0.01 * j, -0.05 + 0.01 * k);
        Append(mesh, BoxMesh(lo, lo + Eigen::Vector3d(0.005, 0.005, 0.005)));  // wound outward
      }
  EXPECT_EQ(OrientOutward(mesh), mesh.triangles.size() - ball);  // every cavity turned inward
  const MassProperties mp = Mass(mesh);
  EXPECT_FALSE(mp.inverted);
  EXPECT_NEAR(mp.volume, Mass(objects::MakeSphere(0.1, 5)).volume - 1000 * 1.25e-7, 1e-12);
}

// inspect reports the file as wound; when the simulation's orientation changes the mass
// properties ε uses (a cavity wound outward), it says so and gives the simulation's values.
TEST(OrientationTest, TheSummarySaysWhenTheSimulationsMassPropertiesDiffer) {
  const auto note = [](const TriangleMesh& mesh) -> std::string {
    LoadedMesh loaded;
    loaded.mesh = mesh;
    for (const std::string& w : Summarize(loaded, "test", LengthUnit::kMetre).warnings)
      if (w.find("the simulation orients the winding first") != std::string::npos) return w;
    return "";
  };
  TriangleMesh both_out = objects::MakeSphere(0.05, 3);
  Append(both_out, Translated(objects::MakeSphere(0.03, 3), {0.01, 0, 0}));
  const std::string w = note(both_out);
  std::ostringstream volume;
  volume << Mass(HollowBall()).volume;
  EXPECT_NE(w.find("the volume is " + volume.str() + " m^3"), std::string::npos) << w;
  EXPECT_EQ(note(HollowBall()), "");  // correctly wound: the file's values are the simulation's
  TriangleMesh inside_out = objects::MakeSphere(0.05, 3);
  Reverse(inside_out);
  EXPECT_EQ(note(inside_out), "");  // the file's mass properties are already those of the solid
}

}  // namespace
}  // namespace dtgrasp::geometry
