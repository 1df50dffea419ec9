#pragma once
// The ranker's logic, without DDS: collects a job's simulation results keyed by (round,
// candidate) — a duplicate is harmless, nothing is counted twice — and, once the
// candidates service reports the plan complete and every simulated candidate's result is
// in, runs the planner's final stages (planner::SumRounds, planner::RankAndCluster) on
// them in planning order: the same ranked grasps as planner::Plan. With refinement
// (PlannerConfig::refine) it also collects the refinements by grasp, and once the report
// is complete and every refinement the report counts is in, makes the refinement tasks of
// its ranking itself (planner::RefineTasks: the candidates service's, from the same
// ranking) and merges them (planner::MergeRefinements), as Plan does.
//
// Not thread-safe: one thread owns a Collector.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/coordinator.h"
#include "planner/planner.h"

namespace dtgrasp::pipeline {

/// A job's progress as the ranker sees it (for JobStatus).
struct CollectedProgress {
  std::size_t results = 0;   ///< distinct results in
  std::size_t stable = 0;    ///< of them force closure with ε >= threshold
  double best_epsilon = 0.0;
  /// Refinements in, and the simulations they spent.
  std::size_t refined = 0;
  std::size_t refinement_simulations = 0;
  /// Results still due for the rounds the last report lists as completed, and, once it
  /// is complete, refinements still due for its refine_tasks (0 once they are in):
  /// results lost on the way, when they stay due long after the report.
  std::size_t missing = 0;
  bool ready = false;  ///< Finish may be called
};

class Collector {
 public:
  /// Starts collecting for `job` planned with `config`; a job already known is kept
  /// (its results stay). Throws std::invalid_argument for a bad config.
  void StartJob(const std::string& job, const planner::PlannerConfig& config);
  bool HasJob(const std::string& job) const { return jobs_.count(job) > 0; }
  bool RemoveJob(const std::string& job) { return jobs_.erase(job) > 0; }
  /// Forgets the job's results and report (they were lost: the job is planned again).
  void Reset(const std::string& job);

  /// Adds results of round `round` (1-based); returns how many were new. Results for an
  /// unknown job are dropped (0).
  std::size_t OnResults(const std::string& job, int round, const std::vector<planner::Evaluation>& results);
  /// Adds refinements of round `round` (a batch of the refinement round); returns how
  /// many were new (by round and grasp: a duplicate is dropped). Refinements for an
  /// unknown job are dropped (0). Only those of round planned_rounds + 1 of the report
  /// count.
  std::size_t OnRefinements(const std::string& job, int round, const std::vector<RefineResult>& refinements);
  /// The candidates service's latest report for the job (replaces the previous one).
  void OnReport(const PlanRounds& report);

  /// Progress of the job, or nullopt for an unknown job.
  std::optional<CollectedProgress> Progress(const std::string& job) const;

  /// The plan: evaluations of the reported rounds in planning order (round, then
  /// candidate id), the statistics summed from the report's rounds, ranked and clustered,
  /// the refinements merged (no volumes: planner::AddVolumes). Throws std::logic_error
  /// unless Progress(job)->ready; std::runtime_error when the refinements do not fit the
  /// ranking (another count of tasks than the report's, a refinement of another
  /// candidate than its task's or over its budget): the services disagree.
  planner::PlanResult Finish(const std::string& job) const;

 private:
  struct Job {
    planner::PlannerConfig config;
    std::map<std::pair<int, planner::CandidateId>, planner::Evaluation> results;
    std::vector<std::size_t> per_round;  // results in, by round - 1
    std::map<std::pair<int, std::size_t>, planner::Refinement> refinements;  // by (round, grasp)
    std::size_t refinement_simulations = 0;
    std::size_t stable = 0;              // of the results, force closure with ε >= threshold
    double best_epsilon = 0.0;           // over the force-closure results
    std::optional<PlanRounds> report;
  };
  static std::size_t Missing(const Job& job);

  std::map<std::string, Job> jobs_;
};

}  // namespace dtgrasp::pipeline
