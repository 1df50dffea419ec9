#include "planner/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "fixture/fixture.h"
#include "fixture/planned_scene.h"
#include "objects/procedural.h"
#include "planner/scale.h"

namespace dtgrasp::planner {
namespace {

using fixture::Barrett;
using fixture::WithUpperLevelsMovedOff;
using Scene = fixture::PlannedScene;

const Scene& GetScene(const std::string& name) { return fixture::GetPlannedScene(name); }

// Defaults with two threads (the tests' limit) and no volumes (seconds each, qhull).
PlannerConfig TestConfig(Mode mode = Mode::kGreedy, int level = 0) {
  PlannerConfig c;
  c.mode = mode;
  c.level = level;
  c.threads = 2;
  c.compute_volume = false;
  return c;
}

std::set<int> NodesSimulated(const PlanResult& r) {
  std::set<int> nodes;
  for (const Evaluation& e : r.evaluations) nodes.insert(e.candidate.id.node);
  return nodes;
}

void ExpectStatsConsistent(const PlanResult& r, double threshold) {
  const PlanStats& s = r.stats;
  std::size_t generated = 0, simulated = 0;
  for (const LevelStats& l : s.levels) {
    generated += l.generated;
    simulated += l.simulated;
    EXPECT_EQ(l.simulated, l.start_in_collision + l.missed + l.quality_failed + l.not_force_closure + l.force_closure);
    EXPECT_LE(l.stable, l.force_closure);
  }
  EXPECT_EQ(s.generated, generated);
  EXPECT_EQ(s.simulated, simulated);
  EXPECT_EQ(s.simulated, r.evaluations.size());
  EXPECT_EQ(s.force_closure, r.ranking.size());
  std::size_t stable = 0;
  for (const Evaluation& e : r.evaluations) stable += e.force_closure() && e.epsilon() >= threshold;
  EXPECT_EQ(s.stable, stable);
  EXPECT_LE(s.distinct_stable, s.distinct);
  EXPECT_LE(s.distinct, s.force_closure);
  // The ranking: force-closure grasps by ε descending, ties by id.
  for (std::size_t k = 1; k < r.ranking.size(); ++k) {
    const Evaluation& a = r.evaluations[r.ranking[k - 1]];
    const Evaluation& b = r.evaluations[r.ranking[k]];
    EXPECT_TRUE(a.epsilon() > b.epsilon() || (a.epsilon() == b.epsilon() && a.candidate.id < b.candidate.id));
  }
  if (!r.ranking.empty()) {
    EXPECT_EQ(r.evaluations[r.ranking.front()].epsilon(), s.best_epsilon);
  }
}

// --- modes -------------------------------------------------------------------------------

TEST(PlannerTest, GreedyStopsAtLevelOneWhenTheRootSuffices) {
  const Scene& scene = GetScene("sphere");
  const PlanResult r = Plan(*scene.model, scene.tree, TestConfig(Mode::kGreedy));
  ASSERT_EQ(r.stats.levels.size(), 1u);
  EXPECT_EQ(r.stats.levels[0].level, 1);
  EXPECT_EQ(r.stats.levels[0].nodes, std::vector<int>{0});
  EXPECT_TRUE(r.stats.greedy_stopped);
  EXPECT_GE(r.stats.best_epsilon, 0.1);
  EXPECT_EQ(NodesSimulated(r), std::set<int>{0});
  ExpectStatsConsistent(r, 0.1);
}

TEST(PlannerTest, GreedyGoesOnWhileNoLevelReachesTheThreshold) {
  const Scene& scene = GetScene("l_bracket");
  PlannerConfig c = TestConfig(Mode::kGreedy);
  c.threshold = 5.0;  // unreachable: ε <= 1
  const PlanResult r = Plan(*scene.model, scene.tree, c);
  EXPECT_EQ(r.stats.levels.size(), 6u);
  EXPECT_FALSE(r.stats.greedy_stopped);
  EXPECT_EQ(r.stats.stable, 0u);
  EXPECT_EQ(NodesSimulated(r).size(), 11u);
}

TEST(PlannerTest, FullSimulatesCandidatesFromAllNodes) {
  const Scene& scene = GetScene("mug");
  const PlanResult r = Plan(*scene.model, scene.tree, TestConfig(Mode::kFull));
  ASSERT_EQ(r.stats.levels.size(), 6u);
  for (int level = 1; level <= 6; ++level) {
    EXPECT_EQ(r.stats.levels[level - 1].level, level);
    EXPECT_EQ(r.stats.levels[level - 1].nodes, scene.tree.NodesOfLevel(level));
  }
  std::set<int> all;
  for (int n = 0; n < 11; ++n) all.insert(n);
  EXPECT_EQ(NodesSimulated(r), all);
  EXPECT_FALSE(r.stats.greedy_stopped);
  // Planning order: level by level, then candidate id.
  for (std::size_t i = 1; i < r.evaluations.size(); ++i) {
    const Candidate& a = r.evaluations[i - 1].candidate;
    const Candidate& b = r.evaluations[i].candidate;
    EXPECT_TRUE(a.level < b.level || (a.level == b.level && a.id < b.id))
        << a.id.ToString() << " " << b.id.ToString();
  }
  for (const Evaluation& e : r.evaluations)
    EXPECT_EQ(e.candidate.level, scene.tree.nodes[e.candidate.id.node].level);
  ExpectStatsConsistent(r, 0.1);
}

TEST(PlannerTest, LevelKPlansOnlyThatLevelsDecomposition) {
  const Scene& scene = GetScene("mug");
  for (int k : {1, 3, 6}) {
    SCOPED_TRACE("level " + std::to_string(k));
    const PlanResult r = Plan(*scene.model, scene.tree, TestConfig(Mode::kLevel, k));
    ASSERT_EQ(r.stats.levels.size(), 1u);
    EXPECT_EQ(r.stats.levels[0].level, k);
    const std::vector<int> parts = scene.tree.PartsAtLevel(k);
    EXPECT_EQ(r.stats.levels[0].nodes, parts);
    EXPECT_EQ(NodesSimulated(r), std::set<int>(parts.begin(), parts.end()));
    ExpectStatsConsistent(r, 0.1);
  }
}

// Evaluations by candidate id.
std::map<CandidateId, const Evaluation*> ById(const PlanResult& r) {
  std::map<CandidateId, const Evaluation*> by_id;
  for (const Evaluation& e : r.evaluations) by_id.emplace(e.candidate.id, &e);
  return by_id;
}

// The distance from p to the ray from a along u (unit), computed here on its own.
double RayDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& u) {
  const double t = std::max(0.0, (p - a).dot(u));
  return (p - (a + t * u)).norm();
}

// The ids of the n candidates of `evaluations` (planning order) whose approach rays pass
// nearest the tree's cloud's centroid, ties by planning order.
std::set<CandidateId> NearestCentroid(const std::vector<Evaluation>& evaluations,
                                      const superquadric::DecompositionTree& tree, std::size_t n) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : tree.points) centroid += p / static_cast<double>(tree.points.size());
  std::vector<std::pair<double, std::size_t>> by_distance;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const Candidate& c = evaluations[i].candidate;
    by_distance.push_back({RayDistance(centroid, c.p_OA, c.approach_O), i});
  }
  std::sort(by_distance.begin(), by_distance.end());
  std::set<CandidateId> ids;
  for (std::size_t k = 0; k < n; ++k) ids.insert(evaluations[by_distance[k].second].candidate.id);
  return ids;
}

