// Local refinement (planner/refine.h, PlannerConfig::refine): never worse than where it
// started, within its budget exactly, the same on 1 and 2 threads and run after run, and
// a refined grasp re-evaluates bit for bit from its own request.

#include "planner/refine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "fixture/eval_result.h"
#include "fixture/fixture.h"
#include "fixture/planned_scene.h"
#include "planner/planner.h"

namespace dtgrasp::planner {
namespace {

PlannerConfig Config(int refine, std::size_t budget = 0, int threads = 2) {
  PlannerConfig c;
  c.mode = Mode::kFull;
  c.compute_volume = false;
  c.threads = threads;
  c.max_simulations = budget;
  c.refine.top = refine;
  c.refine.per_grasp = 15;
  return c;
}

TEST(RefinedCandidate, ZeroIsTheCandidateAndOtherwiseARigidTurnThatAimsAtA) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene("box");
  const hand::HandModel& hand = scene.model->hand();
  const std::vector<Candidate> cs = NodeCandidates(scene.tree, {0}, hand.settings(), {});
  ASSERT_FALSE(cs.empty());
  const Candidate& from = cs.front();
  RefineConfig rc;
  const double zero[kRefineVariables] = {0, 0, 0, 0, 0, 0, 0};
  const Candidate same = RefinedCandidate(from, zero, rc, hand);
  EXPECT_EQ(same.X_OH.matrix(), from.X_OH.matrix());
  EXPECT_EQ(same.spread, from.spread);
  EXPECT_TRUE(same.refined);
  EXPECT_EQ(same.id, from.id);
  // Roll and tilt only: the hand still aims at A, from the same distance.
  const double turn[kRefineVariables] = {0, 0, 0, 1.5, -0.7, 2.0, 0};
  const Candidate turned = RefinedCandidate(from, turn, rc, hand);
  const Eigen::Matrix3d R = turned.X_OH.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d a = R * hand.settings().approach_axis_H;
  EXPECT_LT((a - turned.approach_O).norm(), 1e-12);
  EXPECT_LT((R * hand.settings().thumb_axis_H - turned.thumb_O).norm(), 1e-12);
  const Eigen::Vector3d to_A = from.p_OA - turned.X_OH.translation();
  EXPECT_NEAR(to_A.norm(), (from.p_OA - from.X_OH.translation()).norm(), 1e-12);
  EXPECT_LT((to_A.normalized() - a).norm(), 1e-9);
  EXPECT_GT((a - from.approach_O).norm(), 0.01);  // it did turn
  // The spread stays in the hand's range.
  const double wide[kRefineVariables] = {0, 0, 0, 0, 0, 0, 1e3};
  EXPECT_EQ(RefinedCandidate(from, wide, rc, hand).spread, hand.spread().upper);
}

TEST(RefineGrasp, NeverWorseAndWithinItsBudgetExactly) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene("mug");
  const PlannerConfig config = Config(0);
  const PlanResult plan = Plan(*scene.model, scene.tree, config);
  ASSERT_GE(plan.grasps.size(), 4u);
  sim::SimData data(*scene.model);
  for (std::size_t budget : {0u, 1u, 7u, 25u}) {
    for (std::size_t i = 0; i < 4; ++i) {
      const Grasp& g = plan.grasps[i];
      std::size_t calls = 0, force_closure = 0;
      const Refinement r = RefineGrasp(g.candidate, g.result, budget, config.refine, scene.model->hand(),
                                       [&](const Candidate& c) {
                                         ++calls;
                                         sim::EvalResult e = EvaluateCandidate(*scene.model, data, c, config);
                                         force_closure += e.status == sim::EvalStatus::kGrasped && e.force_closure;
                                         return e;
                                       });
      EXPECT_EQ(r.simulations, calls);
      // Found: every force-closure simulation, best first; the improvement is the first.
      EXPECT_EQ(r.found.size(), force_closure);
      for (std::size_t k = 1; k < r.found.size(); ++k) EXPECT_GE(r.found[k - 1].result.epsilon, r.found[k].result.epsilon);
      for (const SearchGrasp& f : r.found) EXPECT_TRUE(f.candidate.refined && f.result.force_closure);
      if (r.improved) {
        ASSERT_FALSE(r.found.empty());
        EXPECT_EQ(r.found[0].candidate.X_OH.matrix(), r.candidate.X_OH.matrix());
        testing::ExpectBitwiseEqual(r.found[0].result, r.result);
      }
      EXPECT_LE(r.simulations, budget);
      ASSERT_TRUE(r.result.force_closure);
      EXPECT_GE(r.result.epsilon, g.epsilon) << "budget " << budget << ", grasp " << i;
      EXPECT_EQ(r.improved, r.result.epsilon > g.epsilon);
      if (budget == 0) {
        EXPECT_EQ(r.simulations, 0u);
      }
      if (r.improved) {
        // What it found is what that candidate simulates to.
        testing::ExpectBitwiseEqual(EvaluateCandidate(*scene.model, data, r.candidate, config), r.result);
      }
    }
  }
  // A grasp that is not force closure is not refined.
  Evaluation bad = plan.evaluations.front();
  bad.result.force_closure = false;
  const Refinement none = RefineGrasp(bad.candidate, bad.result, 10, config.refine, scene.model->hand(),
                                      [&](const Candidate&) -> sim::EvalResult {
                                        ADD_FAILURE() << "simulated";
                                        return {};
                                      });
  EXPECT_FALSE(none.improved);
  EXPECT_EQ(none.simulations, 0u);
}

