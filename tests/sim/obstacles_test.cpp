// The simulation's obstacles (sim/obstacles.h, EvalRequest::obstacles): the grid answers
// as testing every cube does; the approach stops at an obstacle, a finger stops at one,
// contacts are only ever on the object, a start in one is refused; obstacles the hand
// never meets change nothing, bit for bit.

#include "sim/obstacles.h"

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fixture/eval_result.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"
#include "sim/sim.h"

namespace dtgrasp::sim {
namespace {

constexpr double kPalmFace = 0.0;  // the Barrett palm's face is the plane z_H = 0

std::shared_ptr<const hand::HandModel> Barrett() {
  static const auto hand =
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  return hand;
}

// Cubes of side 2·half filling the axis-aligned box [lo, hi] (W), centred on a grid.
std::vector<Obstacles::Cube> Slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double half) {
  std::vector<Obstacles::Cube> cubes;
  const Eigen::Vector3i n = ((hi - lo) / (2 * half)).array().round().cast<int>();
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k)
        cubes.push_back({lo + (2 * half) * (Eigen::Vector3d(i, j, k).array() + 0.5).matrix(), half});
  return cubes;
}

Eigen::Isometry3d RandomPose(std::mt19937& rng, double reach) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  X.translation() = reach * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

TEST(Obstacles, TheGridAnswersAsTestingEveryCube) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.15, 0.15), size(0.002, 0.04);
  std::vector<Obstacles::Cube> cubes;
  for (int i = 0; i < 400; ++i) cubes.push_back({Eigen::Vector3d(u(rng), u(rng), u(rng)), i % 10 == 0 ? 0.02 : 0.0025});
  const Eigen::Isometry3d X_WO = RandomPose(rng, 0.05);
  const double margin = 0.003;
  const Obstacles obstacles(cubes, X_WO, margin);
  int met = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::Isometry3d X_OB = RandomPose(rng, 0.2);
    const OrientedBox box_O{X_OB.translation(), X_OB.linear(), Eigen::Vector3d(size(rng), size(rng), size(rng))};
    OrientedBox box_W{X_WO * box_O.centre, X_WO.linear() * box_O.R, box_O.half.array() + margin};
    bool brute = false;
    for (const Obstacles::Cube& c : cubes) brute = brute || SweptBoxMeetsCube(box_W, Eigen::Vector3d::Zero(), c.centre_W, c.half_side);
    ASSERT_EQ(obstacles.Meets(box_O), brute) << "trial " << trial;
    met += brute ? 1 : 0;
  }
  // Both answers occur often enough for the comparison to mean something.
  EXPECT_GT(met, 300);
  EXPECT_LT(met, 2700);
}

TEST(Obstacles, RefusesBadInputNamingIt) {
  const std::vector<Obstacles::Cube> one{{Eigen::Vector3d::Zero(), 0.01}};
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles(one, I, -0.001), std::invalid_argument, "margin");
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles(one, I, 0.06), std::invalid_argument, "margin");
  Eigen::Isometry3d scaled = I;
  scaled.linear() *= 2.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles(one, scaled, 0.0), std::invalid_argument, "rigid");
  Eigen::Isometry3d nan = I;
  nan.translation().x() = std::nan("");
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles(one, nan, 0.0), std::invalid_argument, "rigid");
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles({{Eigen::Vector3d::Zero(), 0.0}}, I, 0.0), std::invalid_argument, "cube 0");
  DTGRASP_EXPECT_THROWS_MESSAGE(Obstacles({{Eigen::Vector3d(0, std::nan(""), 0), 0.01}}, I, 0.0), std::invalid_argument,
                                "cube 0");
}

TEST(Obstacles, CoversOnlyInsideTheRegionGrownByTheMargin) {
  const Eigen::AlignedBox3d region(Eigen::Vector3d::Constant(-0.1), Eigen::Vector3d::Constant(0.1));
  const Obstacles obstacles({}, Eigen::Isometry3d::Identity(), 0.01, region);
  EXPECT_TRUE(obstacles.Covers(Eigen::Vector3d(0.08, 0, 0), 0.005));   // 0.08 + 0.005 + 0.01 < 0.1
  EXPECT_FALSE(obstacles.Covers(Eigen::Vector3d(0.09, 0, 0), 0.005));  // the margin takes it out
  EXPECT_FALSE(obstacles.Covers(Eigen::Vector3d(0.0, 0, 0), 0.095));
  EXPECT_TRUE(Obstacles({}, Eigen::Isometry3d::Identity(), 0.0).Covers(Eigen::Vector3d(5, 0, 0), 1.0));  // no region
  // In W: the region is W's, the point the object's.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation().x() = 0.05;
  const Obstacles moved({}, X_WO, 0.0, region);
  EXPECT_TRUE(moved.Covers(Eigen::Vector3d(-0.1, 0, 0), 0.04));
  EXPECT_FALSE(moved.Covers(Eigen::Vector3d(0.03, 0, 0), 0.04));
}

