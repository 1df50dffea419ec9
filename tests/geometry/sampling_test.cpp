#include "geometry/sampling.h"

#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/test_meshes.h"
#include "math/rng.h"

namespace dtgrasp::geometry {
namespace {

// A fan of triangles around the z axis whose areas grow 1 : 2 : ... : k, so an
// area-weighted sampler and a per-triangle-uniform one differ clearly.
TriangleMesh UnequalFan(int k) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, 0);
  double angle = 0.0;
  const double step = 2.0 * M_PI / k;
  for (int i = 0; i <= k; ++i) {
    const double r = 0.02 * std::sqrt(1.0 + i);
    m.vertices.emplace_back(r * std::cos(angle), r * std::sin(angle), 0.0);
    angle += step;
  }
  for (int i = 0; i < k; ++i) {
    m.triangles.push_back({0u, static_cast<std::uint32_t>(i + 1), static_cast<std::uint32_t>(i + 2)});
  }
  return m;
}

// Upper 1% point of the chi-square distribution with df degrees of freedom
// (Wilson–Hilferty; within ~0.5% of the exact value for df >= 10).
double ChiSquareCritical99(int df) {
  const double z = 2.326347874;  // upper 1% of N(0,1)
  const double a = 2.0 / (9.0 * df);
  return df * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Pearson's statistic of the triangle counts against area-proportional expectations.
double ChiSquare(const TriangleMesh& mesh, const std::vector<SurfacePoint>& points) {
  std::vector<double> observed(mesh.triangles.size(), 0.0);
  for (const auto& p : points) observed[p.triangle] += 1.0;
  const double total_area = mesh.SurfaceArea();
  double chi2 = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const double expected = points.size() * mesh.TriangleArea(t) / total_area;
    chi2 += (observed[t] - expected) * (observed[t] - expected) / expected;
  }
  return chi2;
}

TEST(SamplingTest, ChiSquareCriticalValueIsRight) {
  // Tabulated: chi2_{0.99}(49) = 74.919, chi2_{0.99}(99) = 134.642.
  EXPECT_NEAR(ChiSquareCritical99(49), 74.919, 0.3);
  EXPECT_NEAR(ChiSquareCritical99(99), 134.642, 0.4);
}

TEST(SamplingTest, AreaWeightedIsUniformOverTriangleAreas) {
  const TriangleMesh fan = UnequalFan(50);
  const auto points = SampleAreaWeighted(fan, 100'000, 7);
  const double chi2 = ChiSquare(fan, points);
  EXPECT_LT(chi2, ChiSquareCritical99(49)) << "chi-square " << chi2;

  // Calibration: over many seeds the test rejects about 1% of the time, not never
  // (too-regular samples) and not often (bias). P(>= 5 of 60 | p = 0.01) = 3e-4.
  int rejected = 0;
  for (std::uint64_t seed = 100; seed < 160; ++seed) {
    if (ChiSquare(fan, SampleAreaWeighted(fan, 20'000, seed)) >= ChiSquareCritical99(49)) ++rejected;
  }
  EXPECT_LT(rejected, 5);
}

TEST(SamplingTest, TheChiSquareTestCatchesAPerTriangleUniformSampler) {
  // The same statistic must reject a sampler that ignores the areas (here: the triangle
  // chosen uniformly), so the test above can fail.
  const TriangleMesh fan = UnequalFan(50);
  math::Rng rng(7);
  std::vector<SurfacePoint> biased;
  for (int i = 0; i < 100'000; ++i) {
    biased.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), static_cast<std::uint32_t>(rng.Below(50))});
  }
  EXPECT_GT(ChiSquare(fan, biased), 10.0 * ChiSquareCritical99(49));
}

TEST(SamplingTest, UniformWithinATriangle) {
  // The four midpoint sub-triangles of one triangle get a quarter of the points each.
  TriangleMesh tri;
  tri.vertices = {{0, 0, 0}, {0.1, 0, 0}, {0.02, 0.07, 0}};
  tri.triangles = {{0, 1, 2}};
  const auto points = SampleAreaWeighted(tri, 40'000, 3);
  const Eigen::Vector3d a = tri.vertices[0], b = tri.vertices[1], c = tri.vertices[2];
  Eigen::Matrix2d basis;
  basis << (b - a).head<2>(), (c - a).head<2>();
  const Eigen::Matrix2d inv = basis.inverse();
  double counts[4] = {0, 0, 0, 0};
  for (const auto& p : points) {
    const Eigen::Vector2d uv = inv * (p.p_O - a).head<2>();  // p = a + u (b-a) + v (c-a)
    ASSERT_GE(uv.x(), -1e-12);
    ASSERT_GE(uv.y(), -1e-12);
    ASSERT_LE(uv.sum(), 1.0 + 1e-12);
    const int region = uv.x() > 0.5 ? 1 : uv.y() > 0.5 ? 2 : uv.sum() < 0.5 ? 0 : 3;
    counts[region] += 1;
  }
  double chi2 = 0.0;
  for (double n : counts) chi2 += (n - 10'000) * (n - 10'000) / 10'000;
  EXPECT_LT(chi2, 11.345);  // chi2_{0.99}(3)
}

TEST(SamplingTest, PointsLieOnTheSurfaceWithOutwardUnitNormals) {
  const TriangleMesh box = testing::BoxMesh({-0.03, -0.04, -0.05}, {0.03, 0.04, 0.05});
  for (const auto& p : SampleAreaWeighted(box, 2000, 11)) {
    EXPECT_NEAR(p.nhat_O.norm(), 1.0, 1e-12);
    // On a centred box the outward normal points away from the centre.
    EXPECT_GT(p.nhat_O.dot(p.p_O), 0.0);
    const Eigen::Vector3d& v0 = box.vertices[box.triangles[p.triangle][0]];
    EXPECT_NEAR((p.p_O - v0).dot(p.nhat_O), 0.0, 1e-15);
  }
}

TEST(SamplingTest, DeterministicForASeed) {
  const TriangleMesh fan = UnequalFan(20);
  const auto a = SampleAreaWeighted(fan, 500, 42), b = SampleAreaWeighted(fan, 500, 42);
  const auto c = SampleAreaWeighted(fan, 500, 43);
  ASSERT_EQ(a.size(), b.size());
  bool all_same = true, any_diff = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    all_same = all_same && a[i].p_O == b[i].p_O && a[i].triangle == b[i].triangle;
    any_diff = any_diff || a[i].p_O != c[i].p_O;
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_diff);

  PoissonDiskOptions opt;
  opt.spacing = 0.004;
  const auto p = SamplePoissonDisk(fan, opt, 5), q = SamplePoissonDisk(fan, opt, 5);
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i].p_O, q[i].p_O);
}

