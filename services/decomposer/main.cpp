// dtgrasp-decomposer [--cache DIR | --no-cache] [--domain N] [--max-vertices N] [--max-triangles N]
//                    [--environment-timeout S]
//
// JobRequest -> DecompositionTree. Each new request (job id and stamp) is validated: a
// bad one gets JobStatus FAILED naming the field, and the service goes on. An accepted
// one is republished on the request topic with this service's own writer, so that the
// job (its mesh) stays available to services and workers that join late after the
// submitter has gone; then JobStatus DECOMPOSING, the decomposition (through the
// decomposition cache) and the tree. A job whose status turns final (done, failed,
// cancelled) has its republished request disposed.
//
// A job that names an environment (JobRequest.environment_id) is accepted once the
// Environment of that id with the job's hash has come; the decomposer republishes that
// too, while a job that names it is live (then unregisters it). An environment that is
// corrupt or holds other bytes fails the job at once, naming it; one that does not come
// within --environment-timeout seconds fails it too.

#include <CLI/CLI.hpp>

#include <chrono>
#include <map>
#include <set>
#include <memory>
#include <sstream>
#include <string>

#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "hand/hand_model.h"
#include "environments.h"
#include "messages/environment.h"
#include "messages/job.h"
#include "messages/tree.h"
#include "service.h"
#include "status.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"

namespace dtgrasp {
namespace {

constexpr std::string_view kName = "decomposer";

struct Options {
  std::string cache_dir;
  bool no_cache = false;
  int domain = -1;
  messages::MeshLimits limits;
  double environment_timeout = 30.0;
};

using Clock = std::chrono::steady_clock;

class Decomposer {
 public:
  Decomposer(const Options& options, const transport::Participant& participant)
      : options_(options),
        topics_(participant),
        requests_(participant, topics_.job_request, transport::qos::Jobs()),
        accepted_(participant, topics_.job_request, transport::qos::Jobs()),
        statuses_(participant, topics_.job_status, transport::qos::StatusReader()),
        status_(participant, topics_.job_status, transport::qos::Status()),
        trees_(participant, topics_.tree, transport::qos::State()),
        environments_(kName, participant, topics_),
        environment_out_(participant, topics_.environment, transport::qos::Environments()) {
    if (!options.no_cache) {
      cache_ = std::make_unique<cache::Cache>(options.cache_dir.empty() ? cache::DefaultCacheDir()
                                                                        : std::filesystem::path(options.cache_dir));
      if (const auto problem = cache_->WriteProblem()) {
        service::Log(kName, "", "decomposition cache " + *problem + "; going on without it");
        cache_.reset();
      }
    }
  }

  void AttachTo(transport::Waitset& waitset) {
    waitset.Attach(requests_);
    waitset.Attach(statuses_);
    environments_.AttachTo(waitset);
  }

  /// Whether jobs wait for their environment (then Drain is due at least every second).
  bool Waiting() const { return !waiting_.empty(); }

  void Drain() {
    environments_.Drain();
    for (auto loan = requests_.Take(1); !loan.empty(); loan = requests_.Take(1)) {
      if (!loan.info(0).valid_data) continue;
      const dtgrasp_msg_JobRequest& sample = loan[0];
      const std::string id(transport::GetString(sample.job_id));
      const auto seen = seen_.find(id);
      if (seen != seen_.end() && seen->second == sample.stamp_us) continue;  // ours, or again
      seen_[id] = sample.stamp_us;
      Handle(sample);
    }
    for (auto loan = statuses_.Take(16); !loan.empty(); loan = statuses_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        if (!messages::Final(loan[i].state)) continue;
        const std::string id(transport::GetString(loan[i].job_id));
        // A job cancelled (or failed elsewhere) while it waits for its environment.
        if (waiting_.erase(id) > 0) service::Log(kName, id, "no longer waiting for its environment: the job is final");
        if (republished_.erase(id) == 0) continue;
        dtgrasp_msg_JobRequest key{};
        transport::SetString(key.job_id, id, "JobRequest.job_id");
        accepted_.Dispose(key);
        service::Log(kName, id, "job finished: its republished request disposed");
        Release(id);
      }
    }
    StartWaiting();
  }

