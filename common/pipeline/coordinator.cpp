#include "pipeline/coordinator.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <utility>

namespace dtgrasp::pipeline {

Coordinator::Coordinator(const dispatch::DispatchConfig& config) : dispatcher_(config) {}

void Coordinator::StartJob(const std::string& id, superquadric::DecompositionTree tree,
                           planner::PlannerConfig config, const hand::GraspSettings& settings, dispatch::Time now) {
  if (HasJob(id)) throw std::logic_error("Coordinator::StartJob: job " + id + " is already running");
  auto job = std::make_unique<Job>();
  job->tree = std::move(tree);
  job->config = std::move(config);
  job->rounds_config = planner::RoundsConfig(job->config);
  job->planning = std::make_unique<planner::Planning>(job->tree, job->rounds_config, settings);
  const std::string failed = Advance(id, *job, now);
  if (!failed.empty()) {
    dispatcher_.CancelJob(id);
    throw planner::CandidateLimitError(failed);
  }
  jobs_.emplace(id, std::move(job));
}

bool Coordinator::CancelJob(const std::string& id) {
  dispatcher_.CancelJob(id);
  return jobs_.erase(id) > 0;
}

bool Coordinator::RemoveJob(const std::string& id) { return CancelJob(id); }

std::vector<std::string> Coordinator::Jobs() const {
  std::vector<std::string> ids;
  for (const auto& [id, job] : jobs_) ids.push_back(id);
  return ids;
}

std::string Coordinator::Advance(const std::string& id, Job& job, dispatch::Time now) {
  for (;;) {
    while (!job.rounds.empty() && job.rounds.begin()->second.complete()) {
      Round& r = job.rounds.begin()->second;
      std::vector<sim::EvalResult> results;
      results.reserve(r.results.size());
      for (std::optional<sim::EvalResult>& result : r.results) results.push_back(std::move(*result));
      const double seconds = std::chrono::duration<double>(now - job.since).count();
      job.planning->CompleteRound(std::move(r.round), std::move(results), seconds);
      job.rounds.erase(job.rounds.begin());
      job.since = now;
    }
    if (job.planning->done()) {
      if (job.config.refine.top > 0 && !job.refining) StartRefining(id, job, now);
      return "";
    }
    if (!job.rounds.empty() && !job.planning->takes_ahead()) return "";  // greedy: its results decide
    std::optional<planner::Round> next;
    try {
      next = job.planning->NextRound();
    } catch (const planner::CandidateLimitError& e) {
      return e.what();
    }
    if (!next) return "";  // every round is queued
    const auto round_id = static_cast<dispatch::RoundId>(next->index + 1);
    if (job.rounds.empty()) job.since = now;
    Round& r = job.rounds[round_id];
    r.round = std::move(*next);
    const std::vector<planner::Candidate>& candidates = r.round.candidates;
    for (std::size_t i = 0; i < candidates.size(); ++i) r.item_of.emplace(candidates[i].id, i);
    r.results.assign(candidates.size(), std::nullopt);
    r.sent.assign(candidates.size(), false);
    dispatcher_.AddRound(id, round_id, static_cast<std::uint32_t>(candidates.size()), now);
    // A round of no candidates has its results in at once: it completes in its turn.
  }
}

void Coordinator::StartRefining(const std::string& id, Job& job, dispatch::Time now) {
  Refining& refining = job.refining.emplace();
  // The ranking the ranker and Plan make of the same evaluations (no volumes: the tasks
  // do not depend on them).
  const planner::PlanResult ranked = planner::RankAndCluster(job.planning->evaluations(), job.planning->stats(), job.config);
  refining.tasks = planner::RefineTasks(ranked, job.config);
  if (refining.tasks.empty()) return;
  refining.round = static_cast<dispatch::RoundId>(job.planning->planned_rounds() + 1);
  refining.sent.assign(refining.tasks.size(), false);
  std::size_t weight = 1;
  for (const planner::RefineTask& t : refining.tasks) weight = std::max(weight, t.budget);
  dispatcher_.AddRound(id, refining.round, static_cast<std::uint32_t>(refining.tasks.size()), now,
                       dispatch::RoundShape{1, std::min<std::size_t>(weight, 100000)});
}

std::vector<WorkBatch> Coordinator::Assign(dispatch::Time now) {
  std::vector<WorkBatch> out;
  for (dispatch::Assignment& a : dispatcher_.Assign(now)) {
    Job& job = *jobs_.at(a.job);
    if (job.refining && a.round == job.refining->round) {
      Refining& refining = *job.refining;
      WorkBatch batch;
      batch.level = 0;
      for (dispatch::ItemIndex i : a.items) {
        batch.refinements.push_back(refining.tasks.at(i));
        if (!refining.sent[i]) {
          refining.sent[i] = true;
          ++refining.dispatched;
        }
      }
      batch.assignment = std::move(a);
      out.push_back(std::move(batch));
      continue;
    }
    Round& r = job.rounds.at(a.round);
    WorkBatch batch;
    batch.level = r.round.level.level;
    batch.candidates.reserve(a.items.size());
    for (dispatch::ItemIndex i : a.items) {
      batch.candidates.push_back(r.round.candidates.at(i));
      if (!r.sent[i]) {
        r.sent[i] = true;
        ++r.dispatched;
      }
    }
    batch.assignment = std::move(a);
    out.push_back(std::move(batch));
  }
  return out;
}

ResultsOutcome Coordinator::OnResults(const dispatch::WorkerId& worker, const std::string& id,
                                      dispatch::RoundId round, dispatch::BatchId batch, dispatch::Epoch epoch,
                                      const std::vector<planner::Evaluation>& results, dispatch::Time now) {
  ResultsOutcome out;
  const auto reject = [&](const std::string& problem) {
    ++out.rejected;
    if (out.problem.empty()) out.problem = problem;
  };
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second->rounds.count(round) == 0) {
    for (std::size_t i = 0; i < results.size(); ++i) {
      reject(it == jobs_.end()
                 ? "unknown job " + id
                 : "job " + id + ": round " + std::to_string(round) + " is not a round in progress");
    }
    return out;
  }
  Job& job = *it->second;
  Round& r = job.rounds.at(round);
  for (const planner::Evaluation& e : results) {
    const auto item = r.item_of.find(e.candidate.id);
    if (item == r.item_of.end()) {
      reject("job " + id + " round " + std::to_string(round) + " has no candidate " + e.candidate.id.ToString());
      continue;
    }
    const dispatch::ResultOutcome o = dispatcher_.OnResult(
        worker, id, round, batch, epoch, static_cast<dispatch::ItemIndex>(item->second), now);
    switch (o.status) {
      case dispatch::ResultStatus::kNew:
        ++out.new_results;
        r.results[item->second] = e.result;
        ++r.done;
        break;
      case dispatch::ResultStatus::kDuplicate:
        ++out.duplicates;
        break;
      default:
        reject("job " + id + " round " + std::to_string(round) + " batch " + std::to_string(batch) + ": " +
               dispatch::ToString(o.status) + " for candidate " + e.candidate.id.ToString());
        break;
    }
  }
  if (out.new_results > 0 && r.complete()) {  // `r` may be gone after Advance
    const std::size_t before = job.planning->stats().levels.size();
    const bool had_refining = job.refining.has_value();
    out.failed = Advance(id, job, now);
    if (!out.failed.empty()) {
      CancelJob(id);
      return out;
    }
    out.rounds_completed = job.planning->stats().levels.size() - before;
    out.refine_tasks = !had_refining && job.refining ? job.refining->tasks.size() : 0;
    out.job_complete = job.complete();
  }
  return out;
}

