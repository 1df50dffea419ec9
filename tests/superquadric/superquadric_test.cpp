#include "superquadric/superquadric.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/topology.h"
#include "math/rng.h"
#include "objects/procedural.h"

namespace dtgrasp::superquadric {
namespace {

Superquadric Posed(double a1, double a2, double a3, double e1, double e2) {
  Superquadric sq;
  sq.a = Eigen::Vector3d(a1, a2, a3);
  sq.e1 = e1;
  sq.e2 = e2;
  sq.X_OS.linear() = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  sq.X_OS.translation() = Eigen::Vector3d(0.1, 0.2, -0.3);
  return sq;
}

const std::vector<std::pair<double, double>> kExponents = {
    {0.1, 0.1}, {0.1, 2.0}, {2.0, 0.1}, {2.0, 2.0}, {1.0, 1.0}, {0.3, 1.7}, {1.5, 0.5}};

TEST(SuperquadricTest, SphereDistancesAreExact) {
  Superquadric sq;
  sq.a = Eigen::Vector3d::Constant(0.05);
  sq.X_OS.translation() = Eigen::Vector3d(1, 2, 3);
  const Eigen::Vector3d c = sq.X_OS.translation();
  EXPECT_NEAR(sq.SignedRadialDistance(c + Eigen::Vector3d(0.08, 0, 0)), 0.03, 1e-15);
  EXPECT_NEAR(sq.SignedRadialDistance(c + Eigen::Vector3d(0, 0.02, 0)), -0.03, 1e-15);
  EXPECT_NEAR(sq.RadialDistance(c + Eigen::Vector3d(0, 0.02, 0)), 0.03, 1e-15);
  EXPECT_NEAR(sq.InsideOutside(c + Eigen::Vector3d(0, 0, 0.1)), 4.0, 1e-12);
  // The centre: -radius, finite.
  EXPECT_NEAR(sq.SignedRadialDistance(c), -0.05, 1e-12);
  EXPECT_TRUE((sq.Normal(c + Eigen::Vector3d(0, 0, 0.05)) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
}

TEST(SuperquadricTest, InsideOutsideMatchesTheDefinition) {
  for (const auto& [e1, e2] : kExponents) {
    const Superquadric sq = Posed(0.03, 0.05, 0.07, e1, e2);
    const Eigen::Vector3d p_S(0.011, -0.023, 0.031);
    const double F = std::pow(std::pow(std::abs(p_S.x() / 0.03), 2 / e2) + std::pow(std::abs(p_S.y() / 0.05), 2 / e2),
                              e2 / e1) +
                     std::pow(std::abs(p_S.z() / 0.07), 2 / e1);
    const Eigen::Vector3d p_O = sq.X_OS * p_S;
    EXPECT_NEAR(sq.InsideOutside(p_O) / F, 1.0, 1e-9) << e1 << " " << e2;
    EXPECT_NEAR(sq.SignedRadialDistance(p_O), p_S.norm() * (1 - std::pow(F, -e1 / 2)), 1e-12) << e1 << " " << e2;
  }
}

TEST(SuperquadricTest, RadialProjectionLandsOnTheSurfaceAndNormalsPointOut) {
  math::Rng rng(3);
  for (const auto& [e1, e2] : kExponents) {
    const Superquadric sq = Posed(0.02, 0.06, 0.04, e1, e2);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p_O = sq.X_OS * Eigen::Vector3d(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1));
      const Eigen::Vector3d s_O = sq.RadialProjection(p_O);
      EXPECT_NEAR(sq.InsideOutside(s_O), 1.0, 1e-9);
      EXPECT_NEAR(sq.SignedRadialDistance(s_O), 0.0, 1e-14);
      EXPECT_NEAR(std::abs(sq.SignedRadialDistance(p_O)), (p_O - s_O).norm(), 1e-14);
      const Eigen::Vector3d n = sq.Normal(s_O);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      // Convex and star-shaped about the centre: the normal has a positive radial part,
      // and a small step along it leaves the solid.
      EXPECT_GT(n.dot(s_O - sq.X_OS.translation()), 0.0);
      EXPECT_GT(sq.InsideOutside(s_O + 1e-5 * n), 1.0);
    }
  }
}

TEST(SuperquadricTest, StaysFiniteAtTheCentreOnAxesAndForSharpShapes) {
  for (const auto& [e1, e2] : kExponents) {
    const Superquadric sq = Posed(0.01, 0.15, 0.05, e1, e2);
    const Eigen::Vector3d c = sq.X_OS.translation();
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e-300, 0, 0), Eigen::Vector3d(0, 0, 1e3),
                                     Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d(1e-9, 1e-9, 0.05)}) {
      const Eigen::Vector3d p = c + sq.X_OS.linear() * d;
      EXPECT_TRUE(std::isfinite(sq.SignedRadialDistance(p))) << e1 << " " << e2 << " " << d.transpose();
      EXPECT_TRUE(sq.Normal(p).allFinite());
      EXPECT_TRUE(sq.RadialProjection(p).allFinite());
      EXPECT_FALSE(std::isnan(sq.InsideOutside(p)));
    }
    EXPECT_LE(sq.SignedRadialDistance(c), -0.01 + 1e-12);
  }
}

