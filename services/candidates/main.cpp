// dtgrasp-candidates [--batch-size N] [--deadline S] [--deadline-per-candidate S]
//                    [--worker-timeout S] [--domain N]
//
// The planner's rounds for every job, dispatched to the sim workers (pipeline::Coordinator:
// planner::Planning wired to dispatch::Dispatcher). A job starts when both its request
// and its tree are in. Workers pull: a worker's WorkerStatus (its slots) gives it credit,
// and its batches go to its own partition (worker-<id>) once a reader there is matched.
// A worker whose liveliness is lost, or that stays silent, or a batch past its deadline:
// the batch goes to another worker. Results are counted once per candidate. In greedy
// mode, when a round completes the decision is taken and the next round dispatched; in
// the other modes every round is dispatched at the start (one after the other: the
// workers never wait for a round's last results), and rounds complete in planning order.
// With refinement (PlanParams.refine_top), once the last round is complete the best
// grasps' refinement tasks go out as one more round, one task a batch. After each
// change the job's PlanRounds is published for the ranker and monitors. A cancel
// (JobControl) or another service's FAILED stops the job; a replay (JobControl, from a
// ranker that lost results) plans it again from its first round.

#include <CLI/CLI.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "dispatch/dispatcher.h"
#include "hand/hand_model.h"
#include "environments.h"
#include "messages/environment.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/tree.h"
#include "messages/work.h"
#include "pipeline/coordinator.h"
#include "service.h"
#include "status.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"

namespace dtgrasp {
namespace {

constexpr std::string_view kName = "candidates";
using Clock = dispatch::Clock;

struct Options {
  dispatch::DispatchConfig dispatch;
  double deadline = 5.0;
  double deadline_per_candidate = 0.5;
  double worker_timeout = 10.0;
  int domain = -1;
};

dispatch::Duration Seconds(double s) {
  return std::chrono::duration_cast<dispatch::Duration>(std::chrono::duration<double>(s));
}

class Candidates {
 public:
  Candidates(const Options& options, const transport::Participant& participant)
      : participant_(participant),
        topics_(participant),
        coordinator_(options.dispatch),
        requests_(participant, topics_.job_request, transport::qos::Jobs()),
        trees_(participant, topics_.tree, transport::qos::State()),
        workers_(participant, topics_.worker_status, transport::qos::Heartbeat()),
        results_(participant, topics_.sim_results, transport::qos::Results()),
        control_(participant, topics_.job_control, transport::qos::State()),
        statuses_(participant, topics_.job_status, transport::qos::StatusReader()),
        rounds_(participant, topics_.rounds, transport::qos::State()),
        status_(participant, topics_.job_status, transport::qos::Status()),
        environments_(kName, participant, topics_) {}

  void AttachTo(transport::Waitset& waitset) {
    waitset.Attach(requests_);
    waitset.Attach(trees_);
    waitset.Attach(workers_);
    waitset.Attach(results_);
    waitset.Attach(control_);
    waitset.Attach(statuses_);
    environments_.AttachTo(waitset);
  }

  void Drain(Clock::time_point now) {
    environments_.Drain();
    TakeRequests();
    TakeTrees();
    StartReady(now);
    TakeWorkers(now);
    TakeResults(now);
    TakeControl(now);
  }

  /// Takes back what is due and hands out batches; returns the time until the next
  /// deadline (at most 1 s).
  Clock::duration Dispatch(Clock::time_point now) {
    for (const dispatch::Event& e : coordinator_.Expire(now)) service::Log(kName, e.job, dispatch::ToString(e));
    for (pipeline::WorkBatch& b : coordinator_.Assign(now)) {
      const dispatch::Assignment& a = b.assignment;
      messages::WorkAssignment work;
      work.worker_id = a.worker;
      work.job_id = a.job;
      work.round = static_cast<int>(a.round);
      work.level = b.level;
      work.batch_id = a.batch;
      work.epoch = a.epoch;
      work.deadline_ms = static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(a.deadline - now).count());
      work.candidates = std::move(b.candidates);
      work.refinements = std::move(b.refinements);
      try {
        Writer(a.worker).Write(messages::WorkAssignmentOut(work).sample());
      } catch (const std::exception& e) {  // e.g. a worker that stopped reading: the deadline reassigns
        service::Log(kName, a.job, "batch " + std::to_string(a.batch) + " to " + a.worker + " not sent: " + e.what());
      }
      if (a.epoch > 1) {
        service::Log(kName, a.job, "batch " + std::to_string(a.batch) + " reassigned to " + a.worker + " (epoch " +
                                       std::to_string(a.epoch) + ")");
      }
    }
    const auto next = coordinator_.NextDeadline();
    const auto wait = next ? *next - now : dispatch::Duration(std::chrono::seconds(1));
    return std::clamp<Clock::duration>(wait, Clock::duration::zero(), std::chrono::seconds(1));
  }

