// The fast ε (inner-polytope growth) against the qhull reference on hundreds of contact
// and wrench sets: force closure and not, rank-deficient, and exactly degenerate ones.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "grasp_sets.h"
#include "math/rng.h"
#include "quality/quality.h"

namespace dtgrasp::quality {
namespace {

using testing::GraspSet;

// Agreement claimed: |ε_fast − ε_qhull| ≤ 1e-9·ε + 1e-12·s (s = largest wrench norm).
// The absolute term is the fast method's stop tolerance; in practice the two agree to
// round-off (see the printed maxima).
constexpr double kRelative = 1e-9;
constexpr double kAbsolute = 1e-12;

struct Tally {
  int sets = 0;
  int force_closure = 0;
  int not_force_closure = 0;
  int flat = 0;
  int too_few = 0;
  int fell_back = 0;
  double max_abs = 0.0;
  double max_rel = 0.0;

  void Print(const char* what) const {
    std::printf(
        "[ agreement ] %s: %d sets (%d force closure, %d not, %d flat, %d too few; %d fell back to qhull); "
        "max |fast - qhull| = %.3g, max relative = %.3g\n",
        what, sets, force_closure, not_force_closure, flat, too_few, fell_back, max_abs, max_rel);
  }
};

double Scale(const WrenchMatrix& w) { return w.cols() == 0 ? 0.0 : w.colwise().norm().maxCoeff(); }

void Compare(const WrenchMatrix& w, const std::string& label, Tally& tally) {
  QualityRequest fast_request;
  fast_request.method = Method::kFast;
  QualityRequest qhull_request;
  qhull_request.method = Method::kQhull;
  const QualityResult fast = EvaluateWrenchSpace(w, fast_request);
  const QualityResult ref = EvaluateWrenchSpace(w, qhull_request);
  ++tally.sets;
  ASSERT_NE(ref.status, QualityStatus::kPrecisionError) << label;
  EXPECT_EQ(fast.status, ref.status) << label << ": fast " << ToString(fast.status) << " (eps " << fast.epsilon
                                     << "), qhull " << ToString(ref.status) << " (eps " << ref.epsilon << ")";
  EXPECT_EQ(fast.force_closure, ref.force_closure) << label;
  EXPECT_EQ(fast.wrench_count, ref.wrench_count) << label;
  const double diff = std::abs(fast.epsilon - ref.epsilon);
  EXPECT_LE(diff, kRelative * ref.epsilon + kAbsolute * Scale(w))
      << label << ": fast " << fast.epsilon << " qhull " << ref.epsilon;
  tally.max_abs = std::max(tally.max_abs, diff);
  if (ref.epsilon > 0) tally.max_rel = std::max(tally.max_rel, diff / ref.epsilon);
  switch (ref.status) {
    case QualityStatus::kForceClosure: ++tally.force_closure; break;
    case QualityStatus::kNotForceClosure: ++tally.not_force_closure; break;
    case QualityStatus::kFlat: ++tally.flat; break;
    case QualityStatus::kTooFewWrenches: ++tally.too_few; break;
    case QualityStatus::kPrecisionError: break;
  }
  if (fast.diagnostics.fell_back_to_qhull) ++tally.fell_back;
}

void CompareGrasp(const GraspSet& g, const std::string& label, Tally& tally) {
  Compare(ContactWrenches(g.contacts, g.Request(Method::kFast)), label, tally);
}

TEST(QualityAgreementTest, GraspLikeContactSets) {
  math::Rng rng(20240601);
  const std::vector<std::pair<std::string, std::function<GraspSet(math::Rng&, int)>>> shapes = {
      {"sphere", [](math::Rng& r, int n) { return testing::Sphere(r, n); }},
      {"ellipsoid", testing::Ellipsoid},
      {"box", testing::Box},
      {"cylinder", testing::Cylinder},
  };
  const double mus[] = {0.2, 0.5, 1.0, 1.5};
  Tally tally;
  int index = 0;
  for (int count = 2; count <= 11; ++count) {
    for (const auto& [name, make] : shapes) {
      for (const double mu : mus) {
        GraspSet g = make(rng, count);
        g.mu = mu;
        CompareGrasp(g, name + " #" + std::to_string(index++) + " contacts " + std::to_string(count) + " mu " +
                            std::to_string(mu),
                     tally);
      }
    }
  }
  tally.Print("grasp-like contact sets");
  EXPECT_GE(tally.sets, 160);
  EXPECT_GE(tally.force_closure, 60);
  EXPECT_GE(tally.not_force_closure, 10);
  EXPECT_GE(tally.flat, 10);  // two contacts: no torque about the line through them
}

TEST(QualityAgreementTest, NotForceClosureAndRankDeficientContactSets) {
  math::Rng rng(77);
  Tally tally;
  for (int i = 0; i < 60; ++i) {
    const int count = 3 + static_cast<int>(rng.Below(8));
    CompareGrasp(testing::Cap(rng, count), "cap #" + std::to_string(i), tally);
    GraspSet collinear = testing::Collinear(rng, count);
    CompareGrasp(collinear, "collinear #" + std::to_string(i), tally);
    GraspSet frictionless = testing::Sphere(rng, 7 + count);
    frictionless.mu = 0.0;  // normals through the centre: no torque at all
    CompareGrasp(frictionless, "frictionless sphere #" + std::to_string(i), tally);
    GraspSet box = testing::Box(rng, 7 + count);
    box.mu = 0.0;  // frictionless box: may or may not be closed
    CompareGrasp(box, "frictionless box #" + std::to_string(i), tally);
  }
  tally.Print("non-closure and rank-deficient contact sets");
  EXPECT_GE(tally.not_force_closure, 60);
  EXPECT_GE(tally.flat, 120);
}

TEST(QualityAgreementTest, RandomWrenchSets) {
  math::Rng rng(4242);
  Tally tally;
  for (int i = 0; i < 200; ++i) {
    const int n = 7 + static_cast<int>(rng.Below(110));
    const double shift = rng.Uniform(0.0, 2.5);  // the origin moves out of the hull
    Compare(testing::GaussianWrenches(rng, n, shift), "gaussian #" + std::to_string(i), tally);
  }
  tally.Print("random wrench sets");
  EXPECT_GE(tally.force_closure, 50);
  EXPECT_GE(tally.not_force_closure, 30);
}

TEST(QualityAgreementTest, DegenerateWrenchSets) {
  math::Rng rng(99);
  Tally tally;
  Compare(testing::Hypercube(), "hypercube", tally);
  Compare(testing::CrossPolytope(), "cross-polytope", tally);
  for (int i = 0; i < 60; ++i) {
    const int n = 10 + static_cast<int>(rng.Below(80));
    Compare(testing::LatticeWrenches(rng, n), "lattice #" + std::to_string(i), tally);
    // Duplicated points: every point twice.
    const WrenchMatrix g = testing::GaussianWrenches(rng, n / 2 + 4, rng.Uniform(0.0, 1.0));
    WrenchMatrix twice(6, 2 * g.cols());
    twice << g, g;
    Compare(twice, "duplicated #" + std::to_string(i), tally);
    // In a 5-D subspace (flat), and the same lifted by a small thickness (not flat).
    WrenchMatrix thin = testing::GaussianWrenches(rng, n, 0.0);
    thin.row(5).setZero();
    Compare(thin, "5-D subspace #" + std::to_string(i), tally);
    for (Eigen::Index c = 0; c < thin.cols(); ++c) thin(5, c) = 1e-6 * rng.Uniform(-1, 1);
    Compare(thin, "thickness 1e-6 #" + std::to_string(i), tally);
  }
  tally.Print("degenerate wrench sets");
  EXPECT_GE(tally.flat, 60);
}

TEST(QualityAgreementTest, VolumeIsTheSameWhicheverMethodGivesEpsilon) {
  math::Rng rng(5);
  for (int i = 0; i < 10; ++i) {
    const GraspSet g = testing::Ellipsoid(rng, 6);
    QualityRequest fast = g.Request(Method::kFast);
    fast.compute_volume = true;
    QualityRequest ref = g.Request(Method::kQhull);
    ref.compute_volume = true;
    const QualityResult a = EvaluateQuality(g.contacts, fast);
    const QualityResult b = EvaluateQuality(g.contacts, ref);
    ASSERT_TRUE(a.volume && b.volume);
    EXPECT_EQ(*a.volume, *b.volume);
    EXPECT_GT(*a.volume, 0.0);
  }
}

TEST(QualityAgreementTest, FastFallsBackToQhullBeyondItsIndexRange) {
  // More wrenches than the fast method's 16-bit ridge keys: qhull answers. Cross-polytope
  // vertices plus many interior points keep the hull small.
  math::Rng rng(13);
  WrenchMatrix w(6, 70000);
  w.leftCols(12) = testing::CrossPolytope();
  for (Eigen::Index i = 12; i < w.cols(); ++i) {
    for (int r = 0; r < 6; ++r) w(r, i) = 0.1 * rng.Uniform(-1, 1);
  }
  QualityRequest request;
  request.method = Method::kFast;
  const QualityResult r = EvaluateWrenchSpace(w, request);
  EXPECT_TRUE(r.diagnostics.fell_back_to_qhull);
  EXPECT_EQ(r.status, QualityStatus::kForceClosure);
  EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(6.0), 1e-15);
}

}  // namespace
}  // namespace dtgrasp::quality
