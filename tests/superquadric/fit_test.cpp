#include "superquadric/fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "math/rng.h"
#include "superquadric/radial_distance.h"
#include "superquadric/surface_distance.h"

namespace dtgrasp::superquadric {
namespace {

Eigen::Quaterniond RandomRotation(math::Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return q.normalized();
}

Superquadric RandomSuperquadric(math::Rng& rng) {
  Superquadric sq;
  sq.a = Eigen::Vector3d(rng.Uniform(0.01, 0.15), rng.Uniform(0.01, 0.15), rng.Uniform(0.01, 0.15));
  sq.e1 = rng.Uniform(0.1, 2.0);
  sq.e2 = rng.Uniform(0.1, 2.0);
  sq.X_OS.setIdentity();
  sq.X_OS.linear() = RandomRotation(rng).toRotationMatrix();
  sq.X_OS.translation() = Eigen::Vector3d(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3));
  return sq;
}

// Surface points with isotropic Gaussian noise of sigma per coordinate.
std::vector<Eigen::Vector3d> NoisyPoints(const Superquadric& sq, std::size_t count, double sigma, std::uint64_t seed) {
  math::Rng rng(seed ^ 0x5DEECE66DULL);
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceRandom(sq, count, seed)) {
    points.push_back(s.p_O + sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
  }
  return points;
}

std::string Describe(const Superquadric& sq) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "a = (%.1f %.1f %.1f) mm, e1 %.2f, e2 %.2f", 1e3 * sq.a.x(), 1e3 * sq.a.y(),
                1e3 * sq.a.z(), sq.e1, sq.e2);
  return buf;
}

Superquadric Example(double e1, double e2) {
  Superquadric sq;
  sq.a = Eigen::Vector3d(0.03, 0.05, 0.08);
  sq.e1 = e1;
  sq.e2 = e2;
  sq.X_OS.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  sq.X_OS.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  return sq;
}

std::vector<Eigen::Vector3d> Exact(const Superquadric& sq, std::size_t count) {
  std::vector<Eigen::Vector3d> points;
  for (const SurfaceSample& s : SampleSurfaceRandom(sq, count, 3)) points.push_back(s.p_O);
  return points;
}

// Noise-free points, including the sharp corners of the exponent range: the fit lands on
// the surface (distances at rounding level of the sampling) and the shape is recovered.
TEST(FitTest, FitsExactPointsAcrossTheExponentRange) {
  for (const auto& [e1, e2] : std::vector<std::pair<double, double>>{
           {1.0, 1.0}, {0.6, 1.3}, {0.1, 0.1}, {0.1, 2.0}, {2.0, 0.1}, {2.0, 2.0}, {0.3, 0.8}}) {
    const Superquadric truth = Example(e1, e2);
    const FitResult fit = FitSuperquadric(Exact(truth, 2000));
    const double surface = testing::SymmetricMeanSurfaceDistance(truth, fit.superquadric, 8000) / truth.MaxSemiAxis();
    EXPECT_LT(surface, 2e-3) << e1 << " " << e2;
    EXPECT_LT(fit.rms_distance / truth.MaxSemiAxis(), 2e-3) << e1 << " " << e2;
    EXPECT_NEAR(fit.superquadric.Volume() / truth.Volume(), 1.0, 0.01) << e1 << " " << e2;
    EXPECT_NEAR(fit.rms_relative, fit.rms_distance / fit.bbox_diagonal, 1e-15);
    EXPECT_EQ(fit.status, FitStatus::kConverged) << e1 << " " << e2;
    EXPECT_GT(fit.iterations, 0);
    EXPECT_GE(fit.total_iterations, fit.iterations);
    EXPECT_NO_THROW(fit.superquadric.Validate());
  }
}

// Exponents and sizes are interchangeable only through the symmetries; for a clearly
// asymmetric shape the parameters themselves come back.
TEST(FitTest, RecoversParametersOfAnAsymmetricShape) {
  const Superquadric truth = Example(0.6, 1.3);
  const FitResult fit = FitSuperquadric(Exact(truth, 4000));
  const Superquadric& sq = fit.superquadric;
  EXPECT_NEAR(sq.e1, 0.6, 0.01);
  EXPECT_NEAR(sq.e2, 1.3, 0.02);
  EXPECT_NEAR((sq.X_OS.translation() - truth.X_OS.translation()).norm(), 0.0, 1e-4);
  // z_S is the long axis (80 mm); x_S and y_S may swap with a quarter turn only if
  // a1 = a2, which they are not, but each axis may flip sign.
  EXPECT_NEAR(sq.a.z(), 0.08, 4e-4);
  EXPECT_NEAR(std::abs(sq.X_OS.linear().col(2).dot(truth.X_OS.linear().col(2))), 1.0, 1e-4);
  EXPECT_NEAR(std::min(sq.a.x(), sq.a.y()), 0.03, 4e-4);
  EXPECT_NEAR(std::max(sq.a.x(), sq.a.y()), 0.05, 4e-4);
}