 private:
  // The job no longer holds its environment; the last job to let go unregisters it.
  void Release(const std::string& id) {
    for (auto it = environment_jobs_.begin(); it != environment_jobs_.end(); ++it) {
      if (it->second.jobs.erase(id) == 0 || !it->second.jobs.empty()) continue;
      dtgrasp_msg_Environment key{};
      transport::SetString(key.environment_id, it->first, "Environment.environment_id");
      environment_out_.Unregister(key);
      service::Log(kName, "", "environment '" + it->first + "' no longer republished: no live job names it");
      environment_jobs_.erase(it);
      return;
    }
  }

  void Handle(const dtgrasp_msg_JobRequest& sample) {
    const std::string id(transport::GetString(sample.job_id));
    messages::Job job;
    try {
      job = messages::DecodeJobRequest(sample, options_.limits);
      try {
        hand::HandModel::Load(hand::HandConfigPath(job.hand));
      } catch (const std::exception& e) {
        throw messages::BadSample("JobRequest.hand = '" + job.hand + "': " + e.what());
      }
    } catch (const std::exception& e) {
      service::Log(kName, id, std::string("refused: ") + e.what());
      if (!id.empty()) service::PublishStatus(status_, id, messages::JobState::kFailed, e.what());
      return;
    }
    if (job.environment_id.empty()) {
      Accept(job, nullptr);
    } else {
      service::Log(kName, id, "waiting for environment '" + job.environment_id + "'");
      waiting_[id] = {std::move(job), Clock::now()};
      StartWaiting();
    }
  }

  // Jobs whose environment has come start; those whose environment cannot serve them,
  // or has not come in time, fail.
  void StartWaiting() {
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      const std::string id = it->first;
      std::string problem;
      const messages::Environment* env = environments_.For(it->second.job, &problem);
      const bool late = Clock::now() - it->second.since > std::chrono::duration<double>(options_.environment_timeout);
      if (env == nullptr && problem.empty() && !late) {
        ++it;
        continue;
      }
      const messages::Job job = std::move(it->second.job);
      it = waiting_.erase(it);
      if (env != nullptr) {
        Accept(job, env);
        continue;
      }
      if (problem.empty()) {
        std::ostringstream s;
        s << "JobRequest.environment_id = '" << job.environment_id << "': no Environment of that id came within "
          << options_.environment_timeout << " s (publish it on " << dtgrasp_msg_ENVIRONMENT_TOPIC << ")";
        problem = s.str();
      }
      service::Log(kName, id, "refused: " + problem);
      service::PublishStatus(status_, id, messages::JobState::kFailed, problem);
    }
  }

