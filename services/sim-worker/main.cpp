// dtgrasp-sim-worker [--id ID] [--slots N] [--threads N] [--domain N] [--max-jobs N]
//
// Simulates batches of candidate grasps. Keeps each job's request (mesh, hand, planner
// config) from the request topic, which is transient-local, so a worker started late
// joins a running job; reads the WorkAssignments of its own partition (worker-<id>),
// evaluates each batch with planner::EvaluateCandidate on the original mesh (one model
// per job; a batch's candidates on --threads threads, each with its own SimData, the
// results the same for any number) and publishes the SimResults. A batch of the
// refinement round carries a refinement task instead, run with planner::RunRefineTask;
// a task's simulations follow one another, so the job's refinement batches held at once
// run side by side, one a thread (as many as --threads). Announces
// itself on WorkerStatus about every 250 ms (slots = batches it holds at once) and
// disposes its status on a clean exit. A candidate whose simulation throws (a request
// the hand cannot do) fails the job with a JobStatus naming it. A job that names an
// environment runs once that Environment (with the job's hash) is held: the hand stops at
// its obstacles and final poses are checked against it, as in `dtgrasp plan`.

#include <unistd.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "hand/hand_model.h"
#include "environments.h"
#include "messages/environment.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/work.h"
#include "planner/planner.h"
#include "planner/worker_pool.h"
#include "service.h"
#include "status.h"
#include "sim/sim.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"

namespace dtgrasp {
namespace {

constexpr std::string_view kName = "sim-worker";
using Clock = std::chrono::steady_clock;
constexpr auto kHeartbeat = std::chrono::milliseconds(250);

struct Options {
  std::string id;
  int slots = 2;
  int threads = 1;  // simulation threads per batch
  int domain = -1;
  // Requests kept at most: the request topic's own instance limit (qos::Jobs()), so a
  // burst of jobs is never dropped here; finished jobs are forgotten as their status or
  // the disposal of their request comes.
  std::size_t max_jobs = transport::qos::kMaxQueuedRequests;
};

std::string HostName() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return host;
}

class SimWorker {
 public:
  SimWorker(const Options& options, const transport::Participant& participant)
      : options_(options),
        topics_(participant),
        requests_(participant, topics_.job_request, transport::qos::Jobs()),
        statuses_(participant, topics_.job_status, transport::qos::StatusReader()),
        work_(participant, topics_.work_assignment, transport::qos::Work(), transport::WorkerPartition(options.id)),
        results_(participant, topics_.sim_results, transport::qos::Results()),
        heartbeat_(participant, topics_.worker_status, transport::qos::Heartbeat()),
        failures_(participant, topics_.job_status, transport::qos::Status()),
        environments_(kName, participant, topics_) {
    status_.worker_id = options.id;
    status_.host = HostName();
    status_.pid = static_cast<std::int32_t>(getpid());
    status_.slots = options.slots;
    status_.threads = options.threads;
    status_.started_us = service::NowMicros();
  }

  void AttachTo(transport::Waitset& waitset) {
    waitset.Attach(requests_);
    waitset.Attach(statuses_);
    waitset.Attach(work_);
    environments_.AttachTo(waitset);
  }

