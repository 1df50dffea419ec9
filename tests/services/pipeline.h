#pragma once
// The distributed pipeline as real processes, for the integration tests: a Client (what
// any DDS application does to submit jobs and read their grasps, in the test's process),
// the System (decomposer, candidates, ranker and sim workers from the build tree, each a
// Process logging into the test's temp dir, stopped when the System goes), and the
// check that a job's GraspSet equals planner::Plan's result in this process.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fixture/fixture.h"
#include "fixture/planned_scene.h"
#include "messages/environment.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/work.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "processes.h"
#include "service.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"
#include "transport/waitset.h"

namespace dtgrasp::testing {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline constexpr auto kJobTimeout = 300s;  // a failure is a hang, not a slow pass

// Each test binary runs in a network namespace of its own when root; otherwise a domain
// of its own keeps concurrent runs apart.
inline int TestDomain() { return 1 + static_cast<int>(getpid() % 200); }

// The client side: what any DDS application does to submit a job and read its grasps.
class Client {
 public:
  explicit Client(int domain)
      : participant_(domain),
        topics_(participant_),
        requests_(participant_, topics_.job_request, transport::qos::Jobs()),
        control_(participant_, topics_.job_control, transport::qos::State()),
        statuses_(participant_, topics_.job_status, transport::qos::StatusReader()),
        grasps_(participant_, topics_.grasp_set, transport::qos::State()),
        workers_(participant_, topics_.worker_status, transport::qos::Heartbeat()),
        environments_(participant_, topics_.environment, transport::qos::Environments()),
        waitset_(participant_) {
    waitset_.Attach(statuses_);
    waitset_.Attach(grasps_);
  }

  void Submit(const messages::Job& job) { requests_.Write(messages::JobRequestOut(job).sample()); }
  void Publish(const messages::Environment& e) { environments_.Write(messages::EnvironmentOut(e).sample()); }
  void PublishRaw(const dtgrasp_msg_Environment& sample) { environments_.Write(sample); }
  /// Publishes a raw sample (for malformed requests).
  void SubmitRaw(const dtgrasp_msg_JobRequest& sample) { requests_.Write(sample); }

  /// Waits for the job's GraspSet; nullopt (with the reason in `failure`) when the job
  /// failed or the timeout passed.
  std::optional<messages::GraspSet> Wait(const std::string& id, std::string* failure = nullptr,
                                         std::chrono::seconds timeout = kJobTimeout) {
    const auto until = Clock::now() + timeout;
    for (;;) {
      Drain();
      if (const auto it = sets_.find(id); it != sets_.end()) return it->second;
      if (const auto it = status_.find(id); it != status_.end() && it->second.state != messages::JobState::kDone &&
                                            (it->second.state == messages::JobState::kFailed ||
                                             it->second.state == messages::JobState::kCancelled)) {
        if (failure) *failure = it->second.message;
        return std::nullopt;
      }
      if (Clock::now() >= until) {
        if (failure) *failure = "timeout";
        return std::nullopt;
      }
      waitset_.Wait(std::chrono::milliseconds(200));
    }
  }

  /// The latest status of a job (Supersedes rule), if any came.
  std::optional<messages::JobStatus> Status(const std::string& id) {
    Drain();
    const auto it = status_.find(id);
    if (it == status_.end()) return std::nullopt;
    return it->second;
  }

  /// Candidates done by each live worker, from their WorkerStatus.
  std::map<std::string, std::uint64_t> WorkerCounts() {
    for (auto loan = workers_.Take(16); !loan.empty(); loan = workers_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (loan.info(i).valid_data) {
          const auto s = messages::DecodeWorkerStatus(loan[i]);
          worker_done_[s.worker_id] = s.candidates_done;
        }
      }
    }
    return worker_done_;
  }

  void Cancel(const std::string& id) {
    messages::JobControl c;
    c.job_id = id;
    c.reason = "test";
    c.stamp_us = service::NowMicros();
    control_.Write(messages::Encode(c));
  }

