// ε and volume: hand-computable wrench sets, limiting cases, an independent check by the
// support function, invariance under rotation and scaling, determinism.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "grasp_sets.h"
#include "math/rng.h"
#include "quality/quality.h"

namespace dtgrasp::quality {
namespace {

using testing::GraspSet;
using Vector6d = Eigen::Matrix<double, 6, 1>;

QualityRequest WrenchRequest(Method method, bool volume = false) {
  QualityRequest r;
  r.method = method;
  r.compute_volume = volume;
  return r;
}

constexpr Method kBoth[] = {Method::kFast, Method::kQhull};

// ---------------------------------------------------------------- hand-computable sets

TEST(EpsilonTest, HypercubeHasEpsilonOneAndVolume64) {
  for (const Method m : kBoth) {
    const QualityResult r = EvaluateWrenchSpace(testing::Hypercube(), WrenchRequest(m, true));
    EXPECT_EQ(r.status, QualityStatus::kForceClosure) << ToString(m);
    EXPECT_NEAR(r.epsilon, 1.0, 1e-14) << ToString(m);
    ASSERT_TRUE(r.volume);
    EXPECT_NEAR(*r.volume, 64.0, 1e-10);
  }
}

TEST(EpsilonTest, CrossPolytopeHasEpsilonOneOverRootSix) {
  for (const Method m : kBoth) {
    const QualityResult r = EvaluateWrenchSpace(testing::CrossPolytope(), WrenchRequest(m, true));
    EXPECT_TRUE(r.force_closure);
    EXPECT_NEAR(r.epsilon, 1.0 / std::sqrt(6.0), 1e-15) << ToString(m);
    ASSERT_TRUE(r.volume);
    EXPECT_NEAR(*r.volume, 64.0 / 720.0, 1e-14);  // 2^6 / 6!
  }
}

TEST(EpsilonTest, RegularSimplexHasEpsilonCircumradiusOverSix) {
  // The 7 vertices e_i − (1/7)·1 of R^7 lie in the hyperplane Σx = 0; express them in an
  // orthonormal basis of it and scale to circumradius 1: inradius 1/6.
  Eigen::Matrix<double, 7, 7> e = Eigen::Matrix<double, 7, 7>::Identity();
  e.array() -= 1.0 / 7.0;
  Eigen::Matrix<double, 7, 7> q = Eigen::HouseholderQR<Eigen::Matrix<double, 7, 7>>(e).householderQ();
  const Eigen::Matrix<double, 7, 6> basis = q.leftCols<6>();  // spans the columns of e
  WrenchMatrix w = basis.transpose() * e / std::sqrt(6.0 / 7.0);
  // Edge length a = √2 / √(6/7); volume of the regular n-simplex: aⁿ/n! · √((n+1)/2ⁿ).
  const double a = std::sqrt(2.0) / std::sqrt(6.0 / 7.0);
  const double volume = std::pow(a, 6) / 720.0 * std::sqrt(7.0 / 64.0);
  for (const Method m : kBoth) {
    const QualityResult r = EvaluateWrenchSpace(w, WrenchRequest(m, true));
    EXPECT_NEAR(r.epsilon, 1.0 / 6.0, 1e-14) << ToString(m);
    ASSERT_TRUE(r.volume);
    EXPECT_NEAR(*r.volume, volume, 1e-13);
  }
  // Shifting the simplex by 0.9 inradius along vertex 0 brings the facet opposite it to
  // 0.1/6 of the origin (the others move away: v̂0·v̂j = −1/6) ...
  const Vector6d along_v0 = w.col(0).normalized();
  const WrenchMatrix near = w.colwise() + (0.9 / 6.0) * along_v0;
  EXPECT_NEAR(EvaluateWrenchSpace(near, WrenchRequest(Method::kFast)).epsilon, 0.1 / 6.0, 1e-14);
  EXPECT_NEAR(EvaluateWrenchSpace(near, WrenchRequest(Method::kQhull)).epsilon, 0.1 / 6.0, 1e-14);
  // ... and past it: not force closure.
  const WrenchMatrix past = w.colwise() + (1.1 / 6.0) * along_v0;
  const QualityResult out = EvaluateWrenchSpace(past, WrenchRequest(Method::kFast));
  EXPECT_EQ(out.status, QualityStatus::kNotForceClosure);
  EXPECT_EQ(out.epsilon, 0.0);
}

// ------------------------------------------------------------------------ limiting cases

TEST(EpsilonTest, FewerThanSevenWrenchesIsZero) {
  math::Rng rng(1);
  GraspSet g = testing::Sphere(rng, 6);
  g.mu = 0.0;  // six frictionless contacts: six wrenches
  for (const Method m : kBoth) {
    QualityRequest request = g.Request(m);
    request.compute_volume = true;
    const QualityResult r = EvaluateQuality(g.contacts, request);
    EXPECT_EQ(r.status, QualityStatus::kTooFewWrenches);
    EXPECT_EQ(r.wrench_count, 6u);
    EXPECT_EQ(r.epsilon, 0.0);
    EXPECT_FALSE(r.force_closure);
    ASSERT_TRUE(r.volume);
    EXPECT_EQ(*r.volume, 0.0);
  }
  EXPECT_EQ(EvaluateQuality({}, g.Request(Method::kFast)).status, QualityStatus::kTooFewWrenches);
}

TEST(EpsilonTest, AllContactsOnOneSideIsZero) {
  // Contacts on the top face of a box, all pushing down: every force has f_z = −1, so the
  // wrenches even lie in one hyperplane (flat) — ε = 0 either way.
  math::Rng rng(2);
  GraspSet face{"top face", {}, Eigen::Vector3d::Zero(), std::sqrt(3.0) * 0.05, 1.0};
  for (int i = 0; i < 6; ++i) {
    face.contacts.push_back({Eigen::Vector3d(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), 0.05),
                             -Eigen::Vector3d::UnitZ()});
  }
  // Contacts in a 30° cap around +z with μ ≤ 0.5: normals differ (full-dimensional hull),
  // but every force has f_z < 0, so the origin is outside.
  const GraspSet cap = testing::Cap(rng, 8);
  for (const Method m : kBoth) {
    const QualityResult r = EvaluateQuality(face.contacts, face.Request(m));
    EXPECT_EQ(r.status, QualityStatus::kFlat) << ToString(m);
    EXPECT_EQ(r.epsilon, 0.0);
    const QualityResult c = EvaluateQuality(cap.contacts, cap.Request(m));
    EXPECT_EQ(c.status, QualityStatus::kNotForceClosure) << ToString(m);
    EXPECT_EQ(c.epsilon, 0.0);
    EXPECT_FALSE(c.force_closure);
  }
  // The face contacts plus their mirror images on the bottom face close the grasp.
  GraspSet both = face;
  for (const Contact& c : face.contacts) both.contacts.push_back({-c.p_OC, -c.nhat_OC_in});
  EXPECT_EQ(EvaluateQuality(both.contacts, both.Request(Method::kFast)).status, QualityStatus::kForceClosure);
}

TEST(EpsilonTest, FrictionlessSphereIsZero) {
  // Normals through the centre resist no torque: every wrench has τ = 0 (rank 3).
  math::Rng rng(3);
  GraspSet g = testing::Sphere(rng, 40);
  g.mu = 0.0;
  for (const Method m : kBoth) {
    const QualityResult r = EvaluateQuality(g.contacts, g.Request(m));
    EXPECT_EQ(r.status, QualityStatus::kFlat);
    EXPECT_EQ(r.epsilon, 0.0);
  }
  // With friction the same contacts are force closed.
  g.mu = 0.5;
  EXPECT_TRUE(EvaluateQuality(g.contacts, g.Request(Method::kFast)).force_closure);
}

TEST(EpsilonTest, TwoContactsAreFlat) {
  // No torque about the line through two point contacts, whatever the friction.
  math::Rng rng(4);
  const GraspSet g = testing::Sphere(rng, 2);
  for (const Method m : kBoth) EXPECT_EQ(EvaluateQuality(g.contacts, g.Request(m)).status, QualityStatus::kFlat);
}

// ------------------------------------------------------- independent check: support function

double Support(const WrenchMatrix& w, const Vector6d& u) { return (w.transpose() * u).maxCoeff(); }

/// Nelder–Mead on u = normalise(u0 + T x) over the tangent plane T of u0, restarted a
/// few times around the best point with a shrinking simplex.
Vector6d MinimiseOnSphere(const WrenchMatrix& w, Vector6d u0, double step) {
  for (int restart = 0; restart < 6; ++restart, step *= 0.3) {
    // Tangent basis: the last five columns of the QR of u0.
    const Eigen::Matrix<double, 6, 6> q = Eigen::HouseholderQR<Vector6d>(u0).householderQ();
    const Eigen::Matrix<double, 6, 5> t = q.rightCols<5>();
    auto f = [&](const Eigen::Matrix<double, 5, 1>& x) { return Support(w, (u0 + t * x).normalized()); };
    std::array<Eigen::Matrix<double, 5, 1>, 6> x;
    std::array<double, 6> fx;
    for (int i = 0; i < 6; ++i) {
      x[i].setZero();
      if (i > 0) x[i][i - 1] = step;
      fx[i] = f(x[i]);
    }
    for (int iter = 0; iter < 4000; ++iter) {
      std::array<int, 6> order{0, 1, 2, 3, 4, 5};
      std::sort(order.begin(), order.end(), [&](int a, int b) { return fx[a] < fx[b]; });
      const int best = order[0], worst = order[5], second = order[4];
      if (fx[worst] - fx[best] < 1e-15) break;
      Eigen::Matrix<double, 5, 1> centroid = Eigen::Matrix<double, 5, 1>::Zero();
      for (int i = 0; i < 6; ++i) {
        if (i != worst) centroid += x[i] / 5.0;
      }
      const Eigen::Matrix<double, 5, 1> xr = centroid + (centroid - x[worst]);
      const double fr = f(xr);
      if (fr < fx[best]) {
        const Eigen::Matrix<double, 5, 1> xe = centroid + 2.0 * (centroid - x[worst]);
        const double fe = f(xe);
        if (fe < fr) {
          x[worst] = xe, fx[worst] = fe;
        } else {
          x[worst] = xr, fx[worst] = fr;
        }
      } else if (fr < fx[second]) {
        x[worst] = xr, fx[worst] = fr;
      } else {
        const Eigen::Matrix<double, 5, 1> xc = centroid + 0.5 * (x[worst] - centroid);
        const double fc = f(xc);
        if (fc < fx[worst]) {
          x[worst] = xc, fx[worst] = fc;
        } else {
          for (int i = 0; i < 6; ++i) {
            if (i == best) continue;
            x[i] = x[best] + 0.5 * (x[i] - x[best]);
            fx[i] = f(x[i]);
          }
        }
      }
    }
    const int best = static_cast<int>(std::min_element(fx.begin(), fx.end()) - fx.begin());
    u0 = (u0 + t * x[best]).normalized();
  }
  return u0;
}

/// min over |u| = 1 of h(u) = max_i u·w_i, estimated from above: dense random sampling,
/// then local minimisation from the best samples. Knows nothing about hulls.
double MinSupport(const WrenchMatrix& w, math::Rng& rng, int samples = 20000, int seeds = 12) {
  std::vector<std::pair<double, Vector6d>> best;
  for (int i = 0; i < samples; ++i) {
    Vector6d u;
    for (int r = 0; r < 6; ++r) u[r] = rng.Normal();
    u.normalize();
    best.emplace_back(Support(w, u), u);
  }
  std::partial_sort(best.begin(), best.begin() + seeds, best.end(),
                    [](const auto& a, const auto& b) { return a.first < b.first; });
  double result = best[0].first;
  for (int i = 0; i < seeds; ++i) {
    result = std::min(result, Support(w, MinimiseOnSphere(w, best[static_cast<std::size_t>(i)].second, 0.1)));
  }
  return result;
}

TEST(EpsilonTest, SupportFunctionIsNeverBelowEpsilonAndApproachesIt) {
  math::Rng rng(6);
  int checked = 0;
  double worst_ratio = 1.0;
  for (int i = 0; i < 40; ++i) {
    GraspSet g;
    const int count = 4 + static_cast<int>(rng.Below(5));
    switch (i % 4) {
      case 0: g = testing::Ellipsoid(rng, count); break;
      case 1: g = testing::Box(rng, count); break;
      case 2: g = testing::Cylinder(rng, count); break;
      default: g = testing::Sphere(rng, count); break;
    }
    g.mu = rng.Uniform(0.3, 1.2);
    const QualityResult ref = EvaluateQuality(g.contacts, g.Request(Method::kQhull));
    if (!ref.force_closure) continue;
    const WrenchMatrix w = ContactWrenches(g.contacts, g.Request(Method::kQhull));
    const double h_min = MinSupport(w, rng);
    EXPECT_GE(h_min, ref.epsilon * (1 - 1e-12)) << "set " << i << ": the support function went below qhull's eps";
    EXPECT_LE(h_min, 1.02 * ref.epsilon) << "set " << i << " (eps " << ref.epsilon << ")";
    worst_ratio = std::max(worst_ratio, h_min / ref.epsilon);
    ++checked;
  }
  std::printf("[ support   ] %d force-closure sets; worst min_u h(u) / eps = %.6f\n", checked, worst_ratio);
  EXPECT_GE(checked, 20);
}

// ---------------------------------------------------------------------------- invariance

GraspSet Transformed(const GraspSet& g, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& shift, double scale) {
  GraspSet out = g;
  for (Contact& c : out.contacts) {
    c.p_OC = scale * (rotation * c.p_OC) + shift;
    c.nhat_OC_in = rotation * c.nhat_OC_in;
  }
  out.p_OCm = scale * (rotation * g.p_OCm) + shift;
  out.max_radius = scale * g.max_radius;
  return out;
}

TEST(EpsilonTest, UnchangedWhenObjectAndContactsMoveTogether) {
  // GraspIt!'s pyramid is anchored to x̂ of the object frame (tx = n × x̂), so a rotation
  // about x̂ turns every pyramid with its contact: ε is exactly invariant — unless a
  // normal is parallel to x̂ (then tx = n × ẑ, which does not turn; hence no boxes here).
  // A general rotation is checked on the wrenches themselves (blockdiag(R, R) is
  // orthogonal).
  math::Rng rng(7);
  for (int i = 0; i < 25; ++i) {
    GraspSet g = i % 2 == 0 ? testing::Ellipsoid(rng, 6) : testing::Sphere(rng, 5);
    g.p_OCm = Eigen::Vector3d(rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01));
    const Eigen::Matrix3d about_x = Eigen::AngleAxisd(rng.Uniform(-3, 3), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d shift(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const GraspSet moved = Transformed(g, about_x, shift, 1.0);
    for (const Method m : kBoth) {
      const QualityResult a = EvaluateQuality(g.contacts, g.Request(m));
      const QualityResult b = EvaluateQuality(moved.contacts, moved.Request(m));
      EXPECT_EQ(a.status, b.status);
      EXPECT_NEAR(a.epsilon, b.epsilon, 1e-12 * std::max(1.0, a.epsilon)) << "set " << i << " " << ToString(m);
    }
    // Any rotation, applied to forces and torques alike.
    const Eigen::Matrix3d r = Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal())
                                  .normalized()
                                  .toRotationMatrix();
    const WrenchMatrix w = ContactWrenches(g.contacts, g.Request(Method::kFast));
    WrenchMatrix rotated(6, w.cols());
    rotated.topRows<3>() = r * w.topRows<3>();
    rotated.bottomRows<3>() = r * w.bottomRows<3>();
    for (const Method m : kBoth) {
      EXPECT_NEAR(EvaluateWrenchSpace(w, WrenchRequest(m)).epsilon, EvaluateWrenchSpace(rotated, WrenchRequest(m)).epsilon,
                  1e-12);
    }
  }
}

TEST(EpsilonTest, GeneralRotationChangesOnlyThePyramidDiscretisation) {
  // Under a general rotation the 8-edge pyramids turn about their normals relative to the
  // contacts (they stay anchored to x̂), so ε moves a little; with 200 edges the pyramid
  // is within (π/200)²/2 ≈ 1.2e-4 of the circular cone and ε must agree to about that.
  math::Rng rng(8);
  for (int i = 0; i < 5; ++i) {
    GraspSet g = testing::Ellipsoid(rng, 5);
    const Eigen::Matrix3d r = Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal())
                                  .normalized()
                                  .toRotationMatrix();
    const GraspSet moved = Transformed(g, r, Eigen::Vector3d::Zero(), 1.0);
    QualityRequest a = g.Request(Method::kFast);
    QualityRequest b = moved.Request(Method::kFast);
    a.cone_edges = b.cone_edges = 200;
    const double ea = EvaluateQuality(g.contacts, a).epsilon;
    const double eb = EvaluateQuality(moved.contacts, b).epsilon;
    if (ea == 0.0) continue;
    EXPECT_NEAR(eb / ea, 1.0, 1e-3) << "set " << i;
  }
}