TEST(PlanWithRefinement, BetterGraspsTheBudgetKeptAndTheSameOnOneAndTwoThreads) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene("mug");
  const PlanResult plain = Plan(*scene.model, scene.tree, Config(0));
  const PlanResult refined = Plan(*scene.model, scene.tree, Config(5));
  EXPECT_EQ(refined.stats.refined, 5u);
  EXPECT_GT(refined.stats.refined_improved, 0u);
  EXPECT_LE(refined.stats.refinement_simulations, 5u * 15u);
  EXPECT_EQ(refined.stats.simulated, plain.stats.simulated);  // no budget: the rounds are the same
  // Never worse, rank for rank, and refined grasps are marked and come from their origin.
  ASSERT_GE(refined.grasps.size(), plain.grasps.size());
  for (std::size_t i = 0; i < plain.grasps.size(); ++i) EXPECT_GE(refined.grasps[i].epsilon, plain.grasps[i].epsilon) << i;
  std::size_t marked = 0;
  for (const Grasp& g : refined.grasps) marked += g.candidate.refined ? 1 : 0;
  EXPECT_GT(marked, 0u);
  // Each re-evaluates bit for bit from its request.
  sim::SimData data(*scene.model);
  for (const Grasp& g : refined.grasps) {
    sim::EvalResult again = sim::Evaluate(*scene.model, data, g.request);
    testing::ExpectBitwiseEqual(again, g.result);
  }
  // Deterministic: again, and on one thread.
  for (int threads : {1, 2}) {
    const PlanResult again = Plan(*scene.model, scene.tree, Config(5, 0, threads));
    ASSERT_EQ(again.grasps.size(), refined.grasps.size());
    EXPECT_EQ(again.stats.refinement_simulations, refined.stats.refinement_simulations);
    for (std::size_t i = 0; i < again.grasps.size(); ++i) {
      EXPECT_EQ(again.grasps[i].id, refined.grasps[i].id) << i;
      EXPECT_EQ(again.grasps[i].candidate.refined, refined.grasps[i].candidate.refined) << i;
      EXPECT_EQ(again.grasps[i].epsilon, refined.grasps[i].epsilon) << i;
      EXPECT_EQ(again.grasps[i].candidate.X_OH.matrix(), refined.grasps[i].candidate.X_OH.matrix()) << i;
    }
  }
}

