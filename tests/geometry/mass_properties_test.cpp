#include "geometry/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/test_meshes.h"

namespace dtgrasp::geometry {
namespace {

using testing::BoxMesh;

// Analytic inertia of a solid box about its centre, density 1.
Eigen::Matrix3d BoxInertia(const Eigen::Vector3d& s) {
  const double m = s.prod();
  return Eigen::Vector3d(m / 12 * (s.y() * s.y() + s.z() * s.z()), m / 12 * (s.x() * s.x() + s.z() * s.z()),
                         m / 12 * (s.x() * s.x() + s.y() * s.y()))
      .asDiagonal();
}

TEST(MassPropertiesTest, BoxMatchesAnalyticValues) {
  const Eigen::Vector3d lo(0.01, -0.02, 0.03), hi(0.07, 0.07, 0.17);
  const TriangleMesh box = BoxMesh(lo, hi);
  const MassProperties mp = ComputeMassProperties(box, AnalyzeTopology(box));
  const Eigen::Vector3d s = hi - lo;
  EXPECT_EQ(mp.model, MassProperties::Model::kSolid);
  EXPECT_FALSE(mp.inverted);
  EXPECT_NEAR(mp.volume, s.prod(), 1e-15);
  EXPECT_TRUE(mp.p_OCm.isApprox((lo + hi) / 2, 1e-12));
  EXPECT_TRUE(mp.I_Cm_unit.isApprox(BoxInertia(s), 1e-10)) << mp.I_Cm_unit;
  EXPECT_NEAR(mp.max_radius, s.norm() / 2, 1e-12);
  EXPECT_NEAR(mp.area, 2 * (s.x() * s.y() + s.y() * s.z() + s.x() * s.z()), 1e-15);
}

TEST(MassPropertiesTest, FarFromOriginKeepsPrecision) {
  const Eigen::Vector3d offset(1000.0, -2000.0, 500.0);
  const TriangleMesh box = BoxMesh(offset, offset + Eigen::Vector3d(0.1, 0.2, 0.3));
  const MassProperties mp = ComputeMassProperties(box, AnalyzeTopology(box));
  EXPECT_NEAR(mp.volume, 0.006, 1e-12);
  EXPECT_TRUE(mp.I_Cm_unit.isApprox(BoxInertia({0.1, 0.2, 0.3}), 1e-6));
}

TEST(MassPropertiesTest, InwardWindingIsReportedAndCorrected) {
  TriangleMesh box = BoxMesh({0, 0, 0}, {1, 2, 3});
  for (auto& t : box.triangles) std::swap(t[1], t[2]);
  const MassProperties mp = ComputeMassProperties(box, AnalyzeTopology(box));
  EXPECT_TRUE(mp.inverted);
  EXPECT_NEAR(mp.volume, 6.0, 1e-12);
  EXPECT_TRUE(mp.I_Cm_unit.isApprox(BoxInertia({1, 2, 3}), 1e-12));
}

TEST(MassPropertiesTest, OpenMeshFallsBackToShell) {
  TriangleMesh box = BoxMesh({-1, -1, -1}, {1, 1, 1});
  box.triangles.erase(box.triangles.begin() + 2, box.triangles.begin() + 4);  // remove the top face (z = +1)
  const MassProperties mp = ComputeMassProperties(box, AnalyzeTopology(box));
  EXPECT_EQ(mp.model, MassProperties::Model::kShell);
  // Five unit faces of area 4: the centroid moves away from the missing face (z = +1).
  EXPECT_NEAR(mp.area, 20.0, 1e-12);
  EXPECT_NEAR(mp.p_OCm.x(), 0.0, 1e-12);
  EXPECT_NEAR(mp.p_OCm.y(), 0.0, 1e-12);
  EXPECT_NEAR(mp.p_OCm.z(), -4.0 / 20.0, 1e-12);
  EXPECT_GT(mp.volume, 0.0);
  EXPECT_TRUE(mp.I_Cm_unit.allFinite());
  EXPECT_GT(mp.I_Cm_unit.eigenvalues().real().minCoeff(), 0.0);
}

TEST(MassPropertiesTest, InwardWoundOpenShellIsReportedInverted) {
  TriangleMesh box = BoxMesh({-1, -1, -1}, {1, 1, 1});
  box.triangles.erase(box.triangles.begin() + 2, box.triangles.begin() + 4);  // open top
  EXPECT_FALSE(ComputeMassProperties(box, AnalyzeTopology(box)).inverted);
  for (auto& t : box.triangles) std::swap(t[1], t[2]);
  const MassProperties mp = ComputeMassProperties(box, AnalyzeTopology(box));
  EXPECT_EQ(mp.model, MassProperties::Model::kShell);
  EXPECT_TRUE(mp.inverted);
  // A flat open patch encloses nothing: never "inverted".
  TriangleMesh patch;
  patch.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  patch.triangles = {{0, 2, 1}};
  EXPECT_FALSE(ComputeMassProperties(patch, AnalyzeTopology(patch)).inverted);
}

TEST(MassPropertiesTest, FlatClosedMeshIsAShell) {
  // Two triangles back to back: closed, zero volume.
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};
  const MassProperties mp = ComputeMassProperties(flat, AnalyzeTopology(flat));
  EXPECT_EQ(mp.model, MassProperties::Model::kShell);
  EXPECT_TRUE(mp.p_OCm.isApprox(Eigen::Vector3d(1.0 / 3, 1.0 / 3, 0), 1e-12));
}

TEST(MassPropertiesTest, ZeroAreaThrows) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}};
  DTGRASP_EXPECT_THROWS_MESSAGE(ComputeMassProperties(m, AnalyzeTopology(m)), MeshError, "no surface area");
}

}  // namespace
}  // namespace dtgrasp::geometry