TEST(FitTest, IsScaleFreeAndDeterministic) {
  const Superquadric truth = Example(0.6, 1.3);
  const std::vector<Eigen::Vector3d> points = NoisyPoints(truth, 1500, 0.001, 5);
  std::vector<Eigen::Vector3d> mm;
  for (const Eigen::Vector3d& p : points) mm.push_back(1000.0 * p);
  const FitResult m = FitSuperquadric(points);
  const FitResult again = FitSuperquadric(points);
  const FitResult in_mm = FitSuperquadric(mm);
  EXPECT_EQ(m.superquadric.a, again.superquadric.a);
  EXPECT_EQ(m.superquadric.X_OS.matrix(), again.superquadric.X_OS.matrix());
  EXPECT_EQ(m.iterations, again.iterations);
  EXPECT_NEAR(in_mm.rms_relative / m.rms_relative, 1.0, 1e-6);
  EXPECT_NEAR((in_mm.superquadric.a / 1000.0 - m.superquadric.a).norm() / m.superquadric.a.norm(), 0.0, 1e-6);
  EXPECT_NEAR(in_mm.superquadric.e1, m.superquadric.e1, 1e-6);
  EXPECT_NEAR(in_mm.superquadric.e2, m.superquadric.e2, 1e-6);
  EXPECT_EQ(in_mm.iterations, m.iterations);
}

// Points at (and around) the superquadric's centre have a defined distance (minus the
// surface radius) and do not break the fit.
TEST(FitTest, ToleratesPointsAtTheCentre) {
  const Superquadric truth = Example(0.2, 0.2);
  std::vector<Eigen::Vector3d> points = Exact(truth, 2000);
  points.push_back(truth.X_OS.translation());
  points.push_back(truth.X_OS.translation() + Eigen::Vector3d(1e-12, 0, 0));
  const FitResult fit = FitSuperquadric(points);
  EXPECT_TRUE(std::isfinite(fit.rms_distance));
  EXPECT_NO_THROW(fit.superquadric.Validate());
  // Two interior points at distance ~a (outliers) pull the fit in only a little.
  EXPECT_LT(testing::SymmetricMeanSurfaceDistance(truth, fit.superquadric, 4000) / truth.MaxSemiAxis(), 0.01);
}

TEST(FitTest, ReportsTheIterationLimitAsAValue) {
  FitConfig config;
  config.max_iterations = 2;
  const FitResult fit = FitSuperquadric(NoisyPoints(Example(0.3, 1.5), 500, 0.001, 1), config);
  EXPECT_EQ(fit.status, FitStatus::kIterationLimit);
  EXPECT_EQ(fit.iterations, 2);
  EXPECT_EQ(fit.total_iterations, 6);
  EXPECT_EQ(ToString(fit.status), "iteration limit");
  config.try_all_axes = false;
  EXPECT_EQ(FitSuperquadric(NoisyPoints(Example(0.3, 1.5), 500, 0.001, 1), config).total_iterations, 2);
}

TEST(FitTest, RejectsDegenerateInput) {
  std::vector<Eigen::Vector3d> points;
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "at least 11 points (one per parameter), got 0");
  points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "got 3");
  points.clear();
  for (int i = 0; i < 20; ++i) points.emplace_back(0.01 * i, 0.02 * i, -0.01 * i);
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "collinear");
  points.clear();
  for (int i = 0; i < 20; ++i) points.emplace_back(0.01 * (i % 5), 0.02 * (i / 5), 0.3);
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "coplanar");
  // Coplanar in a tilted plane, and millimetres: still coplanar.
  for (Eigen::Vector3d& p : points) p = 1000.0 * (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()) * p);
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "coplanar");
  points.assign(20, Eigen::Vector3d(0.1, 0.2, 0.3));
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "coincide");
  points = Exact(Example(1, 1), 100);
  points[42].y() = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "point 42 is not finite");
  points[42].y() = std::numeric_limits<double>::infinity();
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points), std::invalid_argument, "point 42");
}

TEST(FitTest, ValidatesTheConfig) {
  const std::vector<Eigen::Vector3d> points = Exact(Example(1, 1), 100);
  FitConfig config;
  config.max_iterations = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(FitSuperquadric(points, config), std::invalid_argument, "max_iterations");
  config = FitConfig{};
  config.function_tolerance = -1;
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "function_tolerance");
  config = FitConfig{};
  config.initial_damping = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "initial_damping");
  config = FitConfig{};
  config.step_tolerance = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "step_tolerance");
}

