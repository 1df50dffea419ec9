#include "pipeline/coordinator.h"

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
  job->planning = std::make_unique<planner::Planning>(job->tree, job->config, settings);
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
    if (job.round) {
      if (job.done < job.results.size()) return "";  // results still due
      std::vector<sim::EvalResult> results;
      results.reserve(job.results.size());
      for (std::optional<sim::EvalResult>& r : job.results) results.push_back(std::move(*r));
      const double seconds = std::chrono::duration<double>(now - job.started).count();
      job.planning->CompleteRound(std::move(*job.round), std::move(results), seconds);
      job.round.reset();
      job.item_of.clear();
      job.results.clear();
      job.sent.clear();
      job.dispatched = 0;
      job.done = 0;
    }
    if (job.planning->done()) return "";
    try {
      job.round = job.planning->NextRound();
    } catch (const planner::CandidateLimitError& e) {
      return e.what();
    }
    const planner::Round& round = *job.round;
    for (std::size_t i = 0; i < round.candidates.size(); ++i) job.item_of.emplace(round.candidates[i].id, i);
    job.results.assign(round.candidates.size(), std::nullopt);
    job.sent.assign(round.candidates.size(), false);
    job.started = now;
    dispatcher_.AddRound(id, static_cast<dispatch::RoundId>(round.index + 1),
                         static_cast<std::uint32_t>(round.candidates.size()), now);
    // A round of no candidates is complete at once: go on to the next.
  }
}

std::vector<WorkBatch> Coordinator::Assign(dispatch::Time now) {
  std::vector<WorkBatch> out;
  for (dispatch::Assignment& a : dispatcher_.Assign(now)) {
    Job& job = *jobs_.at(a.job);
    WorkBatch batch;
    batch.level = job.round->level.level;
    batch.candidates.reserve(a.items.size());
    for (dispatch::ItemIndex i : a.items) {
      batch.candidates.push_back(job.round->candidates.at(i));
      if (!job.sent[i]) {
        job.sent[i] = true;
        ++job.dispatched;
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
  if (it == jobs_.end() || !it->second->round ||
      static_cast<dispatch::RoundId>(it->second->round->index + 1) != round) {
    for (std::size_t i = 0; i < results.size(); ++i) {
      reject(it == jobs_.end() ? "unknown job " + id : "job " + id + ": round " + std::to_string(round) +
                                                           " is not the round in progress");
    }
    return out;
  }
  Job& job = *it->second;
  for (const planner::Evaluation& e : results) {
    const auto item = job.item_of.find(e.candidate.id);
    if (item == job.item_of.end()) {
      reject("job " + id + " round " + std::to_string(round) + " has no candidate " + e.candidate.id.ToString());
      continue;
    }
    const dispatch::ResultOutcome r = dispatcher_.OnResult(
        worker, id, round, batch, epoch, static_cast<dispatch::ItemIndex>(item->second), now);
    switch (r.status) {
      case dispatch::ResultStatus::kNew:
        ++out.new_results;
        job.results[item->second] = e.result;
        ++job.done;
        break;
      case dispatch::ResultStatus::kDuplicate:
        ++out.duplicates;
        break;
      default:
        reject("job " + id + " round " + std::to_string(round) + " batch " + std::to_string(batch) + ": " +
               dispatch::ToString(r.status) + " for candidate " + e.candidate.id.ToString());
        break;
    }
  }
  if (job.done == job.results.size()) {
    out.round_complete = true;
    out.failed = Advance(id, job, now);
    if (!out.failed.empty()) {
      CancelJob(id);
      return out;
    }
    out.job_complete = job.planning->done();
  }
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
  r.complete = job.planning->done();
  r.greedy_stopped = stats.greedy_stopped;
  r.budget_reached = stats.budget_reached;
  if (job.round) {
    r.current.round = job.round->index + 1;
    r.current.level = job.round->level.level;
    r.current.generated = job.results.size();
    r.current.dispatched = job.dispatched;
    r.current.done = job.done;
  }
  return r;
}

}  // namespace dtgrasp::pipeline