// Outside greedy the budget takes the most promising candidates of the whole tree (their
// approach rays nearest the centroid), not the first in planning order, and simulates
// them round by round, in id order, exactly as without the budget.
TEST(PlannerTest, ABudgetTakesTheMostPromisingCandidatesOfTheWholeTree) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kFull);
  const PlanResult full = Plan(*scene.model, scene.tree, c);
  constexpr std::size_t kBudget = 60;
  ASSERT_GT(full.stats.levels.front().simulated, kBudget);  // the first in order would all be the root's
  c.max_simulations = kBudget;
  const PlanResult cut = Plan(*scene.model, scene.tree, c);
  EXPECT_EQ(cut.stats.simulated, kBudget);
  EXPECT_TRUE(cut.stats.budget_reached);
  ASSERT_EQ(cut.evaluations.size(), kBudget);
  // (Each approach point's 2-3 orientations share a ray, so distances tie exactly, and
  // both here and in the planner ties go by planning order; around the 60th the nearest
  // distinct distances are 0.08 mm apart, far more than rounding.)
  std::set<CandidateId> ids;
  for (const Evaluation& e : cut.evaluations) ids.insert(e.candidate.id);
  EXPECT_EQ(ids, NearestCentroid(full.evaluations, scene.tree, kBudget));
  const std::map<CandidateId, const Evaluation*> by_id = ById(full);
  std::set<int> levels;
  for (std::size_t i = 0; i < cut.evaluations.size(); ++i) {
    const Evaluation& e = cut.evaluations[i];
    levels.insert(e.candidate.level);
    if (i > 0) {
      EXPECT_LT(cut.evaluations[i - 1].candidate.id, e.candidate.id) << "not in planning order";
    }
    EXPECT_EQ(e.epsilon(), by_id.at(e.candidate.id)->epsilon());
    EXPECT_EQ(e.result.X_OH.matrix(), by_id.at(e.candidate.id)->result.X_OH.matrix());
  }
  EXPECT_GT(levels.size(), 1u) << "the budget took only the root's candidates";
  EXPECT_LT(cut.stats.levels.front().simulated, cut.stats.levels.front().generated);
  ExpectStatsConsistent(cut, 0.1);
}

// In greedy mode the budget takes a round's most promising candidates, from what is left.
TEST(PlannerTest, UnderABudgetGreedyTakesTheRoundsMostPromisingCandidates) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kGreedy);
  const PlanResult free = Plan(*scene.model, scene.tree, c);
  ASSERT_EQ(free.stats.levels.size(), 1u);
  const std::size_t budget = free.stats.simulated / 3;
  c.max_simulations = budget;
  const PlanResult cut = Plan(*scene.model, scene.tree, c);
  EXPECT_EQ(cut.stats.simulated, budget);
  EXPECT_TRUE(cut.stats.budget_reached);
  EXPECT_FALSE(cut.stats.greedy_stopped);
  std::set<CandidateId> ids;
  for (std::size_t i = 0; i < cut.evaluations.size(); ++i) {
    ids.insert(cut.evaluations[i].candidate.id);
    if (i > 0) {
      EXPECT_LT(cut.evaluations[i - 1].candidate.id, cut.evaluations[i].candidate.id);
    }
  }
  EXPECT_EQ(ids, NearestCentroid(free.evaluations, scene.tree, budget));
  ExpectStatsConsistent(cut, 0.1);
}

TEST(PlannerTest, ABudgetEndingWhereGreedyStopsAnywayIsNotReportedAsReached) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kGreedy);
  const PlanResult free = Plan(*scene.model, scene.tree, c);
  ASSERT_TRUE(free.stats.greedy_stopped);
  ASSERT_EQ(free.stats.levels.size(), 1u);
  c.max_simulations = free.stats.simulated;  // exactly the first round
  const PlanResult exact = Plan(*scene.model, scene.tree, c);
  EXPECT_TRUE(exact.stats.greedy_stopped);
  EXPECT_FALSE(exact.stats.budget_reached);
  EXPECT_EQ(exact.stats.simulated, free.stats.simulated);
  // In full mode the same budget does cut the plan: it takes the most promising
  // candidates of every level, so some of the root's make way for deeper levels'.
  c.mode = Mode::kFull;
  const PlanResult full_cut = Plan(*scene.model, scene.tree, c);
  EXPECT_TRUE(full_cut.stats.budget_reached);
  EXPECT_FALSE(full_cut.stats.greedy_stopped);
  EXPECT_EQ(full_cut.stats.simulated, free.stats.simulated);
  ASSERT_FALSE(full_cut.stats.levels.empty());
  EXPECT_LT(full_cut.stats.levels.front().simulated, full_cut.stats.levels.front().generated);
  EXPECT_TRUE(std::any_of(full_cut.stats.levels.begin() + 1, full_cut.stats.levels.end(),
                          [](const LevelStats& l) { return l.simulated > 0; }));
}

// --- the greedy descent (fixture/planned_scene.h says why the upper levels are moved off) ---

