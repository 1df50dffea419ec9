// Planning with obstacles (UseEnvironment: PlannerConfig::culler and the simulation's
// obstacles): an object on a table and in an open bin. The grasps returned are checked
// independently of the culler — points filling the hand's shapes at the start pose,
// along the approach and at the end, looked up in the octree — and culling is compared
// with planning without it and discarding what it would have culled.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "environment/culling.h"
#include "fixture/fixture.h"
#include "environment/scene.h"
#include "hand/hand_model.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::planner {
namespace {

class PlanningWithObstacles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    hand_ = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
    mug_ = std::make_unique<geometry::TriangleMesh>(objects::MakeObject("mug"));
    model_ = std::make_unique<sim::SimModel>(hand_, *mug_);
    PlannerConfig c;
    tree_ = std::make_unique<superquadric::DecompositionTree>(superquadric::DecomposeMesh(*mug_, c.decomposition));
  }
  static void TearDownTestSuite() {
    model_.reset();
    tree_.reset();
    mug_.reset();
    hand_.reset();
  }
  static PlannerConfig Config() {
    PlannerConfig c;
    c.mode = Mode::kFull;
    c.threads = 2;
    c.compute_volume = false;
    return c;
  }
  // Config() with the scene's obstacles, culling and in the simulation.
  static PlannerConfig ConfigWith(const environment::Scene& scene, double clearance = 0.0, int refine = 0) {
    PlannerConfig c = Config();
    c.refine.top = refine;
    UseEnvironment(c, environment::MakeScene(scene, 0.005), Eigen::Isometry3d::Identity(), clearance, hand_,
                   SimulationRegion(*hand_, *tree_, c));
    return c;
  }
  static environment::Scene Bin() {
    // Walls 0.6 of the mug's height, 15 cm from it on each side: the Barrett's open hand
    // is about 25 cm across, and with the walls closer the fingers of every grasp from
    // above stop on a wall's top or on the floor before they close on the mug.
    const Eigen::AlignedBox3d box = mug_->Bounds();
    environment::Scene scene;
    environment::Bin b;
    b.centre = box.center().head<2>();
    b.size_x = box.sizes().x() + 0.30;
    b.size_y = box.sizes().y() + 0.30;
    b.floor_z = box.min().z();
    b.wall_height = 0.6 * box.sizes().z();
    scene.bin = b;
    return scene;
  }

  // Whether a point filling one of the hand's shapes, with these joint values at X_OH,
  // lies in an occupied voxel.
  static bool PoseMeetsOccupied(const octomap::OcTree& tree, const Eigen::Isometry3d& X_OH,
                                const std::vector<double>& joints) {
    std::vector<Eigen::Isometry3d> X_HL;
    hand_->ForwardKinematics(joints, X_HL);
    for (std::size_t l = 0; l < hand_->links().size(); ++l) {
      for (const hand::Shape& shape : hand_->links()[l].shapes) {
        const Eigen::Isometry3d X_OG = X_OH * X_HL[l] * shape.X_LG;
        constexpr int n = 6;
        for (int i = 0; i <= n; ++i)
          for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k) {
              // Points strictly inside the shape (99% of it): a touch is not a hit.
              const Eigen::Vector3d u = 0.99 * Eigen::Vector3d(2.0 * i / n - 1, 2.0 * j / n - 1, 2.0 * k / n - 1);
              Eigen::Vector3d p_G;
              if (shape.type == hand::ShapeType::kBox) {
                p_G = u.cwiseProduct(0.5 * shape.size);
              } else if (shape.type == hand::ShapeType::kCylinder) {
                if (u.head<2>().norm() > 0.99) continue;
                p_G = Eigen::Vector3d(u.x() * shape.radius, u.y() * shape.radius, u.z() * 0.5 * shape.length);
              } else {
                if (u.norm() > 0.99) continue;
                p_G = u * shape.radius;
              }
              const Eigen::Vector3d p = X_OG * p_G;
              const octomap::OcTreeNode* node = tree.search(p.x(), p.y(), p.z());
              if (node != nullptr && tree.isNodeOccupied(node)) return true;
            }
      }
    }
    return false;
  }
  // The candidate's open hand at its start pose or moved along the approach up to the
  // standoff, in 2 mm steps.
  static bool HandMeetsOccupied(const octomap::OcTree& tree, const Candidate& c) {
    const std::vector<double> joints = hand_->MakeState(c.spread).joint_values;
    const double travel = (c.X_OH.translation() - c.p_OA).norm();
    const int steps = static_cast<int>(std::ceil(travel / 0.002));
    for (int step = 0; step <= steps; ++step) {
      Eigen::Isometry3d X_OH = c.X_OH;
      X_OH.translation() += c.approach_O * (travel * step / std::max(1, steps));
      if (PoseMeetsOccupied(tree, X_OH, joints)) return true;
    }
    return false;
  }

  static std::shared_ptr<const hand::HandModel> hand_;
  static std::unique_ptr<geometry::TriangleMesh> mug_;
  static std::unique_ptr<sim::SimModel> model_;
  static std::unique_ptr<superquadric::DecompositionTree> tree_;
};