  // Republishes the request (and its environment), then decomposes.
  void Accept(const messages::Job& job, const messages::Environment* env) {
    const std::string& id = job.job_id;
    if (env != nullptr) {
      auto& held = environment_jobs_[env->environment_id];
      if (held.hash != env->hash) {
        try {
          environment_out_.Write(messages::EnvironmentOut(*env).sample());
        } catch (const std::exception& e) {  // e.g. a reader that stays behind for 10 s
          service::Log(kName, id, std::string("environment not republished: ") + e.what());
          service::PublishStatus(status_, id, messages::JobState::kFailed,
                                 "environment '" + env->environment_id + "' could not be republished: " + e.what());
          if (held.jobs.empty()) environment_jobs_.erase(env->environment_id);
          return;
        }
        held.hash = env->hash;
        service::Log(kName, "", "environment '" + env->environment_id + "' republished");
      }
      held.jobs.insert(id);
    }
    accepted_.Write(messages::JobRequestOut(job).sample());
    republished_[id] = true;
    std::ostringstream what;
    what << "accepted: " << job.mesh.triangles.size() << " triangles from " << (job.source.empty() ? "?" : job.source)
         << ", hand " << job.hand;
    service::Log(kName, id, what.str());
    service::PublishStatus(status_, id, messages::JobState::kDecomposing, "decomposing");
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const cache::CachedDecomposition d = cache::DecomposeCached(job.mesh, job.config.decomposition, cache_.get());
      messages::TreeMessage tree;
      tree.job_id = id;
      tree.mesh_hash = cache::MeshHash(job.mesh);
      tree.from_cache = d.from_cache;
      tree.tree = d.tree;
      tree.decompose_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      trees_.Write(messages::TreeOut(tree).sample());
      std::ostringstream done;
      done << "tree of " << tree.tree.nodes.size() << " superquadrics in " << tree.decompose_seconds << " s"
           << (d.from_cache ? " (from the cache)" : "");
      if (!d.store_error.empty()) done << "; not cached: " << d.store_error;
      service::Log(kName, id, done.str());
    } catch (const std::exception& e) {
      service::Log(kName, id, std::string("decomposition failed: ") + e.what());
      service::PublishStatus(status_, id, messages::JobState::kFailed, std::string("decomposition failed: ") + e.what());
    }
  }

  const Options& options_;
  service::Topics topics_;
  transport::Reader<dtgrasp_msg_JobRequest> requests_;
  transport::Writer<dtgrasp_msg_JobRequest> accepted_;
  transport::Reader<dtgrasp_msg_JobStatus> statuses_;
  transport::Writer<dtgrasp_msg_JobStatus> status_;
  transport::Writer<dtgrasp_msg_DecompositionTree> trees_;
  std::unique_ptr<cache::Cache> cache_;
  std::map<std::string, std::int64_t> seen_;  // job id -> stamp of the request handled
  std::map<std::string, bool> republished_;
  service::EnvironmentStore environments_;
  transport::Writer<dtgrasp_msg_Environment> environment_out_;
  struct WaitingJob {
    messages::Job job;
    Clock::time_point since;
  };
  std::map<std::string, WaitingJob> waiting_;  // job id -> a job waiting for its environment
  struct Republished {
    std::string hash;
    std::set<std::string> jobs;  // the live jobs that name it
  };
  std::map<std::string, Republished> environment_jobs_;  // environment id -> republished
};

}  // namespace
}  // namespace dtgrasp

int main(int argc, char** argv) {
  using namespace dtgrasp;
  service::StopSignal stop;
  Options options;
  CLI::App app{"dtgrasp-decomposer: JobRequest -> DecompositionTree", "dtgrasp-decomposer"};
  app.add_option("--cache", options.cache_dir, "Decomposition cache directory");
  app.add_flag("--no-cache", options.no_cache, "Neither read nor write the decomposition cache");
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)")->check(CLI::Range(0, 230));
  app.add_option("--max-vertices", options.limits.max_vertices, "Refuse a mesh with more vertices");
  app.add_option("--max-triangles", options.limits.max_triangles, "Refuse a mesh with more triangles");
  app.add_option("--environment-timeout", options.environment_timeout,
                 "Seconds a job waits for the Environment it names before it fails")
      ->check(CLI::Range(0.1, 3600.0));
  CLI11_PARSE(app, argc, argv);
  return service::Run(kName, [&] {
    service::Loop loop(kName, stop, options.domain);
    Decomposer decomposer(options, loop.participant());
    decomposer.AttachTo(loop.waitset());
    loop.Started();
    while (loop.Wait(decomposer.Waiting() ? std::chrono::nanoseconds(std::chrono::seconds(1))
                                          : std::chrono::nanoseconds::max())) {
      decomposer.Drain();
    }
    return 0;
  });
}