TEST(PlannerTest, GreedyDescendsLevelByLevelToTheFirstLevelThatReachesTheThreshold) {
  const Scene& scene = GetScene("cylinder");
  constexpr int kStop = 3;  // levels 1 and 2 moved off: greedy must plan 1, 2, 3 and stop
  const superquadric::DecompositionTree tree = WithUpperLevelsMovedOff(scene.tree, kStop);
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  ASSERT_EQ(c.threshold, 0.1);  // the paper's
  const PlanResult r = Plan(*scene.model, tree, c);
  ExpectStatsConsistent(r, c.threshold);

  ASSERT_EQ(r.stats.levels.size(), static_cast<std::size_t>(kStop)) << "greedy planned the wrong number of levels";
  for (int level = 1; level <= kStop; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const LevelStats& l = r.stats.levels[static_cast<std::size_t>(level - 1)];
    EXPECT_EQ(l.level, level);
    EXPECT_EQ(l.nodes, tree.NodesOfLevel(level));
    EXPECT_GT(l.simulated, 0u);
    if (level < kStop) {
      // The moved fits: every candidate simulated, none touches, so nothing is stable.
      EXPECT_EQ(l.simulated, l.generated);
      EXPECT_EQ(l.missed, l.simulated);
      EXPECT_EQ(l.stable, 0u);
      EXPECT_LT(l.best_epsilon, c.threshold);
    } else {
      EXPECT_GE(l.best_epsilon, c.threshold);
      EXPECT_GT(l.stable, 0u);
    }
  }
  EXPECT_TRUE(r.stats.greedy_stopped);
  EXPECT_FALSE(r.stats.budget_reached);
  EXPECT_GE(r.stats.best_epsilon, c.threshold);

  // Nothing below the stopping level was simulated.
  std::set<int> planned;
  for (int level = 1; level <= kStop; ++level)
    for (int n : tree.NodesOfLevel(level)) planned.insert(n);
  EXPECT_EQ(NodesSimulated(r), planned);
  for (const Evaluation& e : r.evaluations) EXPECT_LE(e.candidate.level, kStop) << e.candidate.id.ToString();

  // The stable grasps, and so the best reported ones, come from the nodes of that level.
  const std::vector<int> stop_nodes = tree.NodesOfLevel(kStop);
  for (const Evaluation& e : r.evaluations) {
    if (e.epsilon() < c.threshold) continue;
    EXPECT_EQ(e.candidate.level, kStop) << e.candidate.id.ToString();
    EXPECT_NE(std::find(stop_nodes.begin(), stop_nodes.end(), e.candidate.id.node), stop_nodes.end())
        << e.candidate.id.ToString();
  }
  ASSERT_FALSE(r.grasps.empty());
  EXPECT_GE(r.grasps.front().epsilon, c.threshold);
  for (const Grasp& g : r.grasps) {
    if (!g.stable) continue;
    EXPECT_EQ(g.level, kStop) << g.id.ToString();
    EXPECT_EQ(g.level, tree.nodes[static_cast<std::size_t>(g.node)].level);
  }
}

// The descent on objects as they come (issue 8's natural objects), with the Franka Hand:
// L brackets 90–100 mm wide, wider than the jaws' 80 mm stroke, with 14 mm arms. Across
// the width nothing can be held; an arm can, by its 14 mm edge, from the side. The root's
// superquadric is one block around the whole L, and its approach points lie on the
// block's faces 25.4 mm apart: those that face an arm's edge sit off the arm's
// mid-plane, so a jaw lands on the edge or the grasp is lopsided (root's best ε 0.000–
// 0.010 on these nine). Level 2's superquadrics are the two arms, and their points face
// the edges themselves (best ε 0.18–0.21). Measured over 81 brackets (arms 130–150 ×
// 85–95 mm, 13–15 mm thick, 90–100 mm wide; bench/planner/descent_bench.cpp): the root's
// best ε is below 0.1 on all 81 (0.000–0.056); level 2 reaches 0.1 on all 81 (0.138–
// 0.229). The root's best is the best of some 150 candidates, and with earlier contact
// models it came within reach of 0.1 on a fifth of them, so the test asks it of the
// family, not of one bracket: greedy plans level by level at the paper's threshold, stops at the first
// level reaching it, never needs more than level 2, and descends past the root on most
// of the nine.
TEST(PlannerTest, GreedyDescendsOnWideLBracketsWhereTheRootsCandidatesFail) {
  static const auto franka =
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("franka")));
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  ASSERT_EQ(c.threshold, 0.1);  // the paper's
  int descended = 0, variants = 0;
  for (const double arm_x : {0.13, 0.14, 0.15}) {
    for (const double width : {0.09, 0.095, 0.10}) {
      SCOPED_TRACE("arm_x " + std::to_string(arm_x) + ", width " + std::to_string(width));
      ++variants;
      const geometry::TriangleMesh mesh = objects::MakeLBracket(arm_x, 0.09, 0.014, width);
      const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(mesh, c.decomposition);
      const sim::SimModel model(franka, mesh);
      const PlanResult r = Plan(model, tree, c);
      ExpectStatsConsistent(r, c.threshold);
      const std::vector<LevelStats>& levels = r.stats.levels;
      ASSERT_FALSE(levels.empty());
      // Level by level from the root; every level before the last below the threshold,
      // the last one reaching it.
      for (std::size_t k = 0; k < levels.size(); ++k) {
        EXPECT_EQ(levels[k].level, static_cast<int>(k) + 1);
        EXPECT_EQ(levels[k].nodes, tree.NodesOfLevel(levels[k].level));
        if (k + 1 < levels.size()) {
          EXPECT_LT(levels[k].best_epsilon, c.threshold) << "level " << levels[k].level;
          EXPECT_EQ(levels[k].stable, 0u) << "level " << levels[k].level;
        }
      }
      EXPECT_GE(levels.back().best_epsilon, c.threshold);
      EXPECT_TRUE(r.stats.greedy_stopped);
      EXPECT_LE(levels.size(), 2u) << "level 2's arms reach ε 0.1 on every bracket measured";
      for (const Evaluation& e : r.evaluations) {
        EXPECT_LE(e.candidate.level, static_cast<int>(levels.size())) << e.candidate.id.ToString();
      }
      ASSERT_FALSE(r.grasps.empty());
      EXPECT_GE(r.grasps.front().epsilon, c.threshold);
      if (levels.size() > 1) {
        ++descended;
        // Found by the descent: every stable grasp comes from a node new at the last level.
        for (const Grasp& g : r.grasps) {
          if (g.stable) {
            EXPECT_EQ(g.level, static_cast<int>(levels.size())) << g.id.ToString();
          }
        }
      }
      std::printf("[ L bracket %.2f x 0.09 x 0.014, %.3f wide ] franka greedy: levels %zu, root best eps %.3f, "
                  "best eps %.3f (level %d)\n",
                  arm_x, width, levels.size(), levels.front().best_epsilon, r.stats.best_epsilon,
                  r.grasps.front().level);
    }
  }
  // Measured: 9 of 9 (the 81: 81). "Most" leaves room for a millimetre's luck at the root.
  EXPECT_GT(2 * descended, variants) << "greedy went past the root on " << descended << " of " << variants;
}

