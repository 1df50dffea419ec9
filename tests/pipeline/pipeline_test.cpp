// The distributed pipeline's logic in one process, without DDS: a Coordinator (the
// candidates service), a Collector (the ranker) and simulated workers that evaluate
// batches, vanish, stall and come back, answer twice, or join late — on a simulated
// clock. The ranked grasps must be exactly planner::Plan's.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fixture/fixture.h"
#include "fixture/planned_scene.h"
#include "objects/procedural.h"
#include "pipeline/collector.h"
#include "pipeline/coordinator.h"
#include "planner/planner.h"

namespace dtgrasp::pipeline {
namespace {

using namespace std::chrono_literals;

using Scene = fixture::PlannedScene;
using fixture::WithUpperLevelsMovedOff;

const Scene& GetScene(const std::string& name) { return fixture::GetPlannedScene(name); }

planner::PlannerConfig Config(planner::Mode mode, std::size_t budget = 0, int refine = 0) {
  planner::PlannerConfig c;
  c.mode = mode;
  c.threads = 1;
  c.top = 5;
  c.max_simulations = budget;
  c.refine.top = refine;
  c.refine.per_grasp = 12;
  return c;
}

// The plans must be the same in everything (fixture::ExpectSamePlan), and so must the
// flags and totals the ranker sums from the candidates service's report.
void ExpectSameGrasps(const planner::PlanResult& a, const planner::PlanResult& b) {
  fixture::ExpectSamePlan(a, b);
  EXPECT_EQ(a.stats.generated, b.stats.generated);
  EXPECT_EQ(a.stats.simulated, b.stats.simulated);
  EXPECT_EQ(a.stats.force_closure, b.stats.force_closure);
  EXPECT_EQ(a.stats.stable, b.stats.stable);
  EXPECT_EQ(a.stats.best_epsilon, b.stats.best_epsilon);
  EXPECT_EQ(a.stats.greedy_stopped, b.stats.greedy_stopped);
  EXPECT_EQ(a.stats.budget_reached, b.stats.budget_reached);
  EXPECT_EQ(a.stats.refined, b.stats.refined);
  EXPECT_EQ(a.stats.refined_improved, b.stats.refined_improved);
  EXPECT_EQ(a.stats.refinement_simulations, b.stats.refinement_simulations);
  for (std::size_t i = 0; i < std::min(a.grasps.size(), b.grasps.size()); ++i) {
    EXPECT_EQ(a.grasps[i].candidate.refined, b.grasps[i].candidate.refined) << "grasp " << i;
  }
}

// What a worker sends back for a batch of the refinement round.
std::vector<RefineResult> Refine(const Scene& scene, const planner::PlannerConfig& config, sim::SimData& data,
                                 const WorkBatch& batch) {
  std::vector<RefineResult> results;
  for (const planner::RefineTask& t : batch.refinements) {
    results.push_back({t.grasp, planner::RunRefineTask(*scene.model, data, t, config)});
  }
  return results;
}

// What a worker sends back for a batch.
std::vector<planner::Evaluation> Simulate(const Scene& scene, const planner::PlannerConfig& config,
                                          sim::SimData& data, const WorkBatch& batch) {
  std::vector<planner::Evaluation> results;
  for (const planner::Candidate& c : batch.candidates) {
    results.push_back({c, planner::EvaluateCandidate(*scene.model, data, c, config)});
  }
  return results;
}

// A worker process: holds the batches sent to it and answers one per step.
struct Worker {
  std::string id;
  std::unique_ptr<sim::SimData> data;
  std::deque<WorkBatch> held;
  bool alive = true;
  int stalled_until = -1;  // step at which a stopped worker resumes
};

struct JobUnderTest {
  std::string id;
  const Scene* scene = nullptr;
  superquadric::DecompositionTree tree;
  planner::PlannerConfig config;
};

// What happens to the workers on the way.
struct Faults {
  int kill_at = -1;         // step at which worker w1 is killed (its batches are lost)
  int stall_at = -1;        // step at which w2 stops, for stall_steps steps
  int stall_steps = 0;
  int late_join_at = -1;    // step at which w3 starts
  double duplicate = 0.0;   // probability that a batch's results are delivered twice
  bool kill_on_refinement = false;  // the first worker handed a refinement dies holding it
};

struct Distributed {
  std::map<std::string, planner::PlanResult> plans;  // by job, as the ranker makes them
  std::size_t rejected = 0;    // results refused by the coordinator (late answers to finished rounds)
  std::size_t duplicates = 0;  // results it had already
  std::size_t workers_lost = 0;      // Expire's kWorkerLost events
  std::size_t deadlines_passed = 0;  // Expire's kDeadlinePassed events
  std::size_t refinements = 0;       // refinements the coordinator counted
  std::size_t refinements_lost = 0;  // refinement batches lost with a killed worker
};

// Runs the jobs through Coordinator, simulated workers and Collector; returns each job's
// plan as the ranker makes it (volumes added as the ranker does).
Distributed RunDistributed(const std::vector<JobUnderTest>& jobs, int workers,
                                                          const Faults& faults, std::uint32_t seed) {
  dispatch::DispatchConfig dc;
  dc.batch_size = 8;
  dc.deadline_base = 2s;
  dc.deadline_per_item = 100ms;
  dc.worker_timeout = 1s;
  Coordinator coordinator(dc);
  Collector collector;
  std::mt19937 rng(seed);
  dispatch::Time now{};
  std::map<std::string, const JobUnderTest*> by_id;
  for (const JobUnderTest& j : jobs) {
    by_id[j.id] = &j;
    collector.StartJob(j.id, j.config);
    coordinator.StartJob(j.id, j.tree, j.config, j.scene->model->hand().settings(), now);
    collector.OnReport(*coordinator.Report(j.id));
  }
  std::vector<Worker> pool;
  const auto add_worker = [&](const std::string& id) { pool.push_back(Worker{id, nullptr, {}, true, -1}); };
  for (int w = 1; w <= workers; ++w) add_worker("w" + std::to_string(w));

  Distributed distributed;
  std::map<std::string, planner::PlanResult>& out = distributed.plans;
  bool kill_on_refinement = faults.kill_on_refinement;
  for (int step = 0; out.size() < jobs.size(); ++step) {
    if (step > 100000) {
      ADD_FAILURE() << "the jobs did not finish";
      break;
    }
    now += 50ms;
    if (step == faults.kill_at && !pool.empty()) pool.front().alive = false;  // kill -9: batches lost
    if (step == faults.stall_at && pool.size() > 1) pool[1].stalled_until = step + faults.stall_steps;
    if (step == faults.late_join_at) add_worker("w-late");
    for (Worker& w : pool) {
      if (w.alive && w.stalled_until < step) coordinator.WorkerStatus(w.id, 2, now);
    }
    for (const dispatch::Event& e : coordinator.Expire(now)) {
      distributed.workers_lost += e.kind == dispatch::Event::Kind::kWorkerLost;
      distributed.deadlines_passed += e.kind == dispatch::Event::Kind::kDeadlinePassed;
    }
    for (WorkBatch& b : coordinator.Assign(now)) {
      for (Worker& w : pool) {
        if (w.id != b.assignment.worker || !w.alive) continue;
        if (!b.refinements.empty() && std::exchange(kill_on_refinement, false)) {
          w.alive = false;  // kill -9 with a refinement in hand
          ++distributed.refinements_lost;
          continue;
        }
        w.held.push_back(std::move(b));
      }
    }
    for (Worker& w : pool) {
      if (!w.alive || w.stalled_until >= step || w.held.empty()) continue;
      WorkBatch b = std::move(w.held.front());
      w.held.pop_front();
      const JobUnderTest& job = *by_id.at(b.assignment.job);
      if (!w.data || w.data->model() != job.scene->model.get()) {
        w.data = std::make_unique<sim::SimData>(*job.scene->model);
      }
      const std::vector<planner::Evaluation> results = Simulate(*job.scene, job.config, *w.data, b);
      const std::vector<RefineResult> refinements = Refine(*job.scene, job.config, *w.data, b);
      const int copies = std::bernoulli_distribution(faults.duplicate)(rng) ? 2 : 1;
      for (int k = 0; k < copies; ++k) {
        const dispatch::Assignment& a = b.assignment;
        const ResultsOutcome r =
            b.refinements.empty()
                ? coordinator.OnResults(w.id, a.job, a.round, a.batch, a.epoch, results, now)
                : coordinator.OnRefinements(w.id, a.job, a.round, a.batch, a.epoch, refinements, now);
        EXPECT_TRUE(r.failed.empty()) << r.failed;
        distributed.rejected += r.rejected;
        distributed.duplicates += r.duplicates;
        distributed.refinements += b.refinements.empty() ? 0 : r.new_results;
        collector.OnResults(a.job, static_cast<int>(a.round), results);
        collector.OnRefinements(a.job, static_cast<int>(a.round), refinements);
        if (const auto report = coordinator.Report(a.job)) collector.OnReport(*report);
      }
    }
    for (const JobUnderTest& j : jobs) {
      if (out.count(j.id) > 0) continue;
      const auto p = collector.Progress(j.id);
      if (!p || !p->ready) continue;
      planner::PlanResult r = collector.Finish(j.id);
      planner::AddVolumes(*j.scene->model, r, 1);
      out.emplace(j.id, std::move(r));
      coordinator.RemoveJob(j.id);
    }
  }
  return distributed;
}

TEST(PipelineTest, OneWorkerGivesPlansResult) {
  const Scene& mug = GetScene("mug");
  const JobUnderTest job{"mug-full", &mug, mug.tree, Config(planner::Mode::kFull)};
  const Distributed d = RunDistributed({job}, 1, Faults{}, 1);
  EXPECT_EQ(d.rejected, 0u);
  EXPECT_EQ(d.duplicates, 0u);
  EXPECT_EQ(d.workers_lost, 0u);
  EXPECT_EQ(d.deadlines_passed, 0u);
  const auto& out = d.plans;
  ASSERT_EQ(out.count(job.id), 1u);
  const planner::PlanResult plan = planner::Plan(*mug.model, mug.tree, job.config);
  ASSERT_FALSE(plan.grasps.empty());
  ExpectSameGrasps(plan, out.at(job.id));
}

// Full mode, 20 simulations in all, the best 8 of 10 distinct grasps refined: 30% of 20
// leaves refinement 6 simulations for 8 tasks.
planner::PlannerConfig TinyBudgetRefined() {
  planner::PlannerConfig c = Config(planner::Mode::kFull, 3, 8);
  c.top = 10;
  return c;
}

TEST(PipelineTest, WorkersLostStalledDuplicatedAndLateGiveExactlyPlansResultForTwoJobsAtOnce) {
  const Scene& mug = GetScene("mug");
  const Scene& cylinder = GetScene("cylinder");
  const std::vector<JobUnderTest> jobs = {
      {"mug-full", &mug, mug.tree, Config(planner::Mode::kFull)},
      // greedy descends three levels on the moved-off tree
      {"cylinder-greedy", &cylinder, WithUpperLevelsMovedOff(cylinder.tree, 3), Config(planner::Mode::kGreedy)},
      {"mug-budget", &mug, mug.tree, Config(planner::Mode::kFull, 300)},
      // so small that the budget takes nothing of some levels: rounds of no candidates
      {"mug-small-budget", &mug, mug.tree, Config(planner::Mode::kFull, 20)},
      // refinement: a round of its own after the last, and its share of the budget
      {"mug-refine", &mug, mug.tree, Config(planner::Mode::kFull, 0, 3)},
      {"cylinder-greedy-refine", &cylinder, WithUpperLevelsMovedOff(cylinder.tree, 3),
       Config(planner::Mode::kGreedy, 0, 2)},
      {"mug-budget-refine", &mug, mug.tree, Config(planner::Mode::kFull, 200, 4)},
      // 30% of 3 keeps refinement nothing: one task, with no simulation
      {"mug-tiny-budget-refine", &mug, mug.tree, TinyBudgetRefined()},
  };
  Faults faults;
  faults.kill_at = 5;
  faults.stall_at = 8;
  faults.stall_steps = 120;  // 6 s: past the deadlines and the worker timeout, then it answers late
  faults.late_join_at = 20;
  faults.duplicate = 0.2;
  const Distributed d = RunDistributed(jobs, 3, faults, 42);
  // The faults happened: the killed and the stopped worker were declared lost, and the
  // stopped one's late answers were duplicates or refused.
  EXPECT_GE(d.workers_lost, 2u);
  EXPECT_GT(d.duplicates + d.rejected, 0u);
  const auto& out = d.plans;
  for (const JobUnderTest& job : jobs) {
    SCOPED_TRACE(job.id);
    ASSERT_EQ(out.count(job.id), 1u);
    const planner::PlanResult plan = planner::Plan(*job.scene->model, job.tree, job.config);
    ExpectSameGrasps(plan, out.at(job.id));
  }
  EXPECT_EQ(out.at("cylinder-greedy").stats.levels.size(), 3u);
  EXPECT_TRUE(out.at("cylinder-greedy").stats.greedy_stopped);
  EXPECT_TRUE(out.at("mug-budget").stats.budget_reached);
  const planner::PlanStats& small = out.at("mug-small-budget").stats;
  EXPECT_EQ(small.simulated, 20u);
  EXPECT_EQ(small.levels.size(), static_cast<std::size_t>(mug.tree.levels()));
  EXPECT_TRUE(std::any_of(small.levels.begin(), small.levels.end(),
                          [](const planner::LevelStats& l) { return l.simulated == 0; }));
  // Refinement ran distributed: 3 + 2 + 4 + 1 tasks.
  EXPECT_EQ(d.refinements, 10u);
  const planner::PlanStats& tiny = out.at("mug-tiny-budget-refine").stats;
  EXPECT_EQ(tiny.simulated, 3u);
  EXPECT_EQ(tiny.refined, 1u);
  EXPECT_EQ(tiny.refinement_simulations, 0u);
  EXPECT_EQ(out.at("mug-refine").stats.refined, 3u);
  EXPECT_GT(out.at("mug-refine").stats.refined_improved, 0u);
  const planner::PlanStats& budget = out.at("mug-budget-refine").stats;
  EXPECT_EQ(budget.refined, 4u);
  EXPECT_LE(budget.simulated + budget.refinement_simulations, 200u);
  EXPECT_GT(budget.refinement_simulations, 0u);
}

// The worker handed the first refinement dies with it: the batch's deadline gives it to
// another worker, duplicates are dropped, and the plan is still Plan's.
TEST(PipelineTest, ARefinementLostWithItsWorkerIsRefinedElsewhereAndThePlanIsPlans) {
  const Scene& mug = GetScene("mug");
  const JobUnderTest job{"mug-refine", &mug, mug.tree, Config(planner::Mode::kLevel, 0, 5)};
  JobUnderTest level = job;
  level.config.level = 2;
  Faults faults;
  faults.kill_on_refinement = true;
  faults.duplicate = 0.5;
  const Distributed d = RunDistributed({level}, 2, faults, 7);
  EXPECT_EQ(d.refinements_lost, 1u);
  EXPECT_EQ(d.refinements, 5u);
  ASSERT_EQ(d.plans.count(level.id), 1u);
  const planner::PlanResult plan = planner::Plan(*mug.model, mug.tree, level.config);
  EXPECT_EQ(plan.stats.refined, 5u);
  EXPECT_TRUE(std::any_of(plan.grasps.begin(), plan.grasps.end(),
                          [](const planner::Grasp& g) { return g.candidate.refined; }));
  ExpectSameGrasps(plan, d.plans.at(level.id));
}

// Full mode queues every round at the start. The results come back last round first;
// the rounds still complete in planning order, and the plan is Plan's.
TEST(PipelineTest, FullModeResultsInReverseRoundOrderGivePlansResult) {
  const Scene& scene = GetScene("sphere");
  const planner::PlannerConfig config = Config(planner::Mode::kFull);
  dispatch::DispatchConfig dc;
  dc.batch_size = 8;
  dc.max_batches_per_worker = 1000;
  Coordinator coordinator(dc);
  Collector collector;
  const dispatch::Time now{};
  collector.StartJob("j", config);
  coordinator.StartJob("j", scene.tree, config, scene.model->hand().settings(), now);
  coordinator.WorkerStatus("w", 1000, now);
  const std::vector<WorkBatch> batches = coordinator.Assign(now);
  const int planned = coordinator.Report("j")->planned_rounds;
  ASSERT_GT(planned, 1);
  std::size_t total = 0;
  std::set<dispatch::RoundId> rounds;
  for (const WorkBatch& b : batches) {
    rounds.insert(b.assignment.round);
    total += b.candidates.size();
  }
  EXPECT_EQ(rounds.size(), static_cast<std::size_t>(planned));  // every round at once
  PlanRounds report = *coordinator.Report("j");
  EXPECT_EQ(report.current.round, 1);
  EXPECT_EQ(report.current.dispatched, report.current.generated);
  EXPECT_EQ(report.current.generated + report.generated_ahead, total);

  sim::SimData data(*scene.model);
  for (std::size_t k = batches.size(); k-- > 0;) {
    const WorkBatch& b = batches[k];
    const std::vector<planner::Evaluation> results = Simulate(scene, config, data, b);
    const dispatch::Assignment& a = b.assignment;
    const ResultsOutcome r = coordinator.OnResults("w", "j", a.round, a.batch, a.epoch, results, now);
    EXPECT_EQ(r.new_results, results.size());
    collector.OnResults("j", static_cast<int>(a.round), results);
    report = *coordinator.Report("j");
    collector.OnReport(report);
    if (k > 0) {  // round 1's first batch is the last to come: nothing completes before
      EXPECT_EQ(r.rounds_completed, 0u) << k;
      EXPECT_TRUE(report.rounds.empty());
      EXPECT_EQ(report.current.round, 1);
      EXPECT_FALSE(r.job_complete);
    } else {
      EXPECT_EQ(r.rounds_completed, static_cast<std::size_t>(planned));
      EXPECT_TRUE(r.job_complete);
      EXPECT_TRUE(report.complete);
      EXPECT_EQ(report.current.round, 0);
      EXPECT_EQ(report.generated_ahead, 0u);
    }
  }
  ASSERT_TRUE(collector.Progress("j")->ready);
  planner::PlanResult distributed = collector.Finish("j");
  planner::AddVolumes(*scene.model, distributed, 1);
  ExpectSameGrasps(planner::Plan(*scene.model, scene.tree, config), distributed);
}

// Greedy mode: the next round is queued only once the last one is complete.
TEST(PipelineTest, GreedyModeQueuesOneRoundAtATime) {
  const Scene& scene = GetScene("cylinder");
  const superquadric::DecompositionTree tree = WithUpperLevelsMovedOff(scene.tree, 3);
  const planner::PlannerConfig config = Config(planner::Mode::kGreedy);
  dispatch::DispatchConfig dc;
  dc.max_batches_per_worker = 1000;
  Coordinator coordinator(dc);
  const dispatch::Time now{};
  coordinator.StartJob("g", tree, config, scene.model->hand().settings(), now);
  coordinator.WorkerStatus("w", 1000, now);
  sim::SimData data(*scene.model);
  for (dispatch::RoundId round = 1;; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    EXPECT_EQ(coordinator.dispatcher().Progress("g")->open_rounds, 1u);
    EXPECT_EQ(coordinator.Report("g")->generated_ahead, 0u);
    const std::vector<WorkBatch> batches = coordinator.Assign(now);
    ASSERT_FALSE(batches.empty());
    ResultsOutcome r;
    for (const WorkBatch& b : batches) {
      EXPECT_EQ(b.assignment.round, round);
      r = coordinator.OnResults("w", "g", round, b.assignment.batch, b.assignment.epoch,
                                Simulate(scene, config, data, b), now);
    }
    EXPECT_EQ(r.rounds_completed, 1u);
    if (r.job_complete) break;
    ASSERT_LT(round, 3u);
  }
  EXPECT_EQ(coordinator.Report("g")->rounds.size(), 3u);
  EXPECT_TRUE(coordinator.Report("g")->greedy_stopped);
}

TEST(PipelineTest, ResultsForUnknownJobsRoundsAndCandidatesAreRejectedNotCounted) {
  const Scene& sphere = GetScene("sphere");
  Coordinator coordinator;
  const dispatch::Time now{};
  coordinator.StartJob("s", sphere.tree, Config(planner::Mode::kFull), sphere.model->hand().settings(), now);
  coordinator.WorkerStatus("w", 1, now);
  const std::vector<WorkBatch> batches = coordinator.Assign(now);
  ASSERT_EQ(batches.size(), 1u);
  const dispatch::Assignment& a = batches.front().assignment;
  planner::Evaluation e{batches.front().candidates.front(), sim::EvalResult{}};

  ResultsOutcome r = coordinator.OnResults("w", "nope", a.round, a.batch, a.epoch, {e}, now);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_NE(r.problem.find("unknown job nope"), std::string::npos) << r.problem;
  const auto beyond = static_cast<dispatch::RoundId>(coordinator.Report("s")->planned_rounds + 1);
  r = coordinator.OnResults("w", "s", beyond, a.batch, a.epoch, {e}, now);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_NE(r.problem.find("round " + std::to_string(beyond) + " is not a round in progress"),
            std::string::npos)
      << r.problem;
  planner::Evaluation stranger = e;
  stranger.candidate.id.point = 1 << 20;
  r = coordinator.OnResults("w", "s", a.round, a.batch, a.epoch, {stranger}, now);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_NE(r.problem.find("has no candidate"), std::string::npos) << r.problem;
  // The right one counts once.
  r = coordinator.OnResults("w", "s", a.round, a.batch, a.epoch, {e, e}, now);
  EXPECT_EQ(r.new_results, 1u);
  EXPECT_EQ(r.duplicates, 1u);
  EXPECT_EQ(coordinator.Report("s")->current.done, 1u);
}

// The refinement round comes after the last round, one task a batch; a refinement of
// no task, of another candidate or over its task's budget, or passing on grasps of
// another candidate, not force closure or too many, is refused, and only the last
// task's refinement completes the job.
TEST(PipelineTest, RefinementsOfNoTaskAnotherCandidateOrOverBudgetAreRejected) {
  const Scene& sphere = GetScene("sphere");
  const planner::PlannerConfig config = Config(planner::Mode::kLevel, 0, 2);
  planner::PlannerConfig level = config;
  level.level = 1;
  Coordinator coordinator;
  dispatch::Time now{};
  coordinator.StartJob("s", sphere.tree, level, sphere.model->hand().settings(), now);
  coordinator.WorkerStatus("w", 4, now);
  sim::SimData data(*sphere.model);
  ResultsOutcome r;
  for (const WorkBatch& b : coordinator.Assign(now)) {
    ASSERT_TRUE(b.refinements.empty());
    r = coordinator.OnResults("w", "s", b.assignment.round, b.assignment.batch, b.assignment.epoch,
                              Simulate(sphere, level, data, b), now);
  }
  EXPECT_EQ(r.rounds_completed, 1u);
  EXPECT_EQ(r.refine_tasks, 2u);
  EXPECT_FALSE(r.job_complete);
  PlanRounds report = *coordinator.Report("s");
  EXPECT_FALSE(report.complete);
  EXPECT_EQ(report.refine_tasks, 2u);
  EXPECT_EQ(report.refine_done, 0u);
  const std::vector<WorkBatch> batches = coordinator.Assign(now);
  ASSERT_EQ(batches.size(), 2u);  // one task a batch
  EXPECT_EQ(coordinator.Report("s")->refine_dispatched, 2u);
  const WorkBatch& b = batches[0];
  ASSERT_EQ(b.refinements.size(), 1u);
  EXPECT_TRUE(b.candidates.empty());
  EXPECT_EQ(b.level, 0);
  EXPECT_EQ(b.assignment.round, static_cast<dispatch::RoundId>(report.planned_rounds + 1));
  const dispatch::Assignment& a = b.assignment;
  const std::vector<RefineResult> good = Refine(sphere, level, data, b);
  ASSERT_EQ(good.size(), 1u);
  EXPECT_LE(good[0].refinement.simulations, b.refinements[0].budget);

  // good[0] changed by `change` is refused, the problem naming `expected`.
  const auto refused = [&](const std::function<void(RefineResult&)>& change, const std::string& expected) {
    RefineResult bad = good[0];
    change(bad);
    r = coordinator.OnRefinements("w", "s", a.round, a.batch, a.epoch, {bad}, now);
    EXPECT_EQ(r.rejected, 1u) << expected;
    EXPECT_NE(r.problem.find(expected), std::string::npos) << r.problem;
  };
  refused([](RefineResult& x) { x.grasp = 7; }, "has no grasp 7");
  refused([](RefineResult& x) { x.refinement.candidate.id.point += 1; }, "is of candidate");
  refused([&](RefineResult& x) { x.refinement.simulations = b.refinements[0].budget + 1; }, "simulations of a budget of");
  // A found grasp of another candidate, not force closure, unmarked, or more than it may
  // pass on.
  planner::SearchGrasp found{b.refinements[0].candidate, b.refinements[0].start};
  found.candidate.refined = true;
  refused(
      [&](RefineResult& x) {
        x.refinement.found = {found};
        x.refinement.found[0].candidate.id.point += 1;
      },
      "found a grasp of candidate");
  refused(
      [&](RefineResult& x) {
        x.refinement.found = {found};
        x.refinement.found[0].result.force_closure = false;
      },
      "found a grasp that is not force closure");
  refused(
      [&](RefineResult& x) {
        x.refinement.found = {found};
        x.refinement.found[0].candidate.refined = false;
      },
      "found a grasp not marked refined");
  ASSERT_GT(good[0].refinement.simulations, static_cast<std::size_t>(level.top));
  refused([&](RefineResult& x) { x.refinement.found.assign(static_cast<std::size_t>(level.top) + 1, found); },
          "found 6 grasps, at most 5 are kept");  // no more than simulated
  refused([&](RefineResult& x) { x.refinement.found.assign(x.refinement.simulations + 1, found); },
          " grasps in " + std::to_string(good[0].refinement.simulations) + " simulations");
  r = coordinator.OnRefinements("w", "s", a.round - 1, a.batch, a.epoch, good, now);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_NE(r.problem.find("is not its refinement round"), std::string::npos) << r.problem;

  r = coordinator.OnRefinements("w", "s", a.round, a.batch, a.epoch, {good[0], good[0]}, now);
  EXPECT_EQ(r.new_results, 1u);
  EXPECT_EQ(r.duplicates, 1u);
  EXPECT_FALSE(r.job_complete);
  EXPECT_FALSE(coordinator.Report("s")->complete);
  const WorkBatch& c = batches[1];
  r = coordinator.OnRefinements("w", "s", c.assignment.round, c.assignment.batch, c.assignment.epoch,
                                Refine(sphere, level, data, c), now);
  EXPECT_EQ(r.new_results, 1u);
  EXPECT_TRUE(r.job_complete);
  report = *coordinator.Report("s");
  EXPECT_TRUE(report.complete);
  EXPECT_EQ(report.refine_done, 2u);
}

// A force-closure evaluation of candidate `id` with ε `epsilon`, made up.
planner::Evaluation Grasped(const planner::CandidateId& id, double epsilon) {
  planner::Evaluation e;
  e.candidate.id = id;
  e.result.status = sim::EvalStatus::kGrasped;
  e.result.force_closure = true;
  e.result.epsilon = epsilon;
  return e;
}

TEST(PipelineTest, CollectorIsReadyOnlyWithACompleteReportAndEveryResult) {
  Collector collector;
  const planner::PlannerConfig config = Config(planner::Mode::kFull);
  collector.StartJob("j", config);
  const planner::Evaluation e = Grasped({0, 3, 1}, 0.25);
  EXPECT_EQ(collector.OnResults("j", 1, {e, e}), 1u);
  EXPECT_EQ(collector.OnResults("unknown", 1, {e}), 0u);
  PlanRounds report;
  report.job_id = "j";
  report.rounds.resize(1);
  report.rounds[0].simulated = 2;
  report.complete = true;
  collector.OnReport(report);
  EXPECT_EQ(collector.Progress("j")->missing, 1u);
  EXPECT_FALSE(collector.Progress("j")->ready);
  DTGRASP_EXPECT_THROWS_MESSAGE(collector.Finish("j"), std::logic_error, "not ready");
  planner::Evaluation f = e;
  f.candidate.id = {0, 1, 0};
  f.result.epsilon = 0.5;
  EXPECT_EQ(collector.OnResults("j", 1, {f}), 1u);
  const CollectedProgress p = *collector.Progress("j");
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(p.best_epsilon, 0.5);
  EXPECT_EQ(p.stable, 2u);
  const planner::PlanResult r = collector.Finish("j");
  ASSERT_EQ(r.evaluations.size(), 2u);
  EXPECT_EQ(r.evaluations[0].candidate.id, (planner::CandidateId{0, 1, 0}));  // planning order: by id
  ASSERT_FALSE(r.grasps.empty());
  EXPECT_EQ(r.grasps.front().epsilon, 0.5);
  collector.Reset("j");
  EXPECT_EQ(collector.Progress("j")->results, 0u);
  EXPECT_EQ(collector.Progress("j")->stable, 0u);
  EXPECT_EQ(collector.Progress("j")->best_epsilon, 0.0);
  EXPECT_FALSE(collector.Progress("j")->ready);
}


// With refinement, a complete report's refine_tasks are due too; a refinement of another
// candidate than the ranker's own task fails the ranking loudly, never merges silently.
TEST(PipelineTest, CollectorWaitsForTheReportsRefinementsAndChecksTheyFitItsRanking) {
  Collector collector;
  planner::PlannerConfig config = Config(planner::Mode::kFull, 0, 1);  // 12 simulations a grasp
  collector.StartJob("j", config);
  const planner::Evaluation e = Grasped({0, 3, 1}, 0.25);
  collector.OnResults("j", 1, {e});
  PlanRounds report;
  report.job_id = "j";
  report.rounds.resize(1);
  report.rounds[0].simulated = 1;
  report.planned_rounds = 1;  // the refinement round is 2
  report.refine_tasks = 1;
  collector.OnReport(report);
  EXPECT_FALSE(collector.Progress("j")->ready);  // the report is not complete
  EXPECT_EQ(collector.Progress("j")->missing, 0u);
  report.complete = true;
  collector.OnReport(report);
  EXPECT_EQ(collector.Progress("j")->missing, 1u);
  EXPECT_FALSE(collector.Progress("j")->ready);
  RefineResult stray{5, {}};  // no such task: does not count
  stray.refinement.candidate = e.candidate;
  EXPECT_EQ(collector.OnRefinements("j", 2, {stray}), 1u);
  RefineResult early{0, {}};  // of another round: does not count
  early.refinement.candidate = e.candidate;
  EXPECT_EQ(collector.OnRefinements("j", 1, {early}), 1u);
  EXPECT_EQ(collector.Progress("j")->missing, 1u);
  RefineResult other{0, {}};
  other.refinement.candidate.id = {0, 4, 0};
  other.refinement.simulations = 3;
  EXPECT_EQ(collector.OnRefinements("j", 2, {other, other}), 1u);
  const CollectedProgress p = *collector.Progress("j");
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(p.refinement_simulations, 3u);
  DTGRASP_EXPECT_THROWS_MESSAGE(collector.Finish("j"), std::runtime_error,
                                "the refinement of grasp 0 is of candidate 0/4/0, not the task's 0/3/1");
  collector.Reset("j");
  EXPECT_EQ(collector.Progress("j")->refined, 0u);
  collector.OnResults("j", 1, {e});
  collector.OnReport(report);
  RefineResult spendthrift{0, {}};
  spendthrift.refinement.candidate = e.candidate;
  spendthrift.refinement.simulations = 13;
  collector.OnRefinements("j", 2, {spendthrift});
  ASSERT_TRUE(collector.Progress("j")->ready);
  DTGRASP_EXPECT_THROWS_MESSAGE(collector.Finish("j"), std::runtime_error,
                                "the refinement of grasp 0 spent 13 simulations of a budget of 12");
  report.refine_tasks = 2;
  collector.OnReport(report);
  collector.OnRefinements("j", 2, {RefineResult{1, {}}});
  DTGRASP_EXPECT_THROWS_MESSAGE(collector.Finish("j"), std::runtime_error,
                                "the candidates service refined 2 grasps, the ranker's ranking has 1 to refine");
}

}  // namespace
}  // namespace dtgrasp::pipeline
