// Contact wrenches: GraspIt!'s friction pyramid, torque scaling, input validation.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "fixture/fixture.h"
#include "quality/quality.h"

namespace dtgrasp::quality {
namespace {

constexpr double kPi = 3.14159265358979323846;

QualityRequest Request(double mu = 1.0, double max_radius = 0.1) {
  QualityRequest r;
  r.mu = mu;
  r.max_radius = max_radius;
  return r;
}

TEST(ContactWrenchesTest, PyramidEdgesMatchHandWorkedValues) {
  // A contact at p pushing along n = −z, μ = 0.5, centre of mass Cm, max radius 0.1.
  // By hand: tx = normalise(n × x̂) = −ŷ, ty = n × tx = −x̂, so edge k (θ = kπ/4) is
  // f_k = (−0.5 sin θ, −0.5 cos θ, −1); with r = p − Cm = (0.01, 0.02, 0.04),
  // τ_k = r × f_k / 0.1 = (−0.2 − 0.4 f_y, 0.1 + 0.4 f_x, 0.1 f_y − 0.2 f_x).
  const Contact c{Eigen::Vector3d(0.01, 0.02, 0.05), -Eigen::Vector3d::UnitZ()};
  QualityRequest r = Request(0.5, 0.1);
  r.p_OCm = Eigen::Vector3d(0.0, 0.0, 0.01);
  const WrenchMatrix w = ContactWrenches({c}, r);
  ASSERT_EQ(w.cols(), 8);
  const double s = std::sqrt(2.0) / 4.0;  // 0.5 sin 45°
  const double force[8][3] = {{0, -0.5, -1}, {-s, -s, -1}, {-0.5, 0, -1}, {-s, s, -1},
                              {0, 0.5, -1},  {s, s, -1},   {0.5, 0, -1},  {s, -s, -1}};
  const double torque[8][3] = {{0, 0.1, -0.05},
                               {-0.2 + 0.4 * s, 0.1 - 0.4 * s, 0.1 * s},
                               {-0.2, -0.1, 0.1},
                               {-0.2 - 0.4 * s, 0.1 - 0.4 * s, 0.3 * s},
                               {-0.4, 0.1, 0.05},
                               {-0.2 - 0.4 * s, 0.1 + 0.4 * s, -0.1 * s},
                               {-0.2, 0.3, -0.1},
                               {-0.2 + 0.4 * s, 0.1 + 0.4 * s, -0.3 * s}};
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d f(force[k][0], force[k][1], force[k][2]);
    const Eigen::Vector3d tau(torque[k][0], torque[k][1], torque[k][2]);
    EXPECT_LT((w.col(k).head<3>() - f).norm(), 1e-15) << "edge " << k << ": " << w.col(k).transpose();
    EXPECT_LT((w.col(k).tail<3>() - tau).norm(), 1e-14) << "edge " << k << ": " << w.col(k).transpose();
  }
}

// Properties of the linearised cone that hold for any normal, checked on oblique ones
// and one within 1e-9 of x̂ (where the tangent frame switches to ẑ).
TEST(ContactWrenchesTest, EdgesLieOnTheFrictionConeEvenlyAroundTheNormal) {
  const std::vector<Eigen::Vector3d> normals = {
      Eigen::Vector3d(0.6, 0.0, -0.8), Eigen::Vector3d(0.48, 0.6, 0.64), Eigen::Vector3d(-2, 3, -6) / 7.0,
      Eigen::Vector3d(1.0, 1e-5, 0.0).normalized(), Eigen::Vector3d(-1.0, 0.0, 0.0)};
  for (const double mu : {0.3, 1.0}) {
    for (const int edges : {3, 8, 13}) {
      for (const Eigen::Vector3d& n : normals) {
        SCOPED_TRACE("mu " + std::to_string(mu) + ", " + std::to_string(edges) + " edges, n = (" +
                     std::to_string(n.x()) + ", " + std::to_string(n.y()) + ", " + std::to_string(n.z()) + ")");
        QualityRequest r = Request(mu, 0.05);
        r.cone_edges = edges;
        const Eigen::Vector3d p(0.02, -0.01, 0.03);
        const WrenchMatrix w = ContactWrenches({Contact{p, n}}, r);
        ASSERT_EQ(w.cols(), edges);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int k = 0; k < edges; ++k) {
          const Eigen::Vector3d f = w.col(k).head<3>();
          sum += f;
          // Unit normal force, tangential part μ: on the cone of half-angle atan μ.
          EXPECT_NEAR(f.dot(n), 1.0, 1e-12) << "edge " << k;
          EXPECT_NEAR((f - n).norm(), mu, 1e-12) << "edge " << k;
          EXPECT_NEAR(std::atan2(f.cross(n).norm(), f.dot(n)), std::atan(mu), 1e-12) << "edge " << k;
          // Neighbours 2π/K apart, turning counter-clockwise about n.
          const Eigen::Vector3d t0 = f - n, t1 = w.col((k + 1) % edges).head<3>() - n;
          EXPECT_NEAR(std::atan2(t0.cross(t1).dot(n), t0.dot(t1)), 2 * kPi / edges, 1e-12) << "edge " << k;
          // A torque is orthogonal to its lever arm (the centre of mass is the origin) and
          // to its force.
          const Eigen::Vector3d tau = w.col(k).tail<3>();
          EXPECT_NEAR(tau.dot(p), 0.0, 1e-15) << "edge " << k;
          EXPECT_NEAR(tau.dot(f), 0.0, 1e-14) << "edge " << k;
        }
        // The edges are symmetric about the normal: they sum to K n.
        EXPECT_LT((sum - edges * n).norm(), 1e-12);
      }
    }
  }
}