TEST(SamplingTest, PoissonDiskKeepsItsSpacingAndCoversTheSurface) {
  const TriangleMesh box = testing::BoxMesh({-0.03, -0.04, -0.05}, {0.03, 0.04, 0.05});
  PoissonDiskOptions opt;
  opt.spacing = 0.01;
  const auto points = SamplePoissonDisk(box, opt, 9);
  ASSERT_GT(points.size(), 10u);
  // No two points closer than the spacing.
  double min_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j) min_d = std::min(min_d, (points[i].p_O - points[j].p_O).norm());
  EXPECT_GE(min_d, opt.spacing);
  // Near-maximal: dense probe points find a sample within the spacing (a few just
  // beyond it where the candidates happened to miss a gap).
  const auto probes = SampleAreaWeighted(box, 5000, 123);
  std::vector<double> gap;
  for (const auto& pr : probes) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& s : points) d = std::min(d, (pr.p_O - s.p_O).norm());
    gap.push_back(d);
  }
  std::sort(gap.begin(), gap.end());
  EXPECT_LE(gap[gap.size() * 99 / 100], opt.spacing);
  EXPECT_LE(gap.back(), 1.5 * opt.spacing);
  // Density of a maximal Poisson-disk set: between the hexagonal packing of disks of
  // radius s/2 (area / (0.866 s^2)) and ~2.2x fewer (random sequential adsorption).
  const double area = box.SurfaceArea();
  const double densest = area / (0.8660254 * opt.spacing * opt.spacing);
  EXPECT_LT(points.size(), densest);
  EXPECT_GT(points.size(), densest / 2.2);
}

TEST(SamplingTest, BadRequestsGetClearErrors) {
  const TriangleMesh box = testing::BoxMesh({0, 0, 0}, {0.1, 0.1, 0.1});
  PoissonDiskOptions opt;
  opt.spacing = 0.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(SamplePoissonDisk(box, opt, 1), std::invalid_argument, "spacing");
  opt.spacing = 1e-6;
  DTGRASP_EXPECT_THROWS_MESSAGE(SamplePoissonDisk(box, opt, 1), MeshError, "use a larger spacing");
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  DTGRASP_EXPECT_THROWS_MESSAGE(SampleAreaWeighted(flat, 10, 1), MeshError, "no surface area");
}

}  // namespace
}  // namespace dtgrasp::geometry
