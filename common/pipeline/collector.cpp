#include "pipeline/collector.h"

#include <algorithm>
#include <iterator>
#include <stdexcept>

namespace dtgrasp::pipeline {

void Collector::StartJob(const std::string& id, const planner::PlannerConfig& config) {
  config.Validate();
  if (HasJob(id)) return;
  jobs_[id].config = config;
}

void Collector::Reset(const std::string& id) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  it->second.results.clear();
  it->second.per_round.clear();
  it->second.refinements.clear();
  it->second.refinement_simulations = 0;
  it->second.stable = 0;
  it->second.best_epsilon = 0.0;
  it->second.report.reset();
}

std::size_t Collector::OnResults(const std::string& id, int round, const std::vector<planner::Evaluation>& results) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || round < 1) return 0;
  Job& job = it->second;
  std::size_t added = 0;
  for (const planner::Evaluation& e : results) {
    if (!job.results.emplace(std::make_pair(round, e.candidate.id), e).second) continue;
    if (job.per_round.size() < static_cast<std::size_t>(round)) job.per_round.resize(round, 0);
    ++job.per_round[static_cast<std::size_t>(round - 1)];
    ++added;
    // Kept as results come, so Progress (asked on every wake of the ranker) does not walk them.
    if (e.force_closure()) {
      job.best_epsilon = std::max(job.best_epsilon, e.epsilon());
      if (e.epsilon() >= job.config.threshold) ++job.stable;
    }
  }
  return added;
}

std::size_t Collector::OnRefinements(const std::string& id, int round, const std::vector<RefineResult>& refinements) {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return 0;
  std::size_t added = 0;
  for (const RefineResult& r : refinements) {
    if (!it->second.refinements.emplace(std::make_pair(round, r.grasp), r.refinement).second) continue;
    it->second.refinement_simulations += r.refinement.simulations;
    ++added;
  }
  return added;
}

void Collector::OnReport(const PlanRounds& report) {
  const auto it = jobs_.find(report.job_id);
  if (it == jobs_.end()) return;
  it->second.report = report;
}

std::size_t Collector::Missing(const Job& job) {
  if (!job.report) return 0;
  std::size_t missing = 0;
  for (std::size_t r = 0; r < job.report->rounds.size(); ++r) {
    const std::size_t in = r < job.per_round.size() ? job.per_round[r] : 0;
    const std::size_t due = job.report->rounds[r].simulated;
    if (in < due) missing += due - in;
  }
  if (job.report->complete) {  // the tasks' refinements: grasps 0 .. refine_tasks - 1 of its round
    const int round = job.report->planned_rounds + 1;
    const auto first = job.refinements.lower_bound({round, 0});
    const auto end = job.refinements.lower_bound({round, job.report->refine_tasks});
    missing += job.report->refine_tasks - static_cast<std::size_t>(std::distance(first, end));
  }
  return missing;
}

std::optional<CollectedProgress> Collector::Progress(const std::string& id) const {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  const Job& job = it->second;
  CollectedProgress p;
  p.results = job.results.size();
  p.stable = job.stable;
  p.best_epsilon = job.best_epsilon;
  p.refined = job.refinements.size();
  p.refinement_simulations = job.refinement_simulations;
  p.missing = Missing(job);
  p.ready = job.report && job.report->complete && p.missing == 0;
  return p;
}

planner::PlanResult Collector::Finish(const std::string& id) const {
  const std::optional<CollectedProgress> progress = Progress(id);
  if (!progress || !progress->ready) {
    throw std::logic_error("Collector::Finish: job " + id + " is not ready to rank");
  }
  const Job& job = jobs_.at(id);
  const PlanRounds& report = *job.report;
  // Planning order: round, then candidate id (the map's order). Only the reported rounds:
  // results of a round a restarted candidates service never reached do not belong.
  std::vector<planner::Evaluation> evaluations;
  for (const auto& [key, e] : job.results) {
    if (key.first <= static_cast<int>(report.rounds.size())) evaluations.push_back(e);
  }
  planner::PlanStats stats = planner::SumRounds(report.rounds);
  stats.greedy_stopped = report.greedy_stopped;
  stats.budget_reached = report.budget_reached;
  planner::PlanResult ranked = planner::RankAndCluster(std::move(evaluations), std::move(stats), job.config);
  if (job.config.refine.top == 0) return ranked;
  const std::vector<planner::RefineTask> tasks = planner::RefineTasks(ranked, job.config);
  if (tasks.size() != report.refine_tasks) {
    throw std::runtime_error("the candidates service refined " + std::to_string(report.refine_tasks) +
                             " grasps, the ranker's ranking has " + std::to_string(tasks.size()) + " to refine");
  }
  std::vector<planner::Refinement> refined;
  refined.reserve(tasks.size());
  for (const planner::RefineTask& t : tasks) {
    const auto r = job.refinements.find({report.planned_rounds + 1, t.grasp});
    if (r == job.refinements.end()) throw std::logic_error("Collector::Finish: the refinement of a grasp is missing");
    if (const auto problem = planner::RefinementProblem(t, r->second, job.config)) {
      throw std::runtime_error("the refinement of grasp " + std::to_string(t.grasp) + " " + *problem);
    }
    refined.push_back(r->second);
  }
  planner::MergeRefinements(ranked, tasks, refined, job.config);
  return ranked;
}

}  // namespace dtgrasp::pipeline
