#pragma once
// The candidates service's logic, without DDS: each job's planner stages (planner::Planning:
// generate a round's candidates, merge its results, take the greedy decision) wired to
// the work bookkeeping (dispatch::Dispatcher: batches, credit, deadlines, lost workers,
// de-duplication). The service only decodes samples into these calls and publishes what
// they return.
//
// Rounds: a job's rounds are numbered 1, 2, ... in planning order (dispatch::RoundId =
// planner::Round::index + 1); a round's items are its candidates in id order. In greedy
// mode a job has one round in progress at a time (the decision to go on needs its
// results); in full and level=K modes every round is taken from the Planning and queued
// at the start, so the workers go on with the next round while the last batches of the
// previous one are still out, and no worker idles at a round's end. A round's results
// are in when every item has one, whoever computed it; rounds go to
// Planning::CompleteRound in planning order (a round whose results are in waits for the
// earlier ones), with their results in candidate order, so the job's plan is Plan's
// whatever the workers did and in whichever order results came. A round with no
// candidates has its results in at once.
//
// Refinement (PlannerConfig::refine.top > 0): the Planning runs with
// planner::RoundsConfig (the rounds' share of the budget). Once its last round is
// complete, the job's evaluations are ranked (planner::RankAndCluster, as the ranker and
// Plan do) and planner::RefineTasks made of them: one more dispatcher round, numbered
// planned_rounds + 1, of one item a task, one item a batch (a task is a local search of
// up to per_grasp simulations, one after the other: it cannot be split, and one batch
// each spreads the tasks over the workers), whose deadline counts each item as the
// largest task budget. A worker runs a task with planner::RunRefineTask; the job is complete when
// every task has its refinement. The ranker makes the same tasks from the same ranking
// and merges the refinements (planner::MergeRefinements): Plan's result again.
//
// Not thread-safe: one thread (the service's DDS loop) owns a Coordinator.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dispatch/dispatcher.h"
#include "planner/planner.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::pipeline {

/// The earliest round in progress of a PlanRounds.
struct RoundProgress {
  int round = 0;  ///< 0: none
  int level = 0;
  std::size_t generated = 0;   ///< candidates of the round (under the budget: those simulated)
  std::size_t dispatched = 0;  ///< of them handed to a worker at least once
  std::size_t done = 0;        ///< of them with a result
};

/// A refinement as a worker reports it: the task's grasp (planner::RefineTask::grasp,
/// the task's item in the refinement round) and what planner::RunRefineTask gave.
struct RefineResult {
  std::size_t grasp = 0;
  planner::Refinement refinement;
};

/// Where a job's plan stands: what the candidates service publishes (topic
/// rt/dtgrasp/rounds) for the ranker and the monitors after each change.
struct PlanRounds {
  std::string job_id;
  /// Counters of every completed round, in planning order (planner::LevelStats).
  std::vector<planner::LevelStats> rounds;
  int planned_rounds = 0;  ///< rounds at most
  /// No work follows (no round, no refinement): the ranker may rank once it has every
  /// result and, with refine_tasks, every refinement.
  bool complete = false;
  bool greedy_stopped = false;
  bool budget_reached = false;
  /// The earliest round in progress (the next to complete; round 0 when none is).
  RoundProgress current;
  /// Candidates of the rounds in progress after `current` (outside greedy mode they are
  /// dispatched before it completes): the candidates generated so far are those of
  /// `rounds`, current.generated and this.
  std::size_t generated_ahead = 0;
  /// Refinement (PlannerConfig::refine): the tasks made once the last round completed
  /// (0 before, and when there is nothing to refine), of them handed to a worker at
  /// least once, and done.
  std::size_t refine_tasks = 0;
  std::size_t refine_dispatched = 0;
  std::size_t refine_done = 0;
  std::int64_t stamp_us = 0;  ///< set by the publisher
};

/// A batch to publish to one worker: the assignment and its candidates (items in order),
/// or, for the refinement round, its refinement tasks (level 0).
struct WorkBatch {
  dispatch::Assignment assignment;
  int level = 1;
  std::vector<planner::Candidate> candidates;
  std::vector<planner::RefineTask> refinements;
};

/// What one batch of results did.
struct ResultsOutcome {
  std::size_t new_results = 0;
  std::size_t duplicates = 0;
  /// Results refused: unknown job, round, batch or candidate, or a candidate that is not
  /// the one the round has at that place. `problem` says the first.
  std::size_t rejected = 0;
  std::string problem;
  /// Rounds these results completed, in planning order: the last ones of
  /// Report(job)->rounds. 0 when their round is still missing results, or has them all
  /// but waits for an earlier round; more than 1 when an earlier round's last results
  /// let waiting rounds complete too. In greedy mode the next round is queued then.
  std::size_t rounds_completed = 0;
  /// Refinement tasks queued by these results (their last round completed): the
  /// refinement round began. 0 otherwise.
  std::size_t refine_tasks = 0;
  bool job_complete = false;  ///< the job's work is all done: Report(job).complete
  /// The next round could not be made (planner::CandidateLimitError): the job failed with
  /// this message and is forgotten.
  std::string failed;
};