TEST(ContactWrenchesTest, ObliqueNormalMatchesHandWorkedEdges) {
  // n = (0.6, 0, −0.8): n × x̂ = (0, −0.8, 0), so tx = −ŷ; ty = n × tx = (−0.8, 0, −0.6).
  // μ = 1: edge 0 = n + tx, edge 2 (θ = π/2) = n + ty, edge 4 = n − tx, edge 6 = n − ty.
  // The contact 5 cm from the centre along ŷ, max radius 5 cm: τ = ŷ × f = (f_z, 0, −f_x).
  const Contact c{Eigen::Vector3d(0.0, 0.05, 0.0), Eigen::Vector3d(0.6, 0.0, -0.8)};
  const WrenchMatrix w = ContactWrenches({c}, Request(1.0, 0.05));
  ASSERT_EQ(w.cols(), 8);
  const double want[4][6] = {{0.6, -1.0, -0.8, -0.8, 0.0, -0.6},
                             {-0.2, 0.0, -1.4, -1.4, 0.0, 0.2},
                             {0.6, 1.0, -0.8, -0.8, 0.0, -0.6},
                             {1.4, 0.0, -0.2, -0.2, 0.0, -1.4}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix<double, 6, 1> expected = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(want[i]);
    EXPECT_LT((w.col(2 * i) - expected).norm(), 1e-15) << "edge " << 2 * i << ": " << w.col(2 * i).transpose();
  }
}

TEST(ContactWrenchesTest, NormalAlongXUsesZForTheTangentFrame) {
  const Contact c{Eigen::Vector3d(-0.05, 0, 0), Eigen::Vector3d::UnitX()};
  const WrenchMatrix w = ContactWrenches({c}, Request(1.0));
  // n × ẑ = x̂ × ẑ = −ŷ: edge 0 is n + tx.
  EXPECT_NEAR((w.col(0).head<3>() - Eigen::Vector3d(1, -1, 0)).norm(), 0.0, 1e-15);
  // ty = n × tx = x̂ × (−ŷ) = −ẑ: edge 2 (θ = π/2) is n + ty.
  EXPECT_NEAR((w.col(2).head<3>() - Eigen::Vector3d(1, 0, -1)).norm(), 0.0, 1e-15);
}