TEST(PlannerTest, GreedyStopsWhereRunningThatLevelAloneFirstReachesTheThreshold) {
  // level=K plans the K-part decomposition (PartsAtLevel(K)): the nodes new at K and the
  // older ones not yet split. Those older ones were planned in greedy's earlier rounds, so
  // a level alone below the stop reaches no more than greedy did there (below the
  // threshold), and the stopping level alone reaches at least what greedy's last round did.
  const Scene& scene = GetScene("cylinder");
  constexpr int kStop = 2;
  const superquadric::DecompositionTree tree = WithUpperLevelsMovedOff(scene.tree, kStop);
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  const PlanResult greedy = Plan(*scene.model, tree, c);
  ASSERT_EQ(greedy.stats.levels.size(), static_cast<std::size_t>(kStop));
  ASSERT_TRUE(greedy.stats.greedy_stopped);
  const std::map<CandidateId, const Evaluation*> greedy_by_id = ById(greedy);
  for (int k = 1; k <= kStop; ++k) {
    SCOPED_TRACE("level=" + std::to_string(k));
    const PlanResult alone = Plan(*scene.model, tree, TestConfig(Mode::kLevel, k));
    ASSERT_EQ(alone.stats.levels.size(), 1u);
    if (k < kStop) {
      EXPECT_LT(alone.stats.best_epsilon, c.threshold);
      EXPECT_EQ(alone.stats.stable, 0u);
    } else {
      EXPECT_GE(alone.stats.best_epsilon, c.threshold);
      EXPECT_GE(alone.stats.best_epsilon, greedy.stats.levels.back().best_epsilon);
    }
    // A candidate simulated in both plans gives the same result: the levels differ only
    // in which nodes they plan.
    std::size_t shared = 0;
    for (const Evaluation& e : alone.evaluations) {
      const auto it = greedy_by_id.find(e.candidate.id);
      if (it == greedy_by_id.end()) continue;
      ++shared;
      EXPECT_EQ(e.result.status, it->second->result.status) << e.candidate.id.ToString();
      EXPECT_EQ(e.epsilon(), it->second->epsilon()) << e.candidate.id.ToString();
    }
    // The new nodes of level k are in its decomposition, so their candidates are shared.
    std::size_t new_at_k = 0;
    for (const Evaluation& e : greedy.evaluations) new_at_k += e.candidate.level == k;
    EXPECT_GE(shared, new_at_k);
  }
}

// A 14 m box (centimetres read as metres) made a million candidates at level 1, all
// simulated, for nothing. The cap refuses such a round before any simulation.
TEST(PlannerTest, ARoundOverTheCandidateCapIsRefusedBeforeSimulating) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kLevel, 2);
  const std::vector<int> parts = scene.tree.PartsAtLevel(2);
  const std::size_t count =
      NodeCandidates(scene.tree, parts, scene.model->hand().settings(), c.candidates).size();
  ASSERT_GT(count, 10u);
  c.max_simulations = 1;  // the cap is on candidates, not on simulations
  c.max_candidates = count;
  const PlanResult at_cap = Plan(*scene.model, scene.tree, c);
  EXPECT_EQ(at_cap.stats.generated, count);
  EXPECT_EQ(at_cap.stats.simulated, 1u);
  c.max_candidates = count - 1;
  int simulated = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(Plan(*scene.model, scene.tree, c,
                                     [&](const PlanProgress& p) { simulated += static_cast<int>(p.done); }),
                                CandidateLimitError,
                                "level 2 (nodes " + std::to_string(std::min(parts[0], parts[1])) + " " +
                                    std::to_string(std::max(parts[0], parts[1])) + ") has " +
                                    std::to_string(count) + " candidates, more than the cap of " +
                                    std::to_string(count - 1) + " (PlannerConfig.max_candidates)");
  EXPECT_EQ(simulated, 0);
  c.max_candidates = 0;  // no cap
  EXPECT_EQ(Plan(*scene.model, scene.tree, c).stats.generated, count);
  // The default cap is far above what a hand-sized object makes.
  EXPECT_GT(PlannerConfig{}.max_candidates, 10 * count);
}

// Outside greedy every round runs, so a later round over the cap is refused before the
// first is simulated (it used to simulate level 1, then fail at level 2 with nothing to
// show); under a budget too, which may take candidates of any round. Greedy meets the
// cap only in a round it comes to.
TEST(PlannerTest, FullRefusesALaterRoundOverTheCapBeforeSimulatingAny) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kFull);
  std::vector<std::size_t> count(static_cast<std::size_t>(scene.tree.levels()) + 1, 0);
  for (int level = 1; level <= scene.tree.levels(); ++level) {
    count[static_cast<std::size_t>(level)] =
        NodeCandidates(scene.tree, scene.tree.NodesOfLevel(level), scene.model->hand().settings(), c.candidates).size();
  }
  const auto largest = std::max_element(count.begin() + 2, count.end());
  ASSERT_GT(*largest, count[1]);  // some later round has more candidates than the root's
  c.max_candidates = *largest - 1;
  int simulated = 0;
  EXPECT_THROW(Plan(*scene.model, scene.tree, c, [&](const PlanProgress& p) { simulated += static_cast<int>(p.done); }),
               CandidateLimitError);
  EXPECT_EQ(simulated, 0);
  c.max_simulations = count[1];
  EXPECT_THROW(Plan(*scene.model, scene.tree, c), CandidateLimitError);
  c.mode = Mode::kGreedy;  // the mug's root reaches the threshold: the big round never comes
  const PlanResult greedy = Plan(*scene.model, scene.tree, c);
  EXPECT_TRUE(greedy.stats.greedy_stopped);
  EXPECT_EQ(greedy.stats.levels.size(), 1u);
}

TEST(PlannerTest, ObjectsFarOutsideTheHandsScaleAreRecognised) {
  const hand::HandModel& hand = *Barrett();
  const double span = hand::HandSpan(hand);
  const auto box = [](double size) {
    return Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5 * size, size, 0.2 * size));
  };
  const ObjectScale mug = CompareScale(GetScene("mug").model->mesh().Bounds(), hand);
  EXPECT_FALSE(mug.far_outside);
  EXPECT_TRUE(mug.message.empty());
  EXPECT_EQ(mug.hand_span, span);
  EXPECT_FALSE(CompareScale(box(0.99 * kMaxObjectToHand * span), hand).far_outside);
  EXPECT_FALSE(CompareScale(box(1.01 * kMinObjectToHand * span), hand).far_outside);
  const ObjectScale large = CompareScale(box(14.0), hand);
  EXPECT_TRUE(large.far_outside);
  EXPECT_EQ(large.object_size, 14.0);
  EXPECT_NE(large.message.find("the object is 14 m across, "), std::string::npos) << large.message;
  EXPECT_NE(large.message.find("times the span of the barrett_bh8 hand"), std::string::npos) << large.message;
  EXPECT_NE(large.message.find("(over 10 times)"), std::string::npos) << large.message;
  const ObjectScale small = CompareScale(box(0.5 * kMinObjectToHand * span), hand);
  EXPECT_TRUE(small.far_outside);
  EXPECT_NE(small.message.find("1/200 of the span"), std::string::npos) << small.message;
  EXPECT_NE(small.message.find("(under 1/100)"), std::string::npos) << small.message;
}

// --- ranking and the reported grasps -----------------------------------------------------