// A search's other grasps are grasps too: the task keeps the distinct ones, and the plan
// ranks them with the rest without making two distinct grasps one.
TEST(PlanWithRefinement, TheSearchesOtherDistinctGraspsAreRankedToo) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene("mug");
  PlannerConfig config = Config(3);
  config.top = 8;
  PlannerConfig rounds = config;
  rounds.refine.top = 0;
  const PlanResult plain = Plan(*scene.model, scene.tree, rounds);
  const std::vector<RefineTask> tasks = RefineTasks(plain, config);
  ASSERT_EQ(tasks.size(), 3u);
  sim::SimData data(*scene.model);
  std::vector<Refinement> refined;
  std::size_t found = 0;
  for (const RefineTask& t : tasks) {
    const Refinement& r = refined.emplace_back(RunRefineTask(*scene.model, data, t, config));
    const GraspPose start{t.start.X_OH, t.start.joint_values};
    EXPECT_LE(r.found.size(), 8u);  // config.top
    found += r.found.size();
    for (std::size_t k = 0; k < r.found.size(); ++k) {
      const SearchGrasp& f = r.found[k];
      const GraspPose pose{f.result.X_OH, f.result.joint_values};
      EXPECT_TRUE(f.result.epsilon > t.start.epsilon || !SameGrasp(pose, start, config.distinct)) << k;
      for (std::size_t j = 0; j < k; ++j) {
        EXPECT_FALSE(SameGrasp(pose, {r.found[j].result.X_OH, r.found[j].result.joint_values}, config.distinct));
        EXPECT_GE(r.found[j].result.epsilon, f.result.epsilon);
      }
      testing::ExpectBitwiseEqual(EvaluateCandidate(*scene.model, data, f.candidate, config), f.result);
    }
  }
  std::size_t improved = 0;
  for (const Refinement& r : refined) improved += r.improved ? 1 : 0;
  ASSERT_GT(found, improved) << "the searches found nothing but their improvements: nothing to test";
  PlanResult merged = plain;
  MergeRefinements(merged, tasks, refined, config);
  // No reported grasp is lost: each is reported still, or (a refined one's) its
  // improvement is, of the same candidate and better, or a full list outranks it; and the
  // list is no worse, rank for rank.
  ASSERT_GE(merged.grasps.size(), plain.grasps.size());
  for (std::size_t i = 0; i < plain.grasps.size(); ++i) {
    const Grasp& p = plain.grasps[i];
    bool kept = false;
    for (const Grasp& g : merged.grasps) {
      kept = kept || (g.candidate.refined == p.candidate.refined && g.candidate.id == p.candidate.id &&
                      g.result.X_OH.matrix() == p.result.X_OH.matrix());
      kept = kept || (i < tasks.size() && refined[i].improved && g.candidate.refined && g.candidate.id == p.candidate.id &&
                      g.epsilon > p.epsilon);
    }
    kept = kept || (merged.grasps.size() == static_cast<std::size_t>(config.top) && merged.grasps.back().epsilon >= p.epsilon);
    EXPECT_TRUE(kept) << "grasp " << i << " (" << p.candidate.id.ToString() << ") was lost";
    EXPECT_GE(merged.grasps[i].epsilon, p.epsilon) << i;
  }
  // More than the improvements came from refinement.
  std::size_t marked = 0;
  for (const Grasp& g : merged.grasps) marked += g.candidate.refined ? 1 : 0;
  EXPECT_GT(marked, merged.stats.refined_improved);
  // What Plan does.
  const PlanResult planned = Plan(*scene.model, scene.tree, config);
  ASSERT_EQ(planned.grasps.size(), merged.grasps.size());
  for (std::size_t i = 0; i < merged.grasps.size(); ++i) {
    EXPECT_EQ(planned.grasps[i].epsilon, merged.grasps[i].epsilon) << i;
  }
  // A refinement without them (an older sim worker's) adds its improvement alone.
  std::vector<Refinement> bare = refined;
  for (Refinement& r : bare) r.found.clear();
  PlanResult alone = plain;
  MergeRefinements(alone, tasks, bare, config);
  EXPECT_EQ(alone.evaluations.size(), plain.evaluations.size() + alone.stats.refined_improved);
  EXPECT_GT(alone.stats.refined_improved, 0u);
}

TEST(PlanWithRefinement, ATotalBudgetCountsTheRefinementToo) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene("mug");
  for (std::size_t budget : {40u, 100u, 300u}) {
    SCOPED_TRACE(budget);
    const PlannerConfig config = Config(5, budget);
    const PlanResult r = Plan(*scene.model, scene.tree, config);
    EXPECT_LE(r.stats.simulated + r.stats.refinement_simulations, budget);
    // The rounds leave refinement its share (at most 5 x 15).
    const auto share = static_cast<std::size_t>(std::floor(config.refine.budget_share * static_cast<double>(budget)));
    EXPECT_LE(r.stats.simulated, budget - std::min<std::size_t>(75, share));
    EXPECT_GT(r.stats.refinement_simulations, 0u);
  }
}

TEST(RefineConfig, OutOfRangeIsRefusedNamingTheField) {
  RefineConfig c;
  c.top = -1;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "RefineConfig.top = -1");
  c = {};
  c.budget_share = 1.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "RefineConfig.budget_share");
  DTGRASP_EXPECT_THROWS_MESSAGE(ParseRefineAlgorithm("newton"), std::invalid_argument, "newton");
  EXPECT_EQ(ParseRefineAlgorithm("bobyqa"), RefineAlgorithm::kBobyqa);
}

}  // namespace
}  // namespace dtgrasp::planner