TEST(ContactWrenchesTest, ColumnsAreContactByContactEdgeByEdge) {
  const std::vector<Contact> contacts = {{Eigen::Vector3d(0, 0, 0.05), -Eigen::Vector3d::UnitZ()},
                                         {Eigen::Vector3d(0, 0, -0.05), Eigen::Vector3d::UnitZ()}};
  QualityRequest r = Request(0.3);
  r.cone_edges = 5;
  const WrenchMatrix w = ContactWrenches(contacts, r);
  ASSERT_EQ(w.cols(), 10);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(w(2, k), -1.0, 1e-15);
    EXPECT_NEAR(w(2, 5 + k), 1.0, 1e-15);
  }
}

TEST(ContactWrenchesTest, FrictionlessGivesOneWrenchPerContact) {
  const Contact c{Eigen::Vector3d(0.03, 0.0, 0.04), Eigen::Vector3d(-0.6, 0.0, -0.8)};
  const WrenchMatrix w = ContactWrenches({c, c}, Request(0.0, 0.05));
  ASSERT_EQ(w.cols(), 2);
  EXPECT_NEAR((w.col(0).head<3>() - c.nhat_OC_in).norm(), 0.0, 1e-15);
  EXPECT_NEAR((w.col(0).tail<3>() - c.p_OC.cross(c.nhat_OC_in) / 0.05).norm(), 0.0, 1e-15);
}

TEST(ContactWrenchesTest, TorqueIsScaledByTheMaxRadius) {
  const Contact c{Eigen::Vector3d(0.02, 0.01, 0.05), Eigen::Vector3d(0, 0, -1)};
  const WrenchMatrix a = ContactWrenches({c}, Request(1.0, 0.1));
  const WrenchMatrix b = ContactWrenches({c}, Request(1.0, 0.2));
  EXPECT_NEAR((a.topRows<3>() - b.topRows<3>()).norm(), 0.0, 0.0);
  EXPECT_NEAR((a.bottomRows<3>() - 2.0 * b.bottomRows<3>()).norm(), 0.0, 1e-14);
}

TEST(ContactWrenchesTest, BadInputThrowsNamingTheValue) {
  const Contact good{Eigen::Vector3d(0, 0, 0.05), -Eigen::Vector3d::UnitZ()};
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good}, Request(-0.1)), std::invalid_argument, "mu must be");
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good}, Request(std::nan(""))), std::invalid_argument, "mu");
  QualityRequest edges = Request();
  edges.cone_edges = 2;
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good}, edges), std::invalid_argument, "cone_edges must be in [3, 1000], got 2");
  edges.mu = 0.0;  // edges are irrelevant without friction
  EXPECT_NO_THROW(ContactWrenches({good}, edges));
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good}, Request(1.0, 0.0)), std::invalid_argument,
                                "max_radius must be finite and > 0");
  QualityRequest center = Request();
  center.p_OCm.x() = std::numeric_limits<double>::infinity();
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good}, center), std::invalid_argument, "p_OCm");
  const Contact long_normal{Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0, 0, -2)};
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({good, long_normal}, Request()), std::invalid_argument,
                                "contact 1: normal is not a unit vector (length 2)");
  const Contact nan_point{Eigen::Vector3d(std::nan(""), 0, 0), -Eigen::Vector3d::UnitZ()};
  DTGRASP_EXPECT_THROWS_MESSAGE(ContactWrenches({nan_point}, Request()), std::invalid_argument,
                                "contact 0: point is not finite");
  WrenchMatrix w = WrenchMatrix::Identity(6, 8);
  w(3, 7) = std::nan("");
  DTGRASP_EXPECT_THROWS_MESSAGE(EvaluateWrenchSpace(w, Request()), std::invalid_argument, "wrench 7 is not finite");
}

TEST(ContactWrenchesTest, MethodNames) {
  EXPECT_EQ(ParseMethod("fast"), Method::kFast);
  EXPECT_EQ(ParseMethod("qhull"), Method::kQhull);
  EXPECT_EQ(ToString(Method::kQhull), "qhull");
  DTGRASP_EXPECT_THROWS_MESSAGE(ParseMethod("hull"), std::invalid_argument, "unknown method 'hull'");
  EXPECT_EQ(ToString(QualityStatus::kNotForceClosure), "not_force_closure");
}

}  // namespace
}  // namespace dtgrasp::quality
