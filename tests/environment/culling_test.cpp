// Culling: the swept-box test against brute force, and the Barrett hand over a table —
// clear above it, start_blocked through it, approach_blocked when its approach reaches it,
// clearance taken into account.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "environment/culling.h"
#include "environment/scene.h"
#include "hand/hand_model.h"

namespace dtgrasp::environment {
namespace {

// Points of the swept box on a grid (box points at each of several sweep steps).
bool SampledMeets(const OrientedBox& box, const Eigen::Vector3d& sweep, const Eigen::Vector3d& cube, double half,
                  int n) {
  for (int t = 0; t <= n; ++t) {
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        for (int k = 0; k <= n; ++k) {
          const Eigen::Vector3d u(2.0 * i / n - 1, 2.0 * j / n - 1, 2.0 * k / n - 1);
          const Eigen::Vector3d p = box.centre + box.R * u.cwiseProduct(box.half) + sweep * (double(t) / n);
          if (((p - cube).cwiseAbs().array() < half).all()) return true;
        }
      }
    }
  }
  return false;
}

TEST(SweptBoxMeetsCube, AgreesWithSampling) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.2, 1.0);
  int agree_hits = 0, misses = 0;
  for (int trial = 0; trial < 400; ++trial) {
    OrientedBox box;
    box.centre = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
    box.R = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    box.half = Eigen::Vector3d(pos(rng), pos(rng), pos(rng)) * 0.3;
    const Eigen::Vector3d sweep = trial % 3 == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d cube(u(rng), u(rng), u(rng));
    const double half = 0.05 + 0.2 * pos(rng);
    const bool sat = SweptBoxMeetsCube(box, sweep, cube, half);
    if (SampledMeets(box, sweep, cube, half, 12)) {
      EXPECT_TRUE(sat) << "trial " << trial << ": a sampled point of the swept box is inside the cube";
      ++agree_hits;
    } else if (sat) {
      // No sample inside: then it must at least nearly touch (a sliver between samples).
      EXPECT_TRUE(SampledMeets(box, sweep, cube, half * 1.15, 24)) << "trial " << trial;
    } else {
      ++misses;
    }
  }
  EXPECT_GT(agree_hits, 25);
  EXPECT_GT(misses, 50);
}

TEST(SweptBoxMeetsCube, TouchingIsNotMeeting) {
  OrientedBox box;
  box.half = Eigen::Vector3d(0.5, 0.5, 0.5);
  EXPECT_FALSE(SweptBoxMeetsCube(box, Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 0.0), 0.5));
  EXPECT_TRUE(SweptBoxMeetsCube(box, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.99, 0.0, 0.0), 0.5));
  // Swept into it, and stopping short of it.
  EXPECT_TRUE(SweptBoxMeetsCube(box, Eigen::Vector3d(2.1, 0.0, 0.0), Eigen::Vector3d(3.0, 0.0, 0.0), 0.5));
  EXPECT_FALSE(SweptBoxMeetsCube(box, Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d(3.0, 0.0, 0.0), 0.5));
  EXPECT_FALSE(SweptBoxMeetsCube(box, Eigen::Vector3d(1.9, 0.0, 0.0), Eigen::Vector3d(3.0, 0.0, 0.0), 0.5));
}

class TableCulling : public ::testing::Test {
 protected:
  void SetUp() override {
    hand_ = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
    Scene scene;
    Table table;  // top at z = 0 (a voxel boundary), 1 m square
    scene.table = table;
    tree_ = MakeScene(scene, 0.005);
    preshape_ = hand_->MakeState(hand_->settings().spread_preset).joint_values;
    // The hand approaching straight down: its approach axis (z_H) to -z_W.
    ASSERT_TRUE(hand_->settings().approach_axis_H.isApprox(Eigen::Vector3d::UnitZ()));
    down_ = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::AlignedBox3d bounds = HandBounds(*hand_, preshape_);
    lowest_ = bounds.max().z();  // z_H farthest along the approach: the lowest point in W
  }
  // The hand approaching down with its lowest point `gap` above the table top.
  Eigen::Isometry3d Above(double gap) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = down_;
    X.translation() = Eigen::Vector3d(0.0, 0.0, lowest_ + gap);
    return X;
  }
  std::shared_ptr<const hand::HandModel> hand_;
  std::shared_ptr<octomap::OcTree> tree_;
  std::vector<double> preshape_;
  Eigen::Matrix3d down_;
  double lowest_ = 0.0;
};

TEST_F(TableCulling, TheHandAboveTheTableIsClearThroughItBlocked) {
  const Culler culler(tree_, Eigen::Isometry3d::Identity(), hand_);
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  EXPECT_EQ(culler.Check(Above(0.10), preshape_, down, 0.0), Blocked::kNone);
  EXPECT_EQ(culler.Check(Above(0.002), preshape_, down, 0.0), Blocked::kNone);
  EXPECT_EQ(culler.Check(Above(-0.01), preshape_, down, 0.0), Blocked::kStart);
  EXPECT_EQ(culler.Check(Above(-0.1), preshape_, down, 0.0), Blocked::kStart);
  // Wholly under the 3 cm slab: nothing occupied there.
  EXPECT_EQ(culler.Check(Above(-0.5), preshape_, down, 0.0), Blocked::kNone);
  // Moving down 8 cm from 10 cm above stops short; from 5 cm it reaches the table.
  EXPECT_EQ(culler.Check(Above(0.10), preshape_, down, 0.08), Blocked::kNone);
  EXPECT_EQ(culler.Check(Above(0.05), preshape_, down, 0.08), Blocked::kApproach);
  // Moving up from just above is clear; a start in the table is start_blocked whatever follows.
  EXPECT_EQ(culler.Check(Above(0.002), preshape_, -down, 0.2), Blocked::kNone);
  EXPECT_EQ(culler.Check(Above(-0.01), preshape_, -down, 0.2), Blocked::kStart);
}

TEST_F(TableCulling, ClearanceGrowsTheHand) {
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  EXPECT_EQ(Culler(tree_, Eigen::Isometry3d::Identity(), hand_, 0.0).Check(Above(0.004), preshape_, down, 0.0),
            Blocked::kNone);
  EXPECT_EQ(Culler(tree_, Eigen::Isometry3d::Identity(), hand_, 0.01).Check(Above(0.004), preshape_, down, 0.0),
            Blocked::kStart);
  EXPECT_THROW(Culler(tree_, Eigen::Isometry3d::Identity(), hand_, -0.01), std::invalid_argument);
  EXPECT_THROW(Culler(nullptr, Eigen::Isometry3d::Identity(), hand_), std::invalid_argument);
  EXPECT_THROW(Culler(tree_, Eigen::Isometry3d::Identity(), nullptr), std::invalid_argument);
}

TEST_F(TableCulling, TheObjectPoseMovesTheHandWithIt) {
  // The object 20 cm above the table (X_WO): a hand pose that is 5 cm below the object's
  // origin in O is 15 cm above the table in W.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation().z() = 0.2;
  const Culler culler(tree_, X_WO, hand_);
  EXPECT_EQ(culler.Check(Above(-0.05), preshape_, Eigen::Vector3d(0, 0, -1), 0.0), Blocked::kNone);
  EXPECT_EQ(culler.Check(Above(-0.25), preshape_, Eigen::Vector3d(0, 0, -1), 0.0), Blocked::kStart);
}

}  // namespace
}  // namespace dtgrasp::environment