ResultsOutcome Coordinator::OnRefinements(const dispatch::WorkerId& worker, const std::string& id,
                                          dispatch::RoundId round, dispatch::BatchId batch, dispatch::Epoch epoch,
                                          const std::vector<RefineResult>& refinements, dispatch::Time now) {
  ResultsOutcome out;
  const auto reject = [&](const std::string& problem) {
    ++out.rejected;
    if (out.problem.empty()) out.problem = problem;
  };
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || !it->second->refining || it->second->refining->tasks.empty() ||
      it->second->refining->round != round) {
    for (std::size_t i = 0; i < refinements.size(); ++i) {
      reject(it == jobs_.end() ? "unknown job " + id
                               : "job " + id + ": round " + std::to_string(round) + " is not its refinement round");
    }
    return out;
  }
  Job& job = *it->second;
  Refining& refining = *job.refining;
  const std::string where = "job " + id + " refinement round " + std::to_string(round);
  for (const RefineResult& r : refinements) {
    if (r.grasp >= refining.tasks.size()) {
      reject(where + " has no grasp " + std::to_string(r.grasp));
      continue;
    }
    if (const auto problem = planner::RefinementProblem(refining.tasks[r.grasp], r.refinement, job.config)) {
      reject(where + ": grasp " + std::to_string(r.grasp) + " " + *problem);
      continue;
    }
    const dispatch::ResultOutcome o = dispatcher_.OnResult(worker, id, round, batch, epoch,
                                                           static_cast<dispatch::ItemIndex>(r.grasp), now);
    switch (o.status) {
      case dispatch::ResultStatus::kNew:
        ++out.new_results;  // the ranker keeps the refinement; here it only completes the job
        ++refining.done;
        break;
      case dispatch::ResultStatus::kDuplicate:
        ++out.duplicates;
        break;
      default:
        reject(where + " batch " + std::to_string(batch) + ": " + dispatch::ToString(o.status) + " for grasp " +
               std::to_string(r.grasp));
        break;
    }
  }
  out.job_complete = out.new_results > 0 && job.complete();
  return out;
}

std::optional<PlanRounds> Coordinator::Report(const std::string& id) const {
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  const Job& job = *it->second;
  PlanRounds r;
  r.job_id = id;
  const planner::PlanStats& stats = job.planning->stats();
  r.rounds = stats.levels;
  r.planned_rounds = job.planning->planned_rounds();
  r.complete = job.complete();
  r.greedy_stopped = stats.greedy_stopped;
  r.budget_reached = stats.budget_reached;
  for (const auto& [round_id, round] : job.rounds) {
    if (r.current.round != 0) {
      r.generated_ahead += round.results.size();
      continue;
    }
    r.current.round = static_cast<int>(round_id);
    r.current.level = round.round.level.level;
    r.current.generated = round.results.size();
    r.current.dispatched = round.dispatched;
    r.current.done = round.done;
  }
  if (job.refining) {
    r.refine_tasks = job.refining->tasks.size();
    r.refine_dispatched = job.refining->dispatched;
    r.refine_done = job.refining->done;
  }
  return r;
}

}  // namespace dtgrasp::pipeline
