// dtgrasp-decomposer [--cache DIR | --no-cache] [--domain N] [--max-vertices N] [--max-triangles N]
//
// JobRequest -> DecompositionTree. Each new request (job id and stamp) is validated: a
// bad one gets JobStatus FAILED naming the field, and the service goes on. An accepted
// one is republished on the request topic with this service's own writer, so that the
// job (its mesh) stays available to services and workers that join late after the
// submitter has gone; then JobStatus DECOMPOSING, the decomposition (through the
// decomposition cache) and the tree. A job whose status turns final (done, failed,
// cancelled) has its republished request disposed.

#include <CLI/CLI.hpp>

#include <chrono>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "hand/hand_model.h"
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
};

class Decomposer {
 public:
  Decomposer(const Options& options, const transport::Participant& participant)
      : options_(options),
        topics_(participant),
        requests_(participant, topics_.job_request, transport::qos::Jobs()),
        accepted_(participant, topics_.job_request, transport::qos::Jobs()),
        statuses_(participant, topics_.job_status, transport::qos::StatusReader()),
        status_(participant, topics_.job_status, transport::qos::Status()),
        trees_(participant, topics_.tree, transport::qos::State()) {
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
  }

  void Drain() {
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
        if (republished_.erase(id) == 0) continue;
        dtgrasp_msg_JobRequest key{};
        transport::SetString(key.job_id, id, "JobRequest.job_id");
        accepted_.Dispose(key);
        service::Log(kName, id, "job finished: its republished request disposed");
      }
    }
  }

 private:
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
    accepted_.Write(sample);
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
  CLI11_PARSE(app, argc, argv);
  return service::Run(kName, [&] {
    service::Loop loop(kName, stop, options.domain);
    Decomposer decomposer(options, loop.participant());
    decomposer.AttachTo(loop.waitset());
    loop.Started();
    while (loop.Wait(std::chrono::nanoseconds::max())) decomposer.Drain();
    return 0;
  });
}
