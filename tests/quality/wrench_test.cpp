// Contact wrenches: GraspIt!'s friction pyramid, torque scaling, input validation.

#include <cmath>
#include <limits>
#include <stdexcept>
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

TEST(ContactWrenchesTest, PyramidEdgesFollowGraspIt) {
  // A contact at p pushing along n = −z: tx = normalise(n × x̂) = −ŷ, ty = n × tx = −x̂.
  const Contact c{Eigen::Vector3d(0.01, 0.02, 0.05), -Eigen::Vector3d::UnitZ()};
  QualityRequest r = Request(0.5, 0.1);
  r.p_OCm = Eigen::Vector3d(0.0, 0.0, 0.01);
  const WrenchMatrix w = ContactWrenches({c}, r);
  ASSERT_EQ(w.cols(), 8);
  const Eigen::Vector3d n = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d tx = -Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ty = -Eigen::Vector3d::UnitX();
  for (int k = 0; k < 8; ++k) {
    const double theta = 2 * kPi * k / 8;
    const Eigen::Vector3d f = n + 0.5 * (std::cos(theta) * tx + std::sin(theta) * ty);
    const Eigen::Vector3d tau = (c.p_OC - r.p_OCm).cross(f) / 0.1;
    EXPECT_NEAR((w.col(k).head<3>() - f).norm(), 0.0, 1e-15) << "edge " << k;
    EXPECT_NEAR((w.col(k).tail<3>() - tau).norm(), 0.0, 1e-14) << "edge " << k;
    // Unit normal force, tangential part of length μ (unnormalised edges).
    EXPECT_NEAR(w.col(k).head<3>().dot(n), 1.0, 1e-15);
    EXPECT_NEAR((w.col(k).head<3>() - n).norm(), 0.5, 1e-15);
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