// The hand onto the top of the 6 x 9 x 14 cm box (centred at O), approaching -z, the
// palm face 30 mm above it, the fingers across the 6 cm side (as sim_test's box case).
class SimWithObstacles : public ::testing::Test {
 protected:
  SimWithObstacles() : model_(Barrett(), objects::MakeObject("box")), data_(model_) {
    request_.X_OH.linear().col(0) = Eigen::Vector3d::UnitY();
    request_.X_OH.linear().col(1) = Eigen::Vector3d::UnitX();
    request_.X_OH.linear().col(2) = -Eigen::Vector3d::UnitZ();
    request_.X_OH.translation() = Eigen::Vector3d(0, 0, 0.07 + kPalmFace + 0.03);
    request_.spread = 0.0;
  }
  EvalResult Run(std::vector<Obstacles::Cube> cubes, double margin = 0.0,
                 const Eigen::AlignedBox3d& region = Eigen::AlignedBox3d()) {
    EvalRequest r = request_;
    // The obstacles in a world frame 1 m off the object's, turned (the cubes stay
    // axis-aligned in W; given here in O and moved into W).
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.translation() = Eigen::Vector3d(1.0, -0.5, 0.2);
    for (Obstacles::Cube& c : cubes) c.centre_W = X_WO * c.centre_W;
    Eigen::AlignedBox3d region_W = region;
    if (!region.isEmpty()) region_W = Eigen::AlignedBox3d(X_WO * region.min(), X_WO * region.max());
    obstacles_ = std::make_shared<const Obstacles>(std::move(cubes), X_WO, margin, region_W);
    r.obstacles = obstacles_;
    return Evaluate(model_, data_, r);
  }
  // Whether the hand at the result's final configuration meets an obstacle.
  bool EndsInObstacle(const EvalResult& r) const {
    std::vector<Eigen::Isometry3d> X_HL;
    model_.hand().ForwardKinematics(r.joint_values, X_HL);
    for (std::size_t l = 0; l < X_HL.size(); ++l)
      for (const hand::Shape& s : model_.hand().links()[l].shapes) {
        const Eigen::Isometry3d X_OG = r.X_OH * X_HL[l] * s.X_LG;
        if (obstacles_->Meets({X_OG.translation(), X_OG.linear(), s.BoundingHalfExtents()})) return true;
      }
    return false;
  }
  static bool OnTheBox(const Contact& c) {
    const Eigen::Vector3d q = c.p_OC.cwiseAbs() - Eigen::Vector3d(0.03, 0.045, 0.07);
    return std::abs(std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm()) < 1e-4;
  }

  SimModel model_;
  SimData data_;
  EvalRequest request_;
  std::shared_ptr<const Obstacles> obstacles_;
};

TEST_F(SimWithObstacles, TheApproachStopsAtAPlateAboveTheObject) {
  // A 4 x 4 cm plate of 5 mm voxels between the palm face (z = 0.10) and the box's top
  // (z = 0.07), from z = 0.085 to 0.09: the palm stops on it after 10 mm.
  const auto plate = Slab(Eigen::Vector3d(-0.02, -0.02, 0.085), Eigen::Vector3d(0.02, 0.02, 0.09), 0.0025);
  const EvalResult r = Run(plate);
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  EXPECT_TRUE(r.approach_stopped);
  EXPECT_FALSE(r.start_blocked);
  const double tolerance = 0.5 * model_.hand().settings().contact_threshold;
  EXPECT_LE(r.approach_distance, 0.01);
  EXPECT_GT(r.approach_distance, 0.01 - tolerance - 1e-9);
  for (const Contact& c : r.contacts) EXPECT_TRUE(OnTheBox(c)) << c.link_name;
  EXPECT_FALSE(EndsInObstacle(r));
  // With a 3 mm margin the palm keeps 3 mm from the plate.
  const EvalResult kept = Run(plate, 0.003);
  EXPECT_TRUE(kept.approach_stopped);
  EXPECT_LE(kept.approach_distance, 0.007);
  EXPECT_GT(kept.approach_distance, 0.007 - tolerance - 1e-9);
}