  void Drain() {
    environments_.Drain();
    for (auto loan = requests_.Take(1); !loan.empty(); loan = requests_.Take(1)) {
      const std::string id(transport::GetString(loan[0].job_id));
      if (!loan.info(0).valid_data) {
        if (loan.info(0).instance_state == DDS_IST_NOT_ALIVE_DISPOSED) Forget(id, "request disposed");
        continue;
      }
      // Every request comes twice (the submitter's and the decomposer's republication):
      // decode (copy and check the mesh) once.
      if (const auto it = jobs_.find(id); it != jobs_.end() && it->second.stamp_us == loan[0].stamp_us) continue;
      try {
        messages::Job job = messages::DecodeJobRequest(loan[0]);
        if (jobs_.count(id) == 0) order_.push_back(id);
        jobs_[id] = std::move(job);
        while (jobs_.size() > options_.max_jobs) Forget(order_.front(), "too many jobs held");
      } catch (const std::exception& e) {
        service::Log(kName, id, std::string("request ignored: ") + e.what());  // the decomposer fails it
      }
    }
    for (auto loan = statuses_.Take(16); !loan.empty(); loan = statuses_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        if (messages::Final(loan[i].state)) {
          Forget(std::string(transport::GetString(loan[i].job_id)), "job finished");
        }
      }
    }
    for (auto loan = work_.Take(8); !loan.empty(); loan = work_.Take(8)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        try {
          messages::WorkAssignment work = messages::DecodeWorkAssignment(loan[i]);
          if (work.worker_id != options_.id) continue;  // not ours (a misaddressed sample)
          queue_.push_back({std::move(work), Clock::now()});
        } catch (const std::exception& e) {
          service::Log(kName, std::string(transport::GetString(loan[i].job_id)), std::string("batch ignored: ") + e.what());
        }
      }
    }
  }

  /// Runs one batch whose job (and its environment) is known; false when none can run now.
  bool Step() {
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      const auto job = jobs_.find(it->work.job_id);
      if (job != jobs_.end() && !job->second.environment_id.empty()) {
        std::string problem;
        if (EnvironmentOf(job->second, &problem) == nullptr) {
          if (problem.empty()) continue;  // not come yet
          const std::string id = it->work.job_id;
          service::Log(kName, id, problem);
          service::PublishStatus(failures_, id, messages::JobState::kFailed, problem);
          Forget(id, "its environment cannot serve it");
          return true;
        }
      }
      if (job == jobs_.end()) {
        if (Clock::now() - it->received > std::chrono::milliseconds(it->work.deadline_ms)) {
          service::Log(kName, it->work.job_id, "batch " + std::to_string(it->work.batch_id) +
                                                   " dropped: its job's request never came");
          queue_.erase(it);
          return true;
        }
        continue;
      }
      std::vector<messages::WorkAssignment> batches;
      batches.push_back(std::move(it->work));
      queue_.erase(it);
      if (!batches.front().refinements.empty()) {
        // A refinement batch holds one task, a search whose simulations follow one another:
        // the job's other refinement batches held here run beside it, one a thread.
        const auto threads = static_cast<std::size_t>(options_.threads);
        for (auto q = queue_.begin(); q != queue_.end() && batches.size() < threads;) {
          if (q->work.job_id == batches.front().job_id && !q->work.refinements.empty()) {
            batches.push_back(std::move(q->work));
            q = queue_.erase(q);
          } else {
            ++q;
          }
        }
      }
      Run(batches, job->second);
      return true;
    }
    return false;
  }

  bool Runnable() const {
    for (const Queued& q : queue_) {
      const auto job = jobs_.find(q.work.job_id);
      if (job == jobs_.end()) continue;
      std::string problem;
      if (job->second.environment_id.empty() || EnvironmentOf(job->second, &problem) != nullptr || !problem.empty()) {
        return true;
      }
    }
    return false;
  }

  /// Publishes the status when due (or `now`); returns the time until the next one.
  Clock::duration Heartbeat(bool force = false) {
    const auto now = Clock::now();
    if (force || now - last_beat_ >= kHeartbeat) {
      status_.busy = static_cast<int>(std::min<std::size_t>(queue_.size(), static_cast<std::size_t>(options_.slots)));
      if (status_.state != messages::WorkerState::kStopping) {
        status_.state = queue_.empty() ? messages::WorkerState::kIdle : messages::WorkerState::kBusy;
      }
      status_.rate = Rate(now);
      status_.stamp_us = service::NowMicros();
      try {
        heartbeat_.Write(messages::Encode(status_));
      } catch (const std::exception& e) {  // a reader that stays behind: the next beat retries
        service::Log(kName, "", std::string("status not sent: ") + e.what());
      }
      last_beat_ = now;
    }
    return kHeartbeat - (now - last_beat_);
  }

  void Stop() {
    status_.state = messages::WorkerState::kStopping;
    Heartbeat(true);
    heartbeat_.Dispose(messages::Encode(status_));
  }

 private:
  struct Queued {
    messages::WorkAssignment work;
    Clock::time_point received;
  };
  struct Model {
    std::string job;
    std::unique_ptr<sim::SimModel> model;
    // The batch's threads, each with its SimData of `model` (after it: destroyed first).
    std::unique_ptr<planner::internal::WorkerPool> pool;
    planner::PlannerConfig config;  // the job's, with its environment
    // Where the simulation's obstacles were taken from (in O): grown to hold each batch's
    // start poses (planner::ReachRegion); the results do not depend on it.
    Eigen::AlignedBox3d region;
    // The job's environment, kept while the job runs here (the topic's instance may go
    // when its writers do).
    std::optional<messages::Environment> environment;

    // Empties it: the pool first (its threads' SimData refer to the model), then the rest.
    void Clear() {
      pool.reset();
      *this = Model{};
    }
  };

  void Forget(const std::string& id, const std::string& why) {
    if (jobs_.erase(id) == 0) return;
    std::erase(order_, id);
    std::erase_if(queue_, [&](const Queued& q) { return q.work.job_id == id; });
    if (model_.job == id) model_.Clear();
    service::Log(kName, id, "forgotten: " + why);
  }

  std::shared_ptr<const hand::HandModel> Hand(const std::string& name) {
    auto& hand = hands_[name];
    if (!hand) hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath(name)));
    return hand;
  }

  // Runs batches of one job: one batch of candidates, or refinement batches (one task
  // each), whose tasks run side by side, one a thread. Publishes each batch's results.
  void Run(const std::vector<messages::WorkAssignment>& works, const messages::Job& job) {
    const std::string& id = works.front().job_id;
    status_.job_id = id;
    const auto t0 = Clock::now();
    std::vector<messages::SimResults> outs(works.size());
    std::vector<std::pair<std::size_t, std::size_t>> tasks;  // (batch, task) of every refinement
    for (std::size_t b = 0; b < works.size(); ++b) {
      messages::SimResults& out = outs[b];
      out.job_id = id;
      out.worker_id = options_.id;
      out.batch_id = works[b].batch_id;
      out.epoch = works[b].epoch;
      out.round = works[b].round;
      out.refinements.resize(works[b].refinements.size());
      for (std::size_t t = 0; t < works[b].refinements.size(); ++t) tasks.emplace_back(b, t);
    }
    std::size_t batch = 0;  // the batch being run, for the failure message
    try {
      if (model_.job != id) {
        model_.Clear();  // free the previous job's model first
        model_.model = std::make_unique<sim::SimModel>(Hand(job.hand), job.mesh);
        model_.pool = std::make_unique<planner::internal::WorkerPool>(*model_.model, options_.threads);
        model_.config = job.config;
        model_.job = id;
        service::Log(kName, id, "model built: " + std::to_string(job.mesh.triangles.size()) + " triangles");
      }
      for (batch = 0; batch < works.size(); ++batch) {
        const messages::WorkAssignment& work = works[batch];
        if (!job.environment_id.empty()) UseEnvironmentFor(work, job);
        std::vector<sim::EvalResult> results(work.candidates.size());
        model_.pool->Run(results.size(), [&](sim::SimData& data, std::size_t i) {
          results[i] = planner::EvaluateCandidate(*model_.model, data, work.candidates[i], model_.config);
        });
        outs[batch].results.reserve(results.size());
        for (std::size_t i = 0; i < results.size(); ++i) {
          outs[batch].results.push_back({work.candidates[i], std::move(results[i])});
        }
      }
      batch = 0;
      model_.pool->Run(tasks.size(), [&](sim::SimData& data, std::size_t i) {
        const auto [b, t] = tasks[i];
        const planner::RefineTask& task = works[b].refinements[t];
        outs[b].refinements[t] = {task.grasp, planner::RunRefineTask(*model_.model, data, task, model_.config)};
      });
    } catch (const std::exception& e) {
      const std::string message =
          std::string("simulation failed in batch ") + std::to_string(works[batch].batch_id) + ": " + e.what();
      service::Log(kName, id, message);
      service::PublishStatus(failures_, id, messages::JobState::kFailed, message);
      Forget(id, "it failed");
      return;
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    for (messages::SimResults& out : outs) {
      out.evaluation_seconds = seconds / static_cast<double>(outs.size());
      try {
        results_.Write(messages::SimResultsOut(out).sample());
      } catch (const std::exception& e) {  // a reader that stays behind: the batch's deadline reassigns it
        service::Log(kName, id, "results of batch " + std::to_string(out.batch_id) + " not sent: " + e.what());
        continue;
      }
      std::size_t simulations = out.results.size();
      for (const pipeline::RefineResult& r : out.refinements) simulations += r.refinement.simulations;
      ++status_.batches_done;
      status_.candidates_done += simulations;
      done_.push_back({Clock::now(), simulations});
    }
    if (queue_.empty()) status_.job_id.clear();
  }

  // The environment a job with one runs on: the one kept for the job running here, else
  // the topic's (EnvironmentStore::For: null, with `problem` empty while it has not come).
  const messages::Environment* EnvironmentOf(const messages::Job& job, std::string* problem) const {
    problem->clear();
    if (model_.job == job.job_id && model_.environment) return &*model_.environment;
    return environments_.For(job, problem);
  }

  // The job's environment for this batch: the obstacles re-taken when a start pose of the
  // batch could reach outside the region they were taken from (with room to spare, so
  // that the next batches fit).
  void UseEnvironmentFor(const messages::WorkAssignment& work, const messages::Job& job) {
    const hand::HandModel& hand = model_.model->hand();
    Eigen::AlignedBox3d needed;
    for (const planner::Candidate& c : work.candidates) {
      needed.extend(planner::ReachRegion(hand, c.X_OH.translation(), job.config));
    }
    for (const planner::RefineTask& t : work.refinements) needed.extend(planner::RefineRegion(hand, t.candidate, job.config));
    if (needed.isEmpty() || (model_.config.culler && model_.region.contains(needed))) return;
    std::string problem;
    const messages::Environment* env = EnvironmentOf(job, &problem);
    if (env == nullptr) throw std::runtime_error(problem.empty() ? "its environment is not held" : problem);
    if (!model_.environment) model_.environment = *env;
    model_.region = needed.extend(model_.region);
    model_.region = Eigen::AlignedBox3d(model_.region.min().array() - 0.25, model_.region.max().array() + 0.25);
    model_.config = job.config;
    messages::UseJobEnvironment(model_.config, job, *env, model_.model->hand_ptr(), model_.region);
    service::Log(kName, work.job_id, "obstacles: " + std::to_string(model_.config.simulation.obstacles->size()) +
                                         " occupied cubes of environment '" + job.environment_id + "'");
  }

  double Rate(Clock::time_point now) {
    constexpr auto kWindow = std::chrono::seconds(10);
    while (!done_.empty() && now - done_.front().first > kWindow) done_.pop_front();
    std::size_t n = 0;
    for (const auto& d : done_) n += d.second;
    const double span = std::min(std::chrono::duration<double>(now - started_).count(), 10.0);
    return span > 0 ? static_cast<double>(n) / span : 0.0;
  }

  const Options& options_;
  service::Topics topics_;
  transport::Reader<dtgrasp_msg_JobRequest> requests_;
  transport::Reader<dtgrasp_msg_JobStatus> statuses_;
  transport::Reader<dtgrasp_msg_WorkAssignment> work_;
  transport::Writer<dtgrasp_msg_SimResults> results_;
  transport::Writer<dtgrasp_msg_WorkerStatus> heartbeat_;
  transport::Writer<dtgrasp_msg_JobStatus> failures_;
  service::EnvironmentStore environments_;
  std::map<std::string, messages::Job> jobs_;
  std::deque<std::string> order_;  // job ids, oldest first
  std::map<std::string, std::shared_ptr<const hand::HandModel>> hands_;
  std::deque<Queued> queue_;
  Model model_;
  messages::WorkerStatus status_;
  Clock::time_point last_beat_{};
  Clock::time_point started_ = Clock::now();
  std::deque<std::pair<Clock::time_point, std::size_t>> done_;
};

}  // namespace
}  // namespace dtgrasp