// The vectorised residuals and Jacobian against the scalar reference and against central
// differences, across the exponent range, for points in general position, on the axes
// and near the centre.
TEST(FitTest, JacobianMatchesFiniteDifferences) {
  std::vector<Eigen::Vector3d> points;
  math::Rng rng(4);
  for (int i = 0; i < 60; ++i) points.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
  points.emplace_back(0.3, 0.0, 0.0);
  points.emplace_back(0.0, 0.0, -0.4);
  points.emplace_back(1e-3, 2e-3, -1e-3);
  const internal::FitProblem problem(points);
  for (const auto& [e1, e2] : std::vector<std::pair<double, double>>{{1.0, 1.0}, {0.3, 1.6}, {1.8, 0.2}, {0.1, 0.1}, {2.0, 2.0}}) {
    internal::FitParams p;
    p.a = Eigen::Vector3d(0.2, 0.35, 0.25);
    p.e1 = e1;
    p.e2 = e2;
    p.p_NS = Eigen::Vector3d(0.02, -0.03, 0.01);
    p.R_NS = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    Eigen::VectorXd r;
    internal::FitProblem::Jacobian J;
    const double cost = problem.Linearise(p, r, J);
    EXPECT_NEAR(cost, r.squaredNorm(), 1e-12 * cost);
    EXPECT_NEAR(cost, problem.Cost(p), 1e-12 * cost);
    ASSERT_TRUE(J.allFinite());
    const auto residuals = [&](const internal::FitParams& q) {
      Eigen::VectorXd out(static_cast<Eigen::Index>(points.size()));
      for (std::size_t i = 0; i < problem.points_N().size(); ++i) {
        out(static_cast<Eigen::Index>(i)) =
            internal::EvaluateRadial(q.R_NS.transpose() * (problem.points_N()[i] - q.p_NS), q.a, q.e1, q.e2).r;
      }
      return out;
    };
    EXPECT_LT((residuals(p) - r).cwiseAbs().maxCoeff(), 1e-12);
    const double h = 1e-6;
    for (int k = 0; k < 11; ++k) {
      internal::FitParams plus = p, minus = p;
      const auto bump = [&](internal::FitParams& q, double s) {
        if (k < 3) q.a(k) += s;
        else if (k == 3) q.e1 += s;
        else if (k == 4) q.e2 += s;
        else if (k < 8) q.p_NS(k - 5) += s;
        else q.R_NS = q.R_NS * Eigen::AngleAxisd(s, Eigen::Vector3d::Unit(k - 8)).toRotationMatrix();
      };
      bump(plus, h);
      bump(minus, -h);
      const Eigen::VectorXd numeric = (residuals(plus) - residuals(minus)) / (2 * h);
      const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
      EXPECT_LT((numeric - J.col(k)).cwiseAbs().maxCoeff() / scale, 2e-5) << "column " << k << " e " << e1 << " " << e2;
    }
  }
}

// The recovery test: 200 random superquadrics, 2000 points each, sigma 1% of the
// largest semi-axis; recovered = symmetric mean surface distance within 2% of the largest
// semi-axis and volume within 5%; at least 95% recovered.
TEST(FitTest, RecoversRandomSuperquadricsFromNoisyPoints) {
  constexpr int kCases = 200;
  struct Case {
    int index;
    Superquadric truth;
    FitResult fit;
    double surface_error;  // relative to the largest semi-axis
    double volume_error;   // relative
    bool recovered;
  };
  std::vector<Case> cases;
  math::Rng rng(2007);
  const auto start = std::chrono::steady_clock::now();
  double fit_seconds = 0.0;
  for (int i = 0; i < kCases; ++i) {
    const Superquadric truth = RandomSuperquadric(rng);
    const double amax = truth.MaxSemiAxis();
    const std::vector<Eigen::Vector3d> points = NoisyPoints(truth, 2000, 0.01 * amax, 1000 + i);
    const auto t0 = std::chrono::steady_clock::now();
    const FitResult fit = FitSuperquadric(points);
    fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Case c{i, truth, fit, 0.0, 0.0, false};
    c.surface_error = testing::SymmetricMeanSurfaceDistance(truth, fit.superquadric, 8000, 77 + i) / amax;
    c.volume_error = std::abs(fit.superquadric.Volume() / truth.Volume() - 1.0);
    c.recovered = c.surface_error <= 0.02 && c.volume_error <= 0.05;
    cases.push_back(c);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto recovered = std::count_if(cases.begin(), cases.end(), [](const Case& c) { return c.recovered; });
  std::sort(cases.begin(), cases.end(), [](const Case& x, const Case& y) {
    return std::max(x.surface_error / 0.02, x.volume_error / 0.05) > std::max(y.surface_error / 0.02, y.volume_error / 0.05);
  });
  std::printf("recovered %ld / %d (%.1f%%); %.1f s in all, %.1f ms per fit\n", static_cast<long>(recovered), kCases,
              100.0 * static_cast<double>(recovered) / kCases, seconds, 1e3 * fit_seconds / kCases);
  std::printf("worst cases (surface error / largest semi-axis, volume error):\n");
  for (int k = 0; k < 8; ++k) {
    const Case& c = cases[static_cast<std::size_t>(k)];
    std::printf("  #%3d %-48s surface %.2f%% volume %+.1f%% rms %.2f%% it %d %s -> %s\n", c.index,
                Describe(c.truth).c_str(), 100 * c.surface_error,
                100 * (c.fit.superquadric.Volume() / c.truth.Volume() - 1.0), 100 * c.fit.rms_distance / c.truth.MaxSemiAxis(),
                c.fit.iterations, std::string(ToString(c.fit.status)).c_str(), Describe(c.fit.superquadric).c_str());
  }
  EXPECT_GE(recovered, 190);
}

}  // namespace
}  // namespace dtgrasp::superquadric