 private:
  // What a job was started with, kept until its status is final (for a replay).
  struct Plan {
    superquadric::DecompositionTree tree;
    planner::PlannerConfig config;  // with the job's environment: culling as plan does
    hand::GraspSettings settings;
  };
  struct Pending {
    std::optional<messages::Job> job;
    std::optional<messages::TreeMessage> tree;
  };

  void TakeRequests() {
    for (auto loan = requests_.Take(1); !loan.empty(); loan = requests_.Take(1)) {
      if (!loan.info(0).valid_data) continue;
      const std::string id(transport::GetString(loan[0].job_id));
      if (finished_.count(id) > 0 || coordinator_.HasJob(id)) continue;
      // Every request comes twice (the submitter's and the decomposer's republication).
      if (const auto it = pending_.find(id);
          it != pending_.end() && it->second.job && it->second.job->stamp_us == loan[0].stamp_us) {
        continue;
      }
      try {
        messages::Job job = messages::DecodeJobRequest(loan[0]);
        job.mesh = {};  // the workers simulate; the plan needs the tree and the config only
        pending_[id].job = std::move(job);
      } catch (const std::exception&) {
        // The decomposer fails it with the reason.
      }
    }
  }

  void TakeTrees() {
    for (auto loan = trees_.Take(1); !loan.empty(); loan = trees_.Take(1)) {
      if (!loan.info(0).valid_data) continue;
      const std::string id(transport::GetString(loan[0].job_id));
      if (finished_.count(id) > 0 || coordinator_.HasJob(id)) continue;
      try {
        pending_[id].tree = messages::DecodeTree(loan[0]);
      } catch (const std::exception& e) {
        Fail(id, std::string("bad tree: ") + e.what());
      }
    }
  }