TEST(PlannerTest, ReportedGraspsAreDistinctLeadersAndReevaluateTheSame) {
  const Scene& scene = GetScene("box");
  PlannerConfig c = TestConfig(Mode::kFull);
  c.top = 5;
  c.compute_volume = true;
  const PlanResult r = Plan(*scene.model, scene.tree, c);
  ASSERT_EQ(r.grasps.size(), 5u);
  std::size_t clustered = 0;
  sim::SimData data(*scene.model);
  for (std::size_t k = 0; k < r.grasps.size(); ++k) {
    const Grasp& g = r.grasps[k];
    SCOPED_TRACE("grasp " + std::to_string(k) + " " + g.id.ToString());
    EXPECT_EQ(g.rank, static_cast<int>(k));
    EXPECT_EQ(g.node, g.id.node);
    EXPECT_EQ(g.level, scene.tree.nodes[g.node].level);
    EXPECT_EQ(g.stable, g.epsilon >= c.threshold);
    EXPECT_EQ(g.epsilon, g.result.epsilon);
    EXPECT_TRUE(g.result.force_closure);
    EXPECT_FALSE(g.result.contacts.empty());
    ASSERT_TRUE(g.volume.has_value());
    EXPECT_GT(*g.volume, 0.0);
    EXPECT_EQ(g.result.volume, g.volume);
    if (k > 0) {
      EXPECT_LE(g.epsilon, r.grasps[k - 1].epsilon);
    }
    for (std::size_t j = 0; j < k; ++j) {
      EXPECT_FALSE(SameGrasp({g.result.X_OH, g.result.joint_values},
                             {r.grasps[j].result.X_OH, r.grasps[j].result.joint_values}, c.distinct));
    }
    clustered += g.cluster_size;
    // The request alone reproduces the grasp (what `dtgrasp evaluate` does).
    const sim::EvalResult again = sim::Evaluate(*scene.model, data, g.request);
    EXPECT_EQ(again.epsilon, g.epsilon);
    EXPECT_EQ(again.X_OH.matrix(), g.result.X_OH.matrix());
    EXPECT_EQ(again.joint_values, g.result.joint_values);
    EXPECT_EQ(g.request.X_OH.matrix(), g.candidate.X_OH.matrix());
  }
  EXPECT_EQ(r.grasps.front().epsilon, r.stats.best_epsilon);
  EXPECT_LE(clustered, r.stats.force_closure);
  ExpectStatsConsistent(r, c.threshold);
}

using fixture::ExpectSamePlan;

TEST(PlannerTest, ResultIsTheSameWithOneAndTwoThreadsAndAcrossRuns) {
  const Scene& scene = GetScene("mug");
  PlannerConfig c = TestConfig(Mode::kFull);
  c.compute_volume = true;
  c.top = 3;
  c.threads = 1;
  const PlanResult one = Plan(*scene.model, scene.tree, c);
  c.threads = 2;
  const PlanResult two = Plan(*scene.model, scene.tree, c);
  const PlanResult again = Plan(*scene.model, scene.tree, c);
  EXPECT_EQ(one.stats.threads, 1);
  EXPECT_EQ(two.stats.threads, 2);
  ASSERT_FALSE(one.grasps.empty());
  {
    SCOPED_TRACE("1 vs 2 threads");
    ExpectSamePlan(one, two);
  }
  {
    SCOPED_TRACE("two runs");
    ExpectSamePlan(two, again);
  }
}

// --- the stages ---------------------------------------------------------------------------

// The stages as the distributed pipeline runs them: rounds from Planning (outside greedy
// mode all taken before the first is completed), each round's candidates simulated in a
// shuffled order on a SimData of its own (another worker), the results put back in
// candidate order, the totals summed from the rounds' counters (what the ranker
// receives), then RankAndCluster and AddVolumes.
PlanResult PlanByStages(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                        const PlannerConfig& config, std::uint32_t seed) {
  Planning planning(tree, config, model.hand().settings());
  sim::SimData data(model);
  std::mt19937 rng(seed);
  std::deque<Round> taken;
  for (;;) {
    if (taken.empty() || planning.takes_ahead()) {
      if (std::optional<Round> round = planning.NextRound()) {
        taken.push_back(std::move(*round));
        continue;
      }
    }
    if (taken.empty()) break;
    EXPECT_EQ(planning.rounds_in_progress(), static_cast<int>(taken.size()));
    Round round = std::move(taken.front());
    taken.pop_front();
    std::vector<std::size_t> order(round.candidates.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<sim::EvalResult> results(order.size());
    for (std::size_t i : order) results[i] = EvaluateCandidate(model, data, round.candidates[i], config);
    planning.CompleteRound(std::move(round), std::move(results), 0.0);
  }
  EXPECT_TRUE(planning.done());
  PlanStats stats = SumRounds(planning.stats().levels);
  stats.greedy_stopped = planning.stats().greedy_stopped;
  stats.budget_reached = planning.stats().budget_reached;
  PlanResult out = RankAndCluster(planning.TakeEvaluations(), std::move(stats), config);
  if (config.compute_volume) AddVolumes(model, out, 1);
  return out;
}

TEST(PlanningTest, StagesRunInAnyOrderGiveExactlyPlansResult) {
  struct Case {
    std::string object;
    Mode mode;
    int level;
    std::size_t budget;
    int stop_level;  // 0: the object's own tree; else its upper levels moved off (greedy descends)
  };
  for (const Case& k : {Case{"mug", Mode::kFull, 0, 0, 0}, Case{"cylinder", Mode::kGreedy, 0, 0, 3},
                        Case{"l_bracket", Mode::kLevel, 4, 0, 0}, Case{"mug", Mode::kFull, 0, 300, 0},
                        Case{"sphere", Mode::kFull, 0, 20, 0}, Case{"cylinder", Mode::kGreedy, 0, 150, 3}}) {
    SCOPED_TRACE(k.object + " " + ModeString(k.mode, k.level) + " budget " + std::to_string(k.budget));
    const Scene& scene = GetScene(k.object);
    const superquadric::DecompositionTree tree =
        k.stop_level > 0 ? WithUpperLevelsMovedOff(scene.tree, k.stop_level) : scene.tree;
    PlannerConfig c = TestConfig(k.mode, k.level);
    c.max_simulations = k.budget;
    c.top = 5;
    c.compute_volume = true;
    const PlanResult plan = Plan(*scene.model, tree, c);
    const PlanResult staged = PlanByStages(*scene.model, tree, c, 7);
    ExpectSamePlan(plan, staged);
    EXPECT_EQ(plan.stats.greedy_stopped, staged.stats.greedy_stopped);
    EXPECT_EQ(plan.stats.budget_reached, staged.stats.budget_reached);
    EXPECT_EQ(plan.stats.simulated, staged.stats.simulated);
    EXPECT_EQ(plan.stats.force_closure, staged.stats.force_closure);
    EXPECT_EQ(plan.stats.best_epsilon, staged.stats.best_epsilon);
    if (k.stop_level > 0 && k.budget == 0) {
      EXPECT_EQ(plan.stats.levels.size(), static_cast<std::size_t>(k.stop_level));  // the descent ran
    }
    if (k.budget > 0) {
      EXPECT_EQ(plan.stats.simulated, std::min(k.budget, plan.stats.generated));
    }
  }
}

TEST(PlanningTest, GreedyRoundsComeOneAtATimeAndMustBeCompletedAsGiven) {
  const Scene& scene = GetScene("sphere");
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  Planning planning(scene.tree, c, scene.model->hand().settings());
  EXPECT_EQ(planning.planned_rounds(), scene.tree.levels());
  std::optional<Round> first = planning.NextRound();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->index, 0);
  EXPECT_EQ(first->level.level, 1);
  EXPECT_EQ(first->level.generated, first->candidates.size());
  // A result count that differs from the round's candidates is refused.
  Round copy = *first;
  DTGRASP_EXPECT_THROWS_MESSAGE(planning.CompleteRound(std::move(copy), {}, 0.0), std::invalid_argument,
                                "0 results for " + std::to_string(first->candidates.size()) + " candidates");
  // So is a round that is not the one in progress.
  Round other = *first;
  other.index = 1;
  DTGRASP_EXPECT_THROWS_MESSAGE(
      planning.CompleteRound(std::move(other), std::vector<sim::EvalResult>(first->candidates.size()), 0.0),
      std::invalid_argument, "round 2 is not the earliest round in progress");
  EXPECT_FALSE(planning.takes_ahead());
  EXPECT_EQ(planning.rounds_in_progress(), 1);
  // Results of "missed" (default EvalResult) for every candidate: nothing stable, so the
  // next round follows; its candidates are on the level-2 nodes.
  const std::size_t count = first->candidates.size();
  planning.CompleteRound(std::move(*first), std::vector<sim::EvalResult>(count), 1.5);
  EXPECT_FALSE(planning.done());
  EXPECT_EQ(planning.stats().simulated, count);
  EXPECT_EQ(planning.stats().missed, count);
  EXPECT_EQ(planning.stats().levels.front().seconds, 1.5);
  EXPECT_EQ(planning.evaluations().size(), count);
  const std::optional<Round> second = planning.NextRound();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->index, 1);
  EXPECT_EQ(second->level.nodes, scene.tree.NodesOfLevel(2));
  for (const Candidate& cand : second->candidates) EXPECT_EQ(cand.level, 2);
}