 private:
  void Drain() {
    for (auto loan = statuses_.Take(16); !loan.empty(); loan = statuses_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        const messages::JobStatus s = messages::DecodeJobStatus(loan[i]);
        const auto it = status_.find(s.job_id);
        if (it == status_.end() || messages::Supersedes(s, it->second)) status_[s.job_id] = s;
      }
    }
    for (auto loan = grasps_.Take(4); !loan.empty(); loan = grasps_.Take(4)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        messages::GraspSet set = messages::DecodeGraspSet(loan[i]);
        sets_[set.job_id] = std::move(set);
      }
    }
  }

  transport::Participant participant_;
  service::Topics topics_;
  transport::Writer<dtgrasp_msg_JobRequest> requests_;
  transport::Writer<dtgrasp_msg_JobControl> control_;
  transport::Reader<dtgrasp_msg_JobStatus> statuses_;
  transport::Reader<dtgrasp_msg_GraspSet> grasps_;
  transport::Reader<dtgrasp_msg_WorkerStatus> workers_;
  transport::Writer<dtgrasp_msg_Environment> environments_;
  transport::Waitset waitset_;
  std::map<std::string, messages::JobStatus> status_;
  std::map<std::string, messages::GraspSet> sets_;
  std::map<std::string, std::uint64_t> worker_done_;
};

// The system: the three services and workers, each a process logging into the temp dir.
class System {
 public:
  /// `prefix` goes before every command (e.g. env VAR=... ip netns exec NS): the three
  /// services and, unless AddWorker is given another, the workers. The decomposer runs
  /// without a cache unless `cache` names one.
  explicit System(int domain, const TempDir& dir, std::vector<std::string> prefix = {}, const std::string& cache = "")
      : domain_(domain), dir_(dir), prefix_(std::move(prefix)) {
    std::vector<std::string> decomposer = {"--environment-timeout", "5"};
    if (cache.empty()) {
      decomposer.push_back("--no-cache");
    } else {
      decomposer.insert(decomposer.end(), {"--cache", cache});
    }
    Add("decomposer", decomposer, prefix_);
    Add("candidates", {"--deadline", "3", "--deadline-per-candidate", "0.2", "--worker-timeout", "3"}, prefix_);
    Add("ranker", {"--results", (dir / "results").string()}, prefix_);
  }
  Process& AddWorker(const std::string& id) { return AddWorker(id, prefix_); }
  /// The command prefix every service runs under (the network namespace, if any).
  const std::vector<std::string>& prefix() const { return prefix_; }
  Process& AddWorker(const std::string& id, const std::vector<std::string>& prefix,
                     const std::vector<std::string>& options = {}) {
    std::vector<std::string> args = {"--id", id};
    args.insert(args.end(), options.begin(), options.end());
    return Add("sim-worker", args, prefix, id);
  }
  Process& Service(const std::string& name) { return *processes_.at(name); }
  /// Every process's log, for a failure message.
  std::string Logs() const {
    std::string all;
    for (const auto& [name, p] : processes_) all += "--- " + name + "\n" + p->LogText();
    return all;
  }

 private:
  Process& Add(const std::string& service, std::vector<std::string> args, const std::vector<std::string>& prefix,
              std::string name = "") {
    if (name.empty()) name = service;
    std::vector<std::string> argv = prefix;
    argv.insert(argv.end(), {ServiceBinary(service).string(), "--domain", std::to_string(domain_)});
    argv.insert(argv.end(), args.begin(), args.end());
    auto p = std::make_unique<Process>(argv, dir_ / (name + ".log"));
    return *(processes_[name] = std::move(p));
  }

  int domain_;
  const TempDir& dir_;
  std::vector<std::string> prefix_;
  std::map<std::string, std::unique_ptr<Process>> processes_;
};

inline planner::PlannerConfig Config(planner::Mode mode) {
  planner::PlannerConfig c = messages::ToPlannerConfig(messages::DefaultPlanParams());
  c.mode = mode;
  c.top = 5;
  return c;
}