  void StartReady(Clock::time_point now) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (!it->second.job || !it->second.tree) {
        ++it;
        continue;
      }
      // A job with obstacles waits for its environment (the decomposer accepted it
      // holding it, so it comes); one that cannot serve the job fails it.
      const messages::Environment* env = nullptr;
      if (!it->second.job->environment_id.empty()) {
        std::string problem;
        env = environments_.For(*it->second.job, &problem);
        if (env == nullptr && problem.empty()) {
          ++it;
          continue;
        }
        if (env == nullptr) {
          const std::string id = it->first;
          it = pending_.erase(it);
          Fail(id, problem);
          continue;
        }
      }
      const std::string id = it->first;
      Pending p = std::move(it->second);
      it = pending_.erase(it);
      try {
        const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath(p.job->hand)));
        planner::PlannerConfig config = p.job->config;
        if (env != nullptr) {
          messages::UseJobEnvironment(config, *p.job, *env, hand, planner::SimulationRegion(*hand, p.tree->tree, config));
        }
        Plan& plan = plans_[id];
        plan = Plan{std::move(p.tree->tree), std::move(config), hand->settings()};
        coordinator_.StartJob(id, plan.tree, plan.config, plan.settings, now);
      } catch (const std::exception& e) {
        Fail(id, e.what());
        continue;
      }
      const auto report = coordinator_.Report(id);
      service::Log(kName, id, "planning: " + std::to_string(report->planned_rounds) + " rounds at most");
      PublishRounds(id);
      if (report->complete) Finished(id);
    }
  }

  void TakeWorkers(Clock::time_point now) {
    for (auto loan = workers_.Take(16); !loan.empty(); loan = workers_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        const std::string id(transport::GetString(loan[i].worker_id));
        const dds_sample_info_t& info = loan.info(i);
        if (!info.valid_data) {
          const bool gone = info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED;
          const auto events = gone ? coordinator_.WorkerGone(id) : coordinator_.WorkerLost(id);
          for (const dispatch::Event& e : events) service::Log(kName, e.job, dispatch::ToString(e));
          if (gone) writers_.erase(id);
          continue;
        }
        try {
          const messages::WorkerStatus status = messages::DecodeWorkerStatus(loan[i]);
          if (status.state == messages::WorkerState::kStopping) continue;
          // Credit only once its partition's reader is matched: a batch written before
          // would be lost (volatile) and wait for its deadline.
          if (Writer(id).MatchedReaders() == 0) continue;
          if (coordinator_.WorkerStatus(id, static_cast<std::uint32_t>(status.slots), now)) {
            service::Log(kName, "", "worker " + id + " joined (" + std::to_string(status.slots) + " slots, pid " +
                                        std::to_string(status.pid) + " on " + status.host + ")");
          }
        } catch (const std::exception& e) {
          service::Log(kName, "", "worker status from " + id + " ignored: " + e.what());
        }
      }
    }
  }

  void TakeResults(Clock::time_point now) {
    for (auto loan = results_.Take(8); !loan.empty(); loan = results_.Take(8)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        messages::SimResults r;
        try {
          r = messages::DecodeSimResults(loan[i]);
        } catch (const std::exception& e) {
          service::Log(kName, std::string(transport::GetString(loan[i].job_id)),
                       std::string("results ignored: ") + e.what());
          continue;
        }
        if (!coordinator_.HasJob(r.job_id)) continue;  // finished, cancelled, or from before a restart
        const bool was_lost = Lost(r.worker_id);
        const auto round = static_cast<dispatch::RoundId>(r.round);
        const pipeline::ResultsOutcome o =
            r.refinements.empty()
                ? coordinator_.OnResults(r.worker_id, r.job_id, round, r.batch_id, r.epoch, r.results, now)
                : coordinator_.OnRefinements(r.worker_id, r.job_id, round, r.batch_id, r.epoch, r.refinements, now);
        // A lost worker's results re-admit it (dispatch/dispatcher.h) before its next status
        // would: say so, as for a status.
        if (was_lost && !Lost(r.worker_id)) {
          service::Log(kName, "", "worker " + r.worker_id + " joined (heard from its results)");
        }
        if (o.rejected > 0) service::Log(kName, r.job_id, std::to_string(o.rejected) + " results refused: " + o.problem);
        if (!o.failed.empty()) {
          Fail(r.job_id, o.failed);
          continue;
        }
        if (o.rounds_completed > 0) {
          const auto report = coordinator_.Report(r.job_id);
          for (std::size_t k = report->rounds.size() - o.rounds_completed; k < report->rounds.size(); ++k) {
            const planner::LevelStats& l = report->rounds[k];
            service::Log(kName, r.job_id,
                         "level " + std::to_string(l.level) + " done: " + std::to_string(l.simulated) +
                             " simulated, " + std::to_string(l.stable) + " stable");
          }
          if (o.refine_tasks > 0) {
            service::Log(kName, r.job_id, "refining the best " + std::to_string(o.refine_tasks) + " grasps");
          }
          PublishRounds(r.job_id);
          if (o.job_complete) Finished(r.job_id);
        } else if (o.job_complete) {
          PublishRounds(r.job_id);
          Finished(r.job_id);
        } else if (Clock::now() - last_rounds_[r.job_id] > std::chrono::milliseconds(500)) {
          PublishRounds(r.job_id);
        }
      }
    }
  }

  // The ranker lost results (it was restarted): plan the job again from its first round.
  // Results are deterministic, so it ends with the same grasps; duplicates are harmless.
  void Replay(const messages::JobControl& control, Clock::time_point now) {
    const std::string& id = control.job_id;
    auto& last = replayed_[id];
    if (last == control.stamp_us) return;  // the same request again
    last = control.stamp_us;
    const auto plan = plans_.find(id);
    if (plan == plans_.end()) {
      service::Log(kName, id, "replay ignored: the job is not known or is final");
      return;
    }
    coordinator_.CancelJob(id);
    finished_.erase(id);
    try {
      coordinator_.StartJob(id, plan->second.tree, plan->second.config, plan->second.settings, now);
    } catch (const std::exception& e) {
      Fail(id, e.what());
      return;
    }
    service::Log(kName, id, "replaying from round 1: " + control.reason);
    PublishRounds(id);
  }

  void TakeControl(Clock::time_point now) {
    for (auto loan = control_.Take(4); !loan.empty(); loan = control_.Take(4)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        messages::JobControl control;
        try {
          control = messages::DecodeJobControl(loan[i]);
        } catch (const std::exception& e) {
          service::Log(kName, std::string(transport::GetString(loan[i].job_id)), std::string("control ignored: ") + e.what());
          continue;
        }
        const std::string& id = control.job_id;
        if (control.command == messages::JobCommand::kReplay) {
          Replay(control, now);
          continue;
        }
        if (finished_.count(id) > 0 && !coordinator_.HasJob(id)) continue;
        pending_.erase(id);
        plans_.erase(id);
        coordinator_.CancelJob(id);
        finished_.insert(id);
        service::PublishStatus(status_, id, messages::JobState::kCancelled, "cancelled: " + control.reason);
        service::Log(kName, id, "cancelled");
      }
    }
    for (auto loan = statuses_.Take(16); !loan.empty(); loan = statuses_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data || !messages::Final(loan[i].state)) continue;
        const std::string id(transport::GetString(loan[i].job_id));
        plans_.erase(id);  // final: no replay can come
        if (loan[i].state == dtgrasp_msg_JOB_DONE) continue;
        pending_.erase(id);
        if (coordinator_.CancelJob(id)) service::Log(kName, id, "stopped: the job failed elsewhere");
        finished_.insert(id);
      }
    }
  }

  bool Lost(const std::string& worker) const {
    for (const dispatch::WorkerInfo& w : coordinator_.dispatcher().Workers()) {
      if (w.worker == worker) return w.state == dispatch::WorkerState::kLost;
    }
    return false;
  }

  transport::Writer<dtgrasp_msg_WorkAssignment>& Writer(const std::string& worker) {
    auto& w = writers_[worker];
    if (!w) {
      w = std::make_unique<transport::Writer<dtgrasp_msg_WorkAssignment>>(
          participant_, topics_.work_assignment, transport::qos::Work(), transport::WorkerPartition(worker));
    }
    return *w;
  }

  void PublishRounds(const std::string& id) {
    auto report = coordinator_.Report(id);
    if (!report) return;
    report->stamp_us = service::NowMicros();
    rounds_.Write(messages::PlanRoundsOut(*report).sample());
    last_rounds_[id] = Clock::now();
  }

  void Finished(const std::string& id) {
    const auto report = coordinator_.Report(id);
    service::Log(kName, id, std::string("plan complete: ") + std::to_string(report->rounds.size()) + " rounds" +
                                (report->greedy_stopped ? ", greedy stopped" : "") +
                                (report->budget_reached ? ", budget reached" : "") +
                                (report->refine_tasks > 0 ? ", " + std::to_string(report->refine_tasks) + " grasps refined"
                                                          : ""));
    coordinator_.RemoveJob(id);
    finished_.insert(id);
    last_rounds_.erase(id);
    // plans_ keeps the job until its status is final: the ranker may still ask a replay.
  }


  void Fail(const std::string& id, const std::string& message) {
    service::Log(kName, id, "failed: " + message);
    pending_.erase(id);
    plans_.erase(id);
    coordinator_.CancelJob(id);
    finished_.insert(id);
    service::PublishStatus(status_, id, messages::JobState::kFailed, message);
  }

  const transport::Participant& participant_;
  service::Topics topics_;
  pipeline::Coordinator coordinator_;
  transport::Reader<dtgrasp_msg_JobRequest> requests_;
  transport::Reader<dtgrasp_msg_DecompositionTree> trees_;
  transport::Reader<dtgrasp_msg_WorkerStatus> workers_;
  transport::Reader<dtgrasp_msg_SimResults> results_;
  transport::Reader<dtgrasp_msg_JobControl> control_;
  transport::Reader<dtgrasp_msg_JobStatus> statuses_;
  transport::Writer<dtgrasp_msg_PlanRounds> rounds_;
  transport::Writer<dtgrasp_msg_JobStatus> status_;
  service::EnvironmentStore environments_;
  std::map<std::string, std::unique_ptr<transport::Writer<dtgrasp_msg_WorkAssignment>>> writers_;
  std::map<std::string, Pending> pending_;
  std::map<std::string, Plan> plans_;
  std::map<std::string, std::int64_t> replayed_;  // stamp of the last replay handled
  std::set<std::string> finished_;
  std::map<std::string, Clock::time_point> last_rounds_;
};

}  // namespace
}  // namespace dtgrasp

