#include "planner/ranking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fixture/fixture.h"

namespace dtgrasp::planner {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

GraspPose Pose(const Eigen::Vector3d& p, double angle_about_z, std::vector<double> joints = {0.0, 0.5, 0.5}) {
  GraspPose g;
  g.X_OH = Eigen::Translation3d(p) * Eigen::AngleAxisd(angle_about_z, Eigen::Vector3d::UnitZ());
  g.joint_values = std::move(joints);
  return g;
}

TEST(RankingTest, RotationAngle) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_NEAR(RotationAngle(I, I), 0.0, 1e-15);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 2).normalized()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(I, R), 0.3, 1e-12);
  EXPECT_NEAR(RotationAngle(R, I), 0.3, 1e-12);
  const Eigen::Matrix3d half =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(I, half), std::numbers::pi, 1e-12);
  EXPECT_NEAR(RotationAngle(R, R * Eigen::AngleAxisd(1e-7, Eigen::Vector3d::UnitX()).toRotationMatrix()),
              1e-7, 1e-12);
}

TEST(RankingTest, SameGraspNeedsEveryToleranceMet) {
  const DistinctConfig c;  // 1 cm, 10 deg, 10 deg
  const GraspPose a = Pose({0, 0, 0}, 0.0);
  EXPECT_TRUE(SameGrasp(a, Pose({0.009, 0, 0}, 9 * kDeg), c));
  EXPECT_FALSE(SameGrasp(a, Pose({0.011, 0, 0}, 0.0), c));
  EXPECT_FALSE(SameGrasp(a, Pose({0, 0, 0}, 11 * kDeg), c));
  EXPECT_TRUE(SameGrasp(a, Pose({0, 0, 0}, 0.0, {0.0, 0.5 + 9 * kDeg, 0.5}), c));
  EXPECT_FALSE(SameGrasp(a, Pose({0, 0, 0}, 0.0, {0.0, 0.5, 0.5 + 11 * kDeg}), c));
  EXPECT_FALSE(SameGrasp(a, Pose({0, 0, 0}, 0.0, {0.0, 0.5}), c));
}

TEST(RankingTest, LeaderClusteringKeepsTheBestOfEachCluster) {
  // Ranked best first: 0 leads; 1 near 0; 2 far; 3 near both 0 and 2 joins 0 (the first);
  // 4 near 1 only (1 is no leader, so 4 is a new one).
  const std::vector<GraspPose> ranked = {
      Pose({0, 0, 0}, 0.0),     Pose({0.008, 0, 0}, 0.0), Pose({0.05, 0, 0}, 0.0),
      Pose({0.004, 0, 0}, 0.0), Pose({0.016, 0, 0}, 0.0),
  };
  DistinctConfig c;
  c.position_tolerance = 0.01;
  c.angle_tolerance_deg = 5.0;
  const std::vector<std::size_t> leader = ClusterDistinct(ranked, c);
  EXPECT_EQ(leader, (std::vector<std::size_t>{0, 0, 2, 0, 4}));
  // Zero tolerances: every grasp that is not identical is distinct.
  c.position_tolerance = 0.0;
  EXPECT_EQ(ClusterDistinct(ranked, c), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(ClusterDistinct({}, c).empty());
}

TEST(RankingTest, BadConfigNamesTheField) {
  DistinctConfig c;
  c.position_tolerance = -1.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(ClusterDistinct({}, c), std::invalid_argument,
                                "DistinctConfig.position_tolerance");
  c = {};
  c.angle_tolerance_deg = std::nan("");
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DistinctConfig.angle_tolerance_deg");
  c = {};
  c.joint_tolerance_deg = 400.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DistinctConfig.joint_tolerance_deg");
}

}  // namespace
}  // namespace dtgrasp::planner