TEST(SuperquadricTest, VolumeMatchesClosedFormsAndTheMesh) {
  Superquadric sphere;
  sphere.a = Eigen::Vector3d::Constant(0.1);
  EXPECT_NEAR(sphere.Volume(), 4.0 / 3.0 * M_PI * 1e-3, 1e-15);
  Superquadric cylinderish = sphere;  // e1 -> 0, e2 = 1: cylinder r a, height 2a
  cylinderish.e1 = 0.1;
  EXPECT_NEAR(cylinderish.Volume() / (M_PI * 0.01 * 0.2), 1.0, 0.03);
  Superquadric octahedron = sphere;  // e1 = e2 = 2: |x| + |y| + |z| <= a
  octahedron.e1 = octahedron.e2 = 2.0;
  EXPECT_NEAR(octahedron.Volume(), 4.0 / 3.0 * 1e-3, 1e-15);
  for (const auto& [e1, e2] : kExponents) {
    const Superquadric sq = Posed(0.03, 0.05, 0.07, e1, e2);
    const auto reference = objects::SuperquadricMassProperties(0.03, 0.05, 0.07, e1, e2);
    EXPECT_NEAR(sq.Volume() / reference.volume, 1.0, 1e-12);
    const geometry::TriangleMesh mesh = MakeMesh(sq, 192);
    EXPECT_NEAR(geometry::ComputeMassProperties(mesh, geometry::AnalyzeTopology(mesh)).volume / sq.Volume(), 1.0, 2e-3) << e1 << " " << e2;
  }
}

TEST(SuperquadricTest, MeshIsClosedAndPosed) {
  const Superquadric sq = Posed(0.03, 0.05, 0.07, 0.4, 1.2);
  const geometry::TriangleMesh mesh = MakeMesh(sq);
  for (const Eigen::Vector3d& v : mesh.vertices) EXPECT_NEAR(sq.InsideOutside(v), 1.0, 1e-9);
  const geometry::Topology topology = geometry::AnalyzeTopology(mesh);
  EXPECT_TRUE(topology.Watertight());
  EXPECT_TRUE(topology.ConsistentlyOriented());
  EXPECT_NEAR((geometry::ComputeMassProperties(mesh, topology).p_OCm - sq.X_OS.translation()).norm(), 0.0, 1e-9);
}

// Equal-distance sampling: no two samples closer than the spacing (to the radial
// projection's stretch), every surface point near a sample, normals analytic.
TEST(SuperquadricTest, SamplesAreNearUniformAtTheSpacing) {
  for (const auto& [e1, e2] : kExponents) {
    const Superquadric sq = Posed(0.04, 0.06, 0.09, e1, e2);
    const double h = 0.0254 / 2;
    const std::vector<SurfaceSample> samples = SampleSurface(sq, {.spacing = h, .seed = 5});
    ASSERT_GT(samples.size(), 20u);
    double closest = 1e9;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      EXPECT_NEAR(sq.InsideOutside(samples[i].p_O), 1.0, 1e-9);
      EXPECT_NEAR((samples[i].nhat_O - sq.Normal(samples[i].p_O)).norm(), 0.0, 1e-12);
      for (std::size_t j = 0; j < i; ++j) closest = std::min(closest, (samples[i].p_O - samples[j].p_O).norm());
    }
    EXPECT_GT(closest, 0.98 * h) << e1 << " " << e2;
    // Coverage: dense random surface points are within ~spacing of a sample.
    double farthest = 0.0;
    for (const SurfaceSample& s : SampleSurfaceRandom(sq, 3000, 9)) {
      double nearest = 1e9;
      for (const SurfaceSample& t : samples) nearest = std::min(nearest, (s.p_O - t.p_O).norm());
      farthest = std::max(farthest, nearest);
    }
    EXPECT_LT(farthest, 1.5 * h) << e1 << " " << e2;
    // Near-maximal packing: random sequential addition of disks of diameter h jams at
    // one point per 1.43 h^2 (hexagonal packing: 0.87 h^2).
    const double area = MakeMesh(sq, 192).SurfaceArea();
    const double per_sample = area / static_cast<double>(samples.size()) / (h * h);
    EXPECT_GT(per_sample, 1.2) << e1 << " " << e2;
    EXPECT_LT(per_sample, 1.9) << e1 << " " << e2;
  }
}

TEST(SuperquadricTest, SamplingIsDeterministic) {
  const Superquadric sq = Posed(0.04, 0.06, 0.09, 0.5, 1.0);
  const auto a = SampleSurface(sq, {.spacing = 0.01, .seed = 3});
  const auto b = SampleSurface(sq, {.spacing = 0.01, .seed = 3});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].p_O, b[i].p_O);
}

TEST(SuperquadricTest, RejectsBadParameters) {
  Superquadric sq;
  sq.a.y() = 0.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(sq.Validate(), std::invalid_argument, "a2");
  sq = Superquadric{};
  sq.e1 = 0.05;
  DTGRASP_EXPECT_THROWS_MESSAGE(sq.Validate(), std::invalid_argument, "e1");
  sq = Superquadric{};
  sq.e2 = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(sq.Validate(), std::invalid_argument, "e2");
  sq = Superquadric{};
  sq.X_OS.linear() *= 2.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(sq.Validate(), std::invalid_argument, "rotation");
  DTGRASP_EXPECT_THROWS_MESSAGE(SampleSurface(Superquadric{}, {.spacing = -1.0}), std::invalid_argument, "spacing");
  DTGRASP_EXPECT_THROWS_MESSAGE(MakeMesh(Superquadric{}, 10), std::invalid_argument, "resolution");
}

}  // namespace
}  // namespace dtgrasp::superquadric