std::shared_ptr<const hand::HandModel> PlanningWithObstacles::hand_;
std::unique_ptr<geometry::TriangleMesh> PlanningWithObstacles::mug_;
std::unique_ptr<sim::SimModel> PlanningWithObstacles::model_;
std::unique_ptr<superquadric::DecompositionTree> PlanningWithObstacles::tree_;

TEST_F(PlanningWithObstacles, OnATableNoGraspComesFromBelowOrMeetsTheTable) {
  environment::Scene scene;
  scene.table = environment::TableUnder(*mug_);
  const PlannerConfig config = ConfigWith(scene);
  const environment::Culler& culler = *config.culler;
  const PlanResult r = Plan(*model_, *tree_, config);
  const PlanStats& s = r.stats;
  EXPECT_GT(s.start_blocked, 0u);
  EXPECT_GT(s.approach_blocked, 0u);
  EXPECT_EQ(s.generated, s.simulated + s.start_blocked + s.approach_blocked);
  ASSERT_FALSE(r.grasps.empty());
  const double top_z = mug_->Bounds().min().z();
  for (const Grasp& g : r.grasps) {
    // Not from below: the hand starts above the table, moving no further down than it.
    EXPECT_GT(g.candidate.X_OH.translation().z(), top_z) << "grasp " << g.rank;
    EXPECT_FALSE(HandMeetsOccupied(culler.occupied(), g.candidate)) << "grasp " << g.rank;
  }
  EXPECT_EQ(s.simulated, s.start_in_collision + s.missed + s.final_blocked + s.not_force_closure +
                             s.quality_failed + s.force_closure);
  // The simulated hand stops at the table: no evaluation ends in it (so none is
  // final_blocked), and the fingers of some stopped on it.
  EXPECT_EQ(s.final_blocked, 0u);
  std::size_t stopped_on_table = 0;
  for (const Evaluation& e : r.evaluations) {
    EXPECT_FALSE(HandMeetsOccupied(culler.occupied(), e.candidate));
    EXPECT_FALSE(PoseMeetsOccupied(culler.occupied(), e.result.X_OH, e.result.joint_values)) << e.candidate.id.ToString();
    for (const sim::FingerOutcome& f : e.result.fingers) stopped_on_table += f.touched_obstacle ? 1 : 0;
    for (const sim::Contact& c : e.result.contacts) EXPECT_GE(c.p_OC.z(), top_z - 1e-9);  // on the mug
  }
  EXPECT_GT(stopped_on_table, 0u);
  // The independent checks are not blind: without the obstacles many hands meet the
  // table on their way in, and the same candidates simulated without them close fingers
  // into it.
  const PlanResult all = Plan(*model_, *tree_, Config());
  std::size_t meeting = 0;
  for (const Evaluation& e : all.evaluations) meeting += HandMeetsOccupied(culler.occupied(), e.candidate) ? 1 : 0;
  EXPECT_GT(meeting, all.evaluations.size() / 2);
  EXPECT_LE(meeting, s.start_blocked + s.approach_blocked);  // the culler's boxes hold the shapes
  std::size_t into_table = 0;
  for (const Evaluation& e : all.evaluations) {
    if (CullCandidate(culler, e.candidate) != environment::Blocked::kNone) continue;
    into_table += PoseMeetsOccupied(culler.occupied(), e.result.X_OH, e.result.joint_values) ? 1 : 0;
  }
  EXPECT_GT(into_table, 0u);
}