/// A job for the Barrett hand on `mesh` (`source` names it), stamped now.
inline messages::Job MakeJob(const std::string& id, geometry::TriangleMesh mesh, const std::string& source,
                             const planner::PlannerConfig& config) {
  messages::Job job;
  job.job_id = id;
  job.source = source;
  job.hand = "barrett";
  job.mesh = std::move(mesh);
  job.config = config;
  job.stamp_us = service::NowMicros();
  return job;
}

/// The same on the procedural object `object`.
inline messages::Job MakeJob(const std::string& id, const std::string& object, const planner::PlannerConfig& config) {
  return MakeJob(id, objects::MakeObject(object), object, config);
}

// The GraspSet against planner::Plan on the same mesh, tree and config in this process
// (with `environment`, the config takes it as `dtgrasp plan --env` does).
inline void ExpectEqualsPlan(const messages::GraspSet& set, const std::string& object, planner::PlannerConfig config,
                             const messages::Environment* environment = nullptr) {
  const fixture::PlannedScene& scene = fixture::GetPlannedScene(object);
  if (environment != nullptr) {
    const auto& hand = scene.model->hand_ptr();
    planner::UseEnvironment(config, environment->occupied, Eigen::Isometry3d::Identity(), 0.0, hand,
                            planner::SimulationRegion(*hand, scene.tree, config));
  }
  const planner::PlanResult plan = planner::Plan(*scene.model, scene.tree, config);
  EXPECT_EQ(set.state, messages::JobState::kDone);
  EXPECT_EQ(set.stats.start_blocked, plan.stats.start_blocked);
  EXPECT_EQ(set.stats.approach_blocked, plan.stats.approach_blocked);
  EXPECT_EQ(set.stats.final_blocked, plan.stats.final_blocked);
  EXPECT_EQ(set.stats.generated, plan.stats.generated);
  EXPECT_EQ(set.stats.simulated, plan.stats.simulated);
  EXPECT_EQ(set.stats.force_closure, plan.stats.force_closure);
  EXPECT_EQ(set.stats.stable, plan.stats.stable);
  EXPECT_EQ(set.stats.distinct, plan.stats.distinct);
  EXPECT_EQ(set.stats.best_epsilon, plan.stats.best_epsilon);
  EXPECT_EQ(set.stats.greedy_stopped, plan.stats.greedy_stopped);
  EXPECT_EQ(set.stats.refined, plan.stats.refined);
  EXPECT_EQ(set.stats.refined_improved, plan.stats.refined_improved);
  EXPECT_EQ(set.stats.refinement_simulations, plan.stats.refinement_simulations);
  ASSERT_EQ(set.grasps.size(), plan.grasps.size());
  for (std::size_t k = 0; k < plan.grasps.size(); ++k) {
    const planner::Grasp &a = set.grasps[k], &b = plan.grasps[k];
    EXPECT_EQ(a.id, b.id) << k;
    EXPECT_EQ(a.epsilon, b.epsilon) << k;
    EXPECT_EQ(a.volume, b.volume) << k;
    EXPECT_EQ(a.cluster_size, b.cluster_size) << k;
    EXPECT_EQ(a.candidate.X_OH.matrix(), b.candidate.X_OH.matrix()) << k;
    EXPECT_EQ(a.candidate.refined, b.candidate.refined) << k;
    EXPECT_EQ(a.result.X_OH.matrix(), b.result.X_OH.matrix()) << k;
    EXPECT_EQ(a.result.joint_values, b.result.joint_values) << k;
    EXPECT_EQ(a.result.contacts.size(), b.result.contacts.size()) << k;
    EXPECT_EQ(a.result.approach_stopped, b.result.approach_stopped) << k;
    for (std::size_t f = 0; f < a.result.fingers.size() && f < b.result.fingers.size(); ++f) {
      EXPECT_EQ(a.result.fingers[f].touched_obstacle, b.result.fingers[f].touched_obstacle) << k << " finger " << f;
    }
  }
}

}  // namespace dtgrasp::testing