TEST(EpsilonTest, UnchangedWhenEverythingIsScaled) {
  math::Rng rng(9);
  for (int i = 0; i < 20; ++i) {
    const GraspSet g = testing::Cylinder(rng, 5 + i % 5);
    for (const double scale : {1000.0, 0.001}) {  // metres ↔ millimetres
      const GraspSet scaled = Transformed(g, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), scale);
      for (const Method m : kBoth) {
        const QualityResult a = EvaluateQuality(g.contacts, g.Request(m));
        const QualityResult b = EvaluateQuality(scaled.contacts, scaled.Request(m));
        EXPECT_EQ(a.status, b.status);
        EXPECT_NEAR(a.epsilon, b.epsilon, 1e-13) << "set " << i << " scale " << scale;
      }
    }
  }
}

// --------------------------------------------------------------------------- determinism

bool Same(const QualityResult& a, const QualityResult& b) {
  return std::memcmp(&a.epsilon, &b.epsilon, sizeof(double)) == 0 && a.volume == b.volume &&
         a.force_closure == b.force_closure && a.status == b.status && a.wrench_count == b.wrench_count &&
         a.diagnostics.iterations == b.diagnostics.iterations &&
         a.diagnostics.facets_created == b.diagnostics.facets_created;
}

TEST(EpsilonTest, DeterministicAcrossRunsAndThreads) {
  math::Rng rng(10);
  std::vector<GraspSet> sets;
  for (int i = 0; i < 12; ++i) sets.push_back(i % 2 ? testing::Sphere(rng, 9) : testing::Cylinder(rng, 11));
  auto run = [&](Method m) {
    std::vector<QualityResult> out;
    for (const GraspSet& g : sets) {
      QualityRequest r = g.Request(m);
      r.compute_volume = true;
      out.push_back(EvaluateQuality(g.contacts, r));
    }
    return out;
  };
  for (const Method m : kBoth) {
    const std::vector<QualityResult> first = run(m);
    std::vector<QualityResult> second;
    std::vector<QualityResult> threaded;
    std::thread t1([&] { second = run(m); });
    std::thread t2([&] { threaded = run(m); });
    t1.join();
    t2.join();
    for (std::size_t i = 0; i < sets.size(); ++i) {
      EXPECT_TRUE(Same(first[i], second[i])) << "set " << i << " " << ToString(m);
      EXPECT_TRUE(Same(first[i], threaded[i])) << "set " << i << " " << ToString(m);
    }
  }
}

TEST(EpsilonTest, FastMethodAddsAtMostOnePointPerRound) {
  math::Rng rng(11);
  for (int i = 0; i < 20; ++i) {
    const GraspSet g = testing::Sphere(rng, 11);
    const QualityResult r = EvaluateQuality(g.contacts, g.Request(Method::kFast));
    EXPECT_LE(r.diagnostics.iterations, static_cast<int>(r.wrench_count) - 7);
    EXPECT_FALSE(r.diagnostics.fell_back_to_qhull);
  }
}

}  // namespace
}  // namespace dtgrasp::quality