TEST_F(PlanningWithObstacles, InABinOnlyGraspsFromAboveAndTheBestIsPlanningThenDiscarding) {
  const PlannerConfig config = ConfigWith(Bin());
  const environment::Culler& culler = *config.culler;
  const PlanResult culled = Plan(*model_, *tree_, config);
  EXPECT_GT(culled.stats.start_blocked + culled.stats.approach_blocked, culled.stats.simulated);
  ASSERT_FALSE(culled.grasps.empty());
  const double wall_top = mug_->Bounds().min().z() + 0.6 * mug_->Bounds().sizes().z();
  for (const Grasp& g : culled.grasps) {
    EXPECT_LT(g.candidate.approach_O.z(), 0.0) << "grasp " << g.rank << " does not approach from above";
    EXPECT_GT(g.candidate.X_OH.translation().z(), wall_top) << "grasp " << g.rank;
    EXPECT_FALSE(HandMeetsOccupied(culler.occupied(), g.candidate)) << "grasp " << g.rank;
    EXPECT_FALSE(PoseMeetsOccupied(culler.occupied(), g.result.X_OH, g.result.joint_values)) << "grasp " << g.rank;
  }
  // Without culling (the simulation still sees the walls), then discarding what the
  // culler would have culled: the same grasps.
  PlannerConfig unculled = config;
  unculled.culler = nullptr;
  const PlanResult all = Plan(*model_, *tree_, unculled);
  std::vector<Evaluation> kept;
  std::size_t sim_blocked = 0;
  for (const Evaluation& e : all.evaluations) {
    if (CullCandidate(culler, e.candidate) != environment::Blocked::kNone) {
      // The simulation alone also keeps such a hand out of the walls: it refuses to
      // start in one, or stops at it.
      if (e.result.status != sim::EvalStatus::kStartInCollision) {
        EXPECT_FALSE(PoseMeetsOccupied(culler.occupied(), e.result.X_OH, e.result.joint_values))
            << e.candidate.id.ToString();
      }
      sim_blocked += e.result.start_blocked || e.result.approach_stopped ? 1 : 0;
      continue;
    }
    kept.push_back(e);
  }
  EXPECT_GT(sim_blocked, 0u);
  EXPECT_EQ(kept.size(), culled.stats.simulated);
  const PlanResult discarded = RankAndCluster(kept, culled.stats, config);
  ASSERT_EQ(discarded.grasps.size(), culled.grasps.size());
  for (std::size_t i = 0; i < culled.grasps.size(); ++i) {
    EXPECT_EQ(discarded.grasps[i].id, culled.grasps[i].id) << i;
    EXPECT_EQ(discarded.grasps[i].epsilon, culled.grasps[i].epsilon) << i;
  }
}