TEST(PlanningTest, OutsideGreedyRoundsAreTakenAheadAndCompletedInPlanningOrder) {
  const Scene& scene = GetScene("sphere");
  PlannerConfig c = TestConfig(Mode::kFull);
  const std::size_t level_1 =
      Planning(scene.tree, c, scene.model->hand().settings()).NextRound()->candidates.size();
  const std::size_t budget = level_1 + 3;  // less than the plan's candidates
  c.max_simulations = budget;
  Planning planning(scene.tree, c, scene.model->hand().settings());
  EXPECT_TRUE(planning.takes_ahead());
  // Every round can be taken while the first is still in progress.
  std::vector<Round> rounds;
  std::size_t taken = 0;
  while (std::optional<Round> r = planning.NextRound()) {
    EXPECT_EQ(r->index, static_cast<int>(rounds.size()));
    taken += r->candidates.size();
    rounds.push_back(std::move(*r));
  }
  EXPECT_EQ(static_cast<int>(rounds.size()), planning.planned_rounds());
  ASSERT_FALSE(rounds.empty());
  EXPECT_LT(rounds.front().candidates.size(), level_1);  // the budget took some of deeper rounds
  EXPECT_EQ(taken, budget);
  EXPECT_TRUE(planning.stats().budget_reached);
  EXPECT_EQ(planning.rounds_in_progress(), static_cast<int>(rounds.size()));
  EXPECT_FALSE(planning.done());
  // A later round cannot complete before the first.
  DTGRASP_EXPECT_THROWS_MESSAGE(
      planning.CompleteRound(rounds[1], std::vector<sim::EvalResult>(rounds[1].candidates.size()), 0.0),
      std::invalid_argument, "round 2 is not the earliest round in progress");
  for (std::size_t i = 0; i < rounds.size(); ++i) {
    EXPECT_FALSE(planning.done());
    const std::size_t n = rounds[i].candidates.size();
    planning.CompleteRound(std::move(rounds[i]), std::vector<sim::EvalResult>(n), 1.0);
    EXPECT_EQ(planning.rounds_in_progress(), static_cast<int>(rounds.size() - i - 1));
  }
  EXPECT_TRUE(planning.done());
  EXPECT_EQ(planning.stats().simulated, budget);
  EXPECT_EQ(planning.stats().levels.size(), rounds.size());
  EXPECT_TRUE(planning.stats().budget_reached);
  EXPECT_FALSE(planning.NextRound());
}

TEST(PlanningTest, SumRoundsAddsEveryCounterOfTheRounds) {
  LevelStats a, b;
  a.generated = 10, a.simulated = 9, a.start_in_collision = 1, a.missed = 2, a.not_force_closure = 3;
  a.quality_failed = 1, a.force_closure = 2, a.stable = 1, a.quality_fallbacks = 1, a.flat_nodes = 1;
  a.best_epsilon = 0.2;
  b.generated = 5, b.simulated = 5, b.missed = 1, b.force_closure = 4, b.stable = 3, b.best_epsilon = 0.3;
  const PlanStats s = SumRounds({a, b});
  EXPECT_EQ(s.levels.size(), 2u);
  EXPECT_EQ(s.generated, 15u);
  EXPECT_EQ(s.simulated, 14u);
  EXPECT_EQ(s.start_in_collision, 1u);
  EXPECT_EQ(s.missed, 3u);
  EXPECT_EQ(s.not_force_closure, 3u);
  EXPECT_EQ(s.quality_failed, 1u);
  EXPECT_EQ(s.force_closure, 6u);
  EXPECT_EQ(s.stable, 4u);
  EXPECT_EQ(s.quality_fallbacks, 1u);
  EXPECT_EQ(s.flat_nodes, 1u);
  EXPECT_EQ(s.best_epsilon, 0.3);
  EXPECT_FALSE(s.greedy_stopped);
  EXPECT_FALSE(s.budget_reached);
}

TEST(PlannerTest, ProgressReportsEveryRoundAndSimulation) {
  const Scene& scene = GetScene("l_bracket");
  std::vector<PlanProgress> calls;
  const PlanResult r = Plan(*scene.model, scene.tree, TestConfig(Mode::kFull),
                            [&](const PlanProgress& p) { calls.push_back(p); });
  ASSERT_EQ(calls.size(), r.stats.levels.size() + r.stats.simulated);
  std::size_t simulated = 0;
  double best = 0.0;
  for (const PlanProgress& p : calls) {
    EXPECT_EQ(p.rounds, 6);
    const LevelStats& l = r.stats.levels[static_cast<std::size_t>(p.round - 1)];
    EXPECT_EQ(p.level, l.level);
    EXPECT_EQ(p.total, l.simulated);
    EXPECT_LE(p.done, p.total);
    EXPECT_GE(p.simulated, simulated);
    EXPECT_GE(p.best_epsilon, best);
    simulated = p.simulated;
    best = p.best_epsilon;
  }
  EXPECT_EQ(calls.back().done, calls.back().total);
  EXPECT_EQ(calls.back().simulated, r.stats.simulated);
  EXPECT_EQ(calls.back().best_epsilon, r.stats.best_epsilon);
}