TEST_F(SimWithObstacles, AFingerStopsAtAWallBesideTheObject) {
  const EvalResult free = Run({});
  ASSERT_EQ(free.status, EvalStatus::kGrasped);
  // The thumb (-y_H = -x_O) closes onto the box's face x = -0.03. A wall of 2 mm voxels
  // 2 mm outside that face, from the box's bottom to 20 mm below its top (the thumb's
  // base housing and its open proximal link stand 12.8 and 14 mm proud of the palm face,
  // so a wall up to the top would stop the approach): the thumb stops on the wall.
  const auto wall = Slab(Eigen::Vector3d(-0.036, -0.046, -0.07), Eigen::Vector3d(-0.032, 0.046, 0.05), 0.001);
  const EvalResult r = Run(wall);
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  EXPECT_FALSE(r.approach_stopped);
  EXPECT_EQ(r.approach_distance, free.approach_distance);  // the palm still reaches the box
  const std::size_t thumb = r.fingers.size() - 1;
  EXPECT_TRUE(r.fingers[thumb].touched_obstacle);
  EXPECT_FALSE(r.fingers[thumb].touched_object);
  EXPECT_EQ(r.fingers[thumb].stop, FingerStop::kContact);
  EXPECT_LT(r.fingers[thumb].value, free.fingers[thumb].value);
  for (std::size_t f = 0; f < thumb; ++f) {
    EXPECT_FALSE(r.fingers[f].touched_obstacle) << f;
    EXPECT_EQ(r.fingers[f].value, free.fingers[f].value) << f;  // the others close as before
  }
  for (const Contact& c : r.contacts) {
    EXPECT_TRUE(OnTheBox(c)) << c.link_name;
    EXPECT_NE(model_.hand().finger_of_link()[static_cast<std::size_t>(c.link)], static_cast<int>(thumb)) << c.link_name;
  }
  EXPECT_FALSE(EndsInObstacle(r));
  // Without the thumb's opposition (only friction at the palm holds against the other
  // two fingers) the grasp is weaker.
  EXPECT_TRUE(free.force_closure);
  EXPECT_LT(r.epsilon, free.epsilon);
}

TEST_F(SimWithObstacles, AStartInAnObstacleIsStartInCollision) {
  // A voxel where the palm is.
  const EvalResult r = Run({{request_.X_OH.translation(), 0.0025}});
  EXPECT_EQ(r.status, EvalStatus::kStartInCollision);
  EXPECT_TRUE(r.start_blocked);
  EXPECT_EQ(r.approach_distance, 0.0);
  EXPECT_TRUE(r.contacts.empty());
}

TEST_F(SimWithObstacles, ObstaclesTheHandNeverMeetsChangeNothingBitForBit) {
  const EvalResult none = Evaluate(model_, data_, request_);
  testing::ExpectBitwiseEqual(Run({}), none);
  // A table 5 mm below the box's bottom (z = -0.07) and a wall 20 cm to the side.
  auto far = Slab(Eigen::Vector3d(-0.2, -0.2, -0.095), Eigen::Vector3d(0.2, 0.2, -0.075), 0.0025);
  const auto wall = Slab(Eigen::Vector3d(0.3, -0.2, -0.07), Eigen::Vector3d(0.32, 0.2, 0.2), 0.005);
  far.insert(far.end(), wall.begin(), wall.end());
  const EvalResult r = Run(far);
  testing::ExpectBitwiseEqual(r, none);
  EXPECT_FALSE(r.approach_stopped);
  for (const FingerOutcome& f : r.fingers) EXPECT_FALSE(f.touched_obstacle);
}

TEST_F(SimWithObstacles, AStartFromWhichTheHandCouldLeaveTheRegionIsRefused) {
  // The region must hold the ball of the hand's reach plus the max travel about the
  // start's origin: the hand could meet any obstacle within it.
  const double r = model_.hand().reach() + model_.hand().settings().max_travel;
  const Eigen::Vector3d p = request_.X_OH.translation();
  const Eigen::AlignedBox3d exact(p.array() - r, p.array() + r);
  EXPECT_EQ(Run({}, 0.0, exact).status, EvalStatus::kGrasped);
  // 1 mm short on one side (below the start, where the fingers never go): refused.
  Eigen::AlignedBox3d short_below = exact;
  short_below.min().z() += 0.001;
  DTGRASP_EXPECT_THROWS_MESSAGE(Run({}, 0.0, short_below), std::invalid_argument, "outside the region");
  // The margin counts too.
  DTGRASP_EXPECT_THROWS_MESSAGE(Run({}, 0.001, exact), std::invalid_argument, "outside the region");
}

TEST(HandReach, BoundsEveryPointOfTheHandInAnyConfiguration) {
  const hand::HandModel& hand = *Barrett();
  std::mt19937 rng(3);
  double farthest = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> q(hand.joints().size());
    for (std::size_t j = 0; j < q.size(); ++j) {
      std::uniform_real_distribution<double> u(hand.joints()[j].lower, hand.joints()[j].upper);
      q[j] = u(rng);
    }
    std::vector<Eigen::Isometry3d> X_HL;
    hand.ForwardKinematics(q, X_HL);
    for (std::size_t l = 0; l < X_HL.size(); ++l)
      for (const hand::Shape& s : hand.links()[l].shapes) {
        const Eigen::Vector3d h = s.BoundingHalfExtents();
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner((c & 1 ? 1 : -1) * h.x(), (c & 2 ? 1 : -1) * h.y(), (c & 4 ? 1 : -1) * h.z());
          farthest = std::max(farthest, (X_HL[l] * s.X_LG * corner).norm());
        }
      }
  }
  EXPECT_LE(farthest, hand.reach());
  EXPECT_GT(farthest, 0.5 * hand.reach());  // a bound, not a wild one
}

}  // namespace
}  // namespace dtgrasp::sim