// Refinement moves starts off their candidates': the obstacles' region holds them (with a
// large clearance nothing else leaves room for a start backed off), and a refined start
// is culled as the rounds' are.
TEST_F(PlanningWithObstacles, RefinementStaysInTheObstaclesRegionAndIsCulled) {
  // A box 0.45 m to the side: in the region, beyond every hand.
  environment::Scene scene;
  environment::PlacedMesh box{"box", objects::MakeBox(0.2, 0.2, 0.2, 1), Eigen::Isometry3d::Identity()};
  box.X_WM.translation() = Eigen::Vector3d(0.55, 0.0, 0.05);
  scene.clutter.push_back(box);
  const PlannerConfig config = ConfigWith(scene, 0.04, 5);
  const PlanResult r = Plan(*model_, *tree_, config);
  EXPECT_GT(r.stats.refinement_simulations, 0u);
  EXPECT_GT(r.stats.refined_improved, 0u);
  for (const Grasp& g : r.grasps) {
    if (!g.candidate.refined) continue;
    EXPECT_EQ(CullCandidate(*config.culler, g.candidate), environment::Blocked::kNone) << g.id.ToString();
  }
  // Every start refinement can reach (each variable at its bound) is covered; the region
  // taken without room for refinement leaves some out.
  PlannerConfig tight = ConfigWith(scene, 0.04, 0);
  std::vector<int> nodes(tree_->nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i] = static_cast<int>(i);
  const double b = config.refine.bound;
  const double extreme[kRefineVariables] = {b, b, b, 0, 0, 0, 0};
  const double radius = hand_->reach() + hand_->settings().max_travel;
  std::size_t outside_tight = 0;
  // So is every one a sim worker's RefineRegion of the task's candidate holds, tilted too.
  const double tilted[kRefineVariables] = {b, -b, b, b, b, -b, b};
  for (const Candidate& c : NodeCandidates(*tree_, nodes, hand_->settings(), config.candidates)) {
    const Candidate moved = RefinedCandidate(c, extreme, config.refine, *hand_);
    EXPECT_TRUE(config.simulation.obstacles->Covers(moved.X_OH.translation(), radius)) << c.id.ToString();
    outside_tight += tight.simulation.obstacles->Covers(moved.X_OH.translation(), radius) ? 0 : 1;
    const Eigen::AlignedBox3d region = RefineRegion(*hand_, c, config);
    for (const double* x : {extreme, tilted}) {
      const Eigen::AlignedBox3d reach =
          ReachRegion(*hand_, RefinedCandidate(c, x, config.refine, *hand_).X_OH.translation(), config);
      EXPECT_TRUE(region.contains(reach)) << c.id.ToString();
    }
  }
  EXPECT_GT(outside_tight, 0u);
}

TEST_F(PlanningWithObstacles, ObstaclesFarAwayChangeNothing) {
  // A table 2 m below the mug, a box 2 m to its side, and one 0.45 m off (within the
  // region the simulation takes its obstacles from, but beyond any hand's reach).
  environment::Scene scene;
  environment::Table t;
  t.top_z = -2.0;
  scene.table = t;
  environment::PlacedMesh box{"box", objects::MakeBox(0.2, 0.2, 0.2, 1), Eigen::Isometry3d::Identity()};
  box.X_WM.translation() = Eigen::Vector3d(2.0, 0.0, 0.0);
  scene.clutter.push_back(box);
  box.X_WM.translation() = Eigen::Vector3d(0.55, 0.0, 0.05);
  scene.clutter.push_back(box);
  const PlannerConfig config = ConfigWith(scene);
  ASSERT_GT(config.simulation.obstacles->size(), 0u);  // the near box is in the simulation's obstacles
  const PlanResult with = Plan(*model_, *tree_, config);
  const PlanResult without = Plan(*model_, *tree_, Config());
  EXPECT_EQ(with.stats.start_blocked + with.stats.approach_blocked, 0u);
  ASSERT_EQ(with.evaluations.size(), without.evaluations.size());
  for (std::size_t i = 0; i < with.evaluations.size(); ++i) {
    EXPECT_EQ(with.evaluations[i].result.X_OH.matrix(), without.evaluations[i].result.X_OH.matrix()) << i;
    EXPECT_EQ(with.evaluations[i].result.joint_values, without.evaluations[i].result.joint_values) << i;
  }
  ASSERT_EQ(with.grasps.size(), without.grasps.size());
  for (std::size_t i = 0; i < with.grasps.size(); ++i) {
    EXPECT_EQ(with.grasps[i].id, without.grasps[i].id);
    EXPECT_EQ(with.grasps[i].epsilon, without.grasps[i].epsilon);
  }
}

}  // namespace
}  // namespace dtgrasp::planner