TEST(PlannerTest, AnExceptionInTheCallbackStopsThePlan) {
  const Scene& scene = GetScene("l_bracket");
  for (int threads : {1, 2}) {
    PlannerConfig c = TestConfig(Mode::kFull);
    c.threads = threads;
    int calls = 0;
    DTGRASP_EXPECT_THROWS_MESSAGE(Plan(*scene.model, scene.tree, c,
                                       [&](const PlanProgress&) {
                                         if (++calls == 20) throw std::runtime_error("stop here");
                                       }),
                                  std::runtime_error, "stop here");
  }
}

// --- bad input -----------------------------------------------------------------------------

TEST(PlannerTest, BadConfigIsAClearError) {
  const Scene& scene = GetScene("sphere");
  PlannerConfig c = TestConfig();
  c.decomposition.leaves = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "leaves");
  c = TestConfig();
  c.threshold = -0.1;
  DTGRASP_EXPECT_THROWS_MESSAGE(Plan(*scene.model, scene.tree, c), std::invalid_argument,
                                "PlannerConfig.threshold");
  c = TestConfig(Mode::kLevel, 0);
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "PlannerConfig.level");
  c = TestConfig(Mode::kLevel, 7);
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "PlannerConfig.level");
  c = TestConfig();
  c.top = -1;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "PlannerConfig.top");
  c = TestConfig();
  c.threads = -2;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "PlannerConfig.threads");
  c.threads = kMaxThreads + 1;  // 400 threads used to abort the process (std::terminate)
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument,
                                "PlannerConfig.threads = " + std::to_string(kMaxThreads + 1) +
                                    " is out of range [0, " + std::to_string(kMaxThreads) + "]");
  c.threads = kMaxThreads;
  EXPECT_NO_THROW(c.Validate());
  c = TestConfig();
  c.candidates.spacing = -1.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.spacing");
  c = TestConfig();
  c.distinct.position_tolerance = std::nan("");
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "DistinctConfig.position_tolerance");
  c = TestConfig();
  c.simulation.mu = -1.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "PlannerConfig.simulation.mu");
  // A tree of another size than the config says.
  c = TestConfig();
  c.decomposition.leaves = 4;
  DTGRASP_EXPECT_THROWS_MESSAGE(Plan(*scene.model, scene.tree, c), std::invalid_argument, "6 leaves");
}

TEST(PlannerTest, TallyKeepsNumericalTroubleApartFromTheOutcomes) {
  auto grasped = [](quality::QualityStatus q, double epsilon, bool fell_back) {
    Evaluation e;
    e.result.status = sim::EvalStatus::kGrasped;
    e.result.quality_computed = true;
    e.result.quality_status = q;
    e.result.force_closure = q == quality::QualityStatus::kForceClosure;
    e.result.epsilon = epsilon;
    e.result.quality_fell_back = fell_back;
    return e;
  };
  LevelStats s;
  Tally(grasped(quality::QualityStatus::kPrecisionError, 0.0, true), 0.1, s);
  Tally(grasped(quality::QualityStatus::kNotForceClosure, 0.0, false), 0.1, s);
  Tally(grasped(quality::QualityStatus::kForceClosure, 0.25, true), 0.1, s);
  Tally(grasped(quality::QualityStatus::kForceClosure, 0.05, false), 0.1, s);
  Evaluation missed;
  missed.result.status = sim::EvalStatus::kMissed;
  Tally(missed, 0.1, s);
  EXPECT_EQ(s.simulated, 5u);
  EXPECT_EQ(s.quality_failed, 1u);  // a precision error is not "not force closure"
  EXPECT_EQ(s.not_force_closure, 1u);
  EXPECT_EQ(s.force_closure, 2u);
  EXPECT_EQ(s.stable, 1u);
  EXPECT_EQ(s.missed, 1u);
  EXPECT_EQ(s.quality_fallbacks, 2u);  // on top of the outcome they had
  EXPECT_EQ(s.best_epsilon, 0.25);
}

TEST(PlannerTest, FlatNodesAreCountedPerLevel) {
  // An open book of two sheets without thickness, 10 x 5 cm each: the root spans both,
  // the leaves each lie in one sheet, so a thin box stands in for their superquadrics
  // (the decomposition test checks which nodes are flat), and the plan says so.
  geometry::TriangleMesh book;
  book.vertices = {{0.004, 0, 0}, {0.104, 0, 0}, {0.004, 0.05, 0}, {0.104, 0.05, 0},
                   {0, 0, 0.004}, {0, 0, 0.104}, {0, 0.05, 0.004}, {0, 0.05, 0.104}};
  book.triangles = {{0, 1, 2}, {1, 3, 2}, {4, 6, 5}, {5, 6, 7}};
  PlannerConfig config = TestConfig(Mode::kLevel, 6);
  const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(book, config.decomposition);
  ASSERT_NE(tree.root().fit_status, superquadric::FitStatus::kFlat);
  std::size_t flat_leaves = 0;
  for (int node : tree.PartsAtLevel(6)) flat_leaves += tree.nodes[static_cast<std::size_t>(node)].fit_status == superquadric::FitStatus::kFlat;
  ASSERT_GT(flat_leaves, 0u);
  const sim::SimModel model(Barrett(), book);
  const PlanResult r = Plan(model, tree, config);
  ASSERT_EQ(r.stats.levels.size(), 1u);
  EXPECT_EQ(r.stats.levels[0].flat_nodes, flat_leaves);
  EXPECT_EQ(r.stats.flat_nodes, flat_leaves);
  config.level = 1;
  EXPECT_EQ(Plan(model, tree, config).stats.flat_nodes, 0u);
}

TEST(PlannerTest, ModeStrings) {
  EXPECT_EQ(ParseMode("greedy"), std::make_pair(Mode::kGreedy, 0));
  EXPECT_EQ(ParseMode("full"), std::make_pair(Mode::kFull, 0));
  EXPECT_EQ(ParseMode("level=3"), std::make_pair(Mode::kLevel, 3));
  EXPECT_EQ(ModeString(Mode::kLevel, 3), "level=3");
  EXPECT_EQ(ModeString(Mode::kGreedy, 0), "greedy");
  for (const char* bad : {"", "level=", "level=0", "level=-1", "level=2x", "Greedy", "levels=2"}) {
    DTGRASP_EXPECT_THROWS_MESSAGE(ParseMode(bad), std::invalid_argument, "greedy, full, level=K");
  }
}

// --- the product's promise ------------------------------------------------------------------

class ProceduralObjectTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ProceduralObjectTest, GreedyFindsAStableDistinctGrasp) {
  const Scene& scene = GetScene(GetParam());
  const PlannerConfig c = TestConfig(Mode::kGreedy);  // n = 6, 25.4 mm, 80 mm, ε >= 0.1
  const PlanResult r = Plan(*scene.model, scene.tree, c);
  ASSERT_FALSE(r.grasps.empty());
  EXPECT_GE(r.grasps.front().epsilon, 0.1);
  EXPECT_GE(r.stats.distinct_stable, 1u);
  ExpectStatsConsistent(r, c.threshold);
  std::printf(
      "[ %-9s ] greedy: levels %zu, simulated %zu (collision %zu, missed %zu, not fc %zu), stable %zu, "
      "distinct stable %zu, best eps %.3f (node %d, level %d); decompose %.2f s, plan %.2f s\n",
      GetParam().c_str(), r.stats.levels.size(), r.stats.simulated, r.stats.start_in_collision,
      r.stats.missed, r.stats.not_force_closure, r.stats.stable, r.stats.distinct_stable,
      r.stats.best_epsilon, r.grasps.front().node, r.grasps.front().level, scene.decompose_seconds,
      r.stats.seconds);
}

TEST_P(ProceduralObjectTest, FullFindsSeveralStableDistinctGrasps) {
  const Scene& scene = GetScene(GetParam());
  const PlannerConfig c = TestConfig(Mode::kFull);
  const PlanResult r = Plan(*scene.model, scene.tree, c);
  ExpectStatsConsistent(r, c.threshold);
  // The paper shows the three best distinguishable grasps of each object.
  ASSERT_GE(r.grasps.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_GE(r.grasps[k].epsilon, 0.1) << "distinct grasp " << k;
  std::printf(
      "[ %-9s ] full: simulated %zu (collision %zu, missed %zu, not fc %zu), stable %zu, distinct stable "
      "%zu, "
      "best eps %.3f (node %d, level %d), 3rd %.3f, 10th %.3f; plan %.2f s\n",
      GetParam().c_str(), r.stats.simulated, r.stats.start_in_collision, r.stats.missed,
      r.stats.not_force_closure, r.stats.stable, r.stats.distinct_stable, r.stats.best_epsilon,
      r.grasps.front().node, r.grasps.front().level, r.grasps[2].epsilon,
      r.grasps.size() >= 10 ? r.grasps[9].epsilon : 0.0, r.stats.seconds);
}

INSTANTIATE_TEST_SUITE_P(Objects, ProceduralObjectTest,
                         ::testing::Values("glass", "bottle", "flask", "hourglass", "mug", "box", "sphere",
                                           "cylinder", "dumbbell", "l_bracket"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });


// The Franka Hand (parallel jaws, hands/franka) on the same trees: greedy planning finds
// force-closure grasps on every procedural object, and stable ones (ε >= 0.1) on all but
// the sphere, which is 80 mm across, the jaws' whole stroke (BallsAsWideAsTheStroke...
// below says why).
class GripperPlanTest : public ::testing::TestWithParam<std::string> {};

const std::shared_ptr<const hand::HandModel>& Franka() {
  static const auto franka =
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("franka")));
  return franka;
}

bool TouchesLink(const sim::EvalResult& result, const std::string& link) {
  return std::any_of(result.contacts.begin(), result.contacts.end(),
                     [&](const sim::Contact& c) { return c.link_name == link; });
}

// Why the 80 mm sphere has no stable Franka grasp: the open jaws are 80 mm apart, so they
// come within the contact threshold of the ball at its equator, and the approach stops
// at that first contact, before the hand's body reaches the ball; they cannot close
// further: two jaws alone, whose small patches resist twisting about the line between
// them little. A ball narrower than the stroke lets the body reach it, the jaws close on
// its equator, and the grasp is stable.
TEST(GripperPlanTest, BallsAsWideAsTheStrokeAreHeldByTheJawsAloneNarrowerOnesAlsoByThePalm) {
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  {
    const Scene& scene = GetScene("sphere");
    const sim::SimModel model(Franka(), scene.model->mesh());
    ASSERT_NEAR(model.mesh().Bounds().sizes().maxCoeff(), 0.08, 1e-3);
    const PlanResult r = Plan(model, scene.tree, c);
    ASSERT_FALSE(r.grasps.empty());
    EXPECT_LT(r.stats.best_epsilon, 0.1);
    for (const Grasp& g : r.grasps) {
      SCOPED_TRACE("rank " + std::to_string(g.rank));
      EXPECT_FALSE(TouchesLink(g.result, "hand")) << "the body reached the ball";
      // (The ball's facets let a jaw close a fraction of a millimetre.)
      for (double q : g.result.joint_values) EXPECT_GT(q, 0.04 - 0.0005) << "a jaw closed";
    }
  }
  for (const double radius : {0.03, 0.035}) {
    SCOPED_TRACE("ball of radius " + std::to_string(radius));
    const geometry::TriangleMesh ball = objects::MakeGeodesicSphere(radius, 44);
    const sim::SimModel model(Franka(), ball);
    const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(model.mesh(), c.decomposition);
    const PlanResult r = Plan(model, tree, c);
    ASSERT_FALSE(r.grasps.empty());
    EXPECT_GE(r.grasps.front().epsilon, 0.1);
    EXPECT_TRUE(TouchesLink(r.grasps.front().result, "hand"));
    for (double q : r.grasps.front().result.joint_values) EXPECT_LT(q, 0.04 - 0.002);
  }
}

TEST_P(GripperPlanTest, GreedyFindsForceClosureAndStableGrasps) {
  const Scene& scene = GetScene(GetParam());
  const sim::SimModel model(Franka(), scene.model->mesh());
  const PlannerConfig c = TestConfig(Mode::kGreedy);
  const PlanResult r = Plan(model, scene.tree, c);
  ASSERT_FALSE(r.grasps.empty());
  ExpectStatsConsistent(r, c.threshold);
  EXPECT_GT(r.stats.force_closure, 0u);
  if (GetParam() != "sphere") {
    EXPECT_GE(r.stats.distinct_stable, 1u);
    EXPECT_GE(r.grasps.front().epsilon, 0.1);
  }
  // Every reported grasp has a jaw on the object: both jaws, or one jaw pressing the
  // object against the hand's body (the L bracket's arm, its inside corner on the body:
  // the other jaw closes on nothing and stops at its limit).
  std::size_t both = 0;
  for (const Grasp& g : r.grasps) {
    const bool left = g.result.fingers[0].stop == sim::FingerStop::kContact;
    const bool right = g.result.fingers[1].stop == sim::FingerStop::kContact;
    EXPECT_TRUE(left || right) << g.rank;
    both += left && right;
  }
  std::printf("[ %-9s ] franka greedy: simulated %zu, force closure %zu, distinct stable %zu, best eps %.3f, "
              "both jaws on %zu of %zu reported\n",
              GetParam().c_str(), r.stats.simulated, r.stats.force_closure, r.stats.distinct_stable,
              r.stats.best_epsilon, both, r.grasps.size());
}

INSTANTIATE_TEST_SUITE_P(Objects, GripperPlanTest,
                         ::testing::Values("glass", "bottle", "flask", "hourglass", "mug", "box", "sphere",
                                           "cylinder", "superquadric", "dumbbell", "l_bracket"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace dtgrasp::planner