int main(int argc, char** argv) {
  using namespace dtgrasp;
  service::StopSignal stop;
  Options options;
  CLI::App app{"dtgrasp-candidates: plans each job's rounds and dispatches them to the sim workers",
               "dtgrasp-candidates"};
  app.add_option("--batch-size", options.dispatch.batch_size, "Candidates per batch")->check(CLI::Range(1, 10000));
  app.add_option("--deadline", options.deadline, "Seconds a batch may take, plus --deadline-per-candidate each")
      ->check(CLI::Range(0.001, 86400.0));
  app.add_option("--deadline-per-candidate", options.deadline_per_candidate, "Seconds per candidate of a batch")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--worker-timeout", options.worker_timeout,
                 "Seconds without a status or result after which a worker is lost")
      ->check(CLI::Range(0.001, 86400.0));
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)")->check(CLI::Range(0, 230));
  CLI11_PARSE(app, argc, argv);
  options.dispatch.deadline_base = Seconds(options.deadline);
  options.dispatch.deadline_per_item = Seconds(options.deadline_per_candidate);
  options.dispatch.worker_timeout = Seconds(options.worker_timeout);
  return service::Run(kName, [&] {
    options.dispatch.Validate();
    service::Loop loop(kName, stop, options.domain);
    Candidates candidates(options, loop.participant());
    candidates.AttachTo(loop.waitset());
    loop.Started();
    Clock::duration wait = std::chrono::seconds(1);
    while (loop.Wait(wait)) {
      const auto now = Clock::now();
      candidates.Drain(now);
      wait = candidates.Dispatch(now);
    }
    return 0;
  });
}