int main(int argc, char** argv) {
  using namespace dtgrasp;
  service::StopSignal stop;
  Options options;
  options.id = HostName() + "-" + std::to_string(getpid());
  CLI::App app{"dtgrasp-sim-worker: simulates batches of candidate grasps", "dtgrasp-sim-worker"};
  app.add_option("--id", options.id, "Worker id (default: host-pid); its partition is worker-<id>");
  app.add_option("--slots", options.slots, "Batches held at once (one running, the rest queued)")
      ->check(CLI::Range(1, 64));
  app.add_option("--threads", options.threads,
                 "Simulation threads for a batch's candidates (results do not depend on it)")
      ->check(CLI::Range(1, planner::kMaxThreads));
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)")->check(CLI::Range(0, 230));
  app.add_option("--max-jobs", options.max_jobs, "Job requests kept at most (oldest forgotten first)")
      ->check(CLI::Range(1, 1024));
  CLI11_PARSE(app, argc, argv);
  return service::Run(kName, [&] {
    service::Loop loop(kName, stop, options.domain);
    SimWorker worker(options, loop.participant());
    worker.AttachTo(loop.waitset());
    loop.Started(" as " + options.id);
    auto next_beat = worker.Heartbeat(true);
    while (loop.Wait(worker.Runnable() ? std::chrono::nanoseconds(0) : next_beat)) {
      worker.Drain();
      worker.Step();
      next_beat = worker.Heartbeat();
    }
    worker.Stop();
    return 0;
  });
}