class Coordinator {
 public:
  /// Throws std::invalid_argument for a bad dispatch config.
  explicit Coordinator(const dispatch::DispatchConfig& config = {});

  /// Starts planning `job`: makes its first round (outside greedy mode: all its rounds)
  /// and queues it. Throws what
  /// planner::Planning throws (std::invalid_argument for a bad config or tree,
  /// planner::CandidateLimitError) and std::logic_error for a job already running;
  /// nothing is kept then.
  void StartJob(const std::string& job, superquadric::DecompositionTree tree, planner::PlannerConfig config,
                const hand::GraspSettings& settings, dispatch::Time now);
  bool HasJob(const std::string& job) const { return jobs_.count(job) > 0; }
  /// Drops the job's work (cancel, or start over: StartJob may follow). False if unknown.
  bool CancelJob(const std::string& job);
  /// Forgets a complete job. False if unknown.
  bool RemoveJob(const std::string& job);
  /// Jobs known, by id.
  std::vector<std::string> Jobs() const;

  /// Network input about workers: passed to the Dispatcher (see dispatcher.h).
  bool WorkerStatus(const dispatch::WorkerId& worker, std::uint32_t slots, dispatch::Time now) {
    return dispatcher_.WorkerStatus(worker, slots, now);
  }
  std::vector<dispatch::Event> WorkerLost(const dispatch::WorkerId& worker) { return dispatcher_.WorkerLost(worker); }
  std::vector<dispatch::Event> WorkerGone(const dispatch::WorkerId& worker) { return dispatcher_.WorkerGone(worker); }
  std::vector<dispatch::Event> Expire(dispatch::Time now) { return dispatcher_.Expire(now); }
  std::optional<dispatch::Time> NextDeadline() const { return dispatcher_.NextDeadline(); }

  /// The batches to publish now (Dispatcher::Assign), with their candidates.
  std::vector<WorkBatch> Assign(dispatch::Time now);

  /// Results of one batch (network input: never throws for bad values). `results[i]` is
  /// the evaluation of a candidate the worker was given; each is matched to its round item
  /// by candidate id. Rounds whose results are all in go to the job's Planning, in
  /// planning order; in greedy mode the next round is queued then.
  ResultsOutcome OnResults(const dispatch::WorkerId& worker, const std::string& job, dispatch::RoundId round,
                           dispatch::BatchId batch, dispatch::Epoch epoch,
                           const std::vector<planner::Evaluation>& results, dispatch::Time now);

  /// Refinements of one batch of the job's refinement round (network input: never throws
  /// for bad values). Each is matched to its task by `grasp`, and refused unless its
  /// candidate has the task's candidate id and it spent at most the task's budget. The
  /// last one completes the job.
  ResultsOutcome OnRefinements(const dispatch::WorkerId& worker, const std::string& job, dispatch::RoundId round,
                               dispatch::BatchId batch, dispatch::Epoch epoch,
                               const std::vector<RefineResult>& refinements, dispatch::Time now);

  /// The job's report, or nullopt for an unknown job.
  std::optional<PlanRounds> Report(const std::string& job) const;

  const dispatch::Dispatcher& dispatcher() const { return dispatcher_; }

 private:
  struct Round {
    planner::Round round;
    std::map<planner::CandidateId, std::size_t> item_of;
    std::vector<std::optional<sim::EvalResult>> results;
    std::vector<bool> sent;  // item handed to a worker at least once
    std::size_t dispatched = 0;
    std::size_t done = 0;
    bool complete() const { return done == results.size(); }
  };
  struct Refining {
    dispatch::RoundId round = 0;
    std::vector<planner::RefineTask> tasks;
    std::vector<bool> sent;
    std::size_t dispatched = 0;
    std::size_t done = 0;
  };
  struct Job {
    superquadric::DecompositionTree tree;
    planner::PlannerConfig config;
    planner::PlannerConfig rounds_config;         // planner::RoundsConfig(config)
    std::unique_ptr<planner::Planning> planning;  // refers to tree and rounds_config: Job never moves
    /// Set once the last round is complete, when config.refine.top > 0.
    std::optional<Refining> refining;
    bool complete() const {
      return planning->done() && (config.refine.top == 0 || (refining && refining->done == refining->tasks.size()));
    }
    std::map<dispatch::RoundId, Round> rounds;    // in progress, in planning order
    /// When the earliest round in progress began to count: when it was queued or, if later,
    /// when the round before it completed (so the rounds' seconds add up to the job's).
    dispatch::Time since;
  };
  /// Completes, in planning order, the rounds with every result in, and queues the
  /// rounds that may be queued now (greedy: the next one when none is in progress;
  /// otherwise all), then, once the last round is complete, the refinement round; returns
  /// a failure message when a round cannot be made.
  std::string Advance(const std::string& id, Job& job, dispatch::Time now);
  /// Ranks the job's evaluations, makes its refinement tasks and queues them.
  void StartRefining(const std::string& id, Job& job, dispatch::Time now);

  dispatch::Dispatcher dispatcher_;
  std::map<std::string, std::unique_ptr<Job>> jobs_;
};

}  // namespace dtgrasp::pipeline
