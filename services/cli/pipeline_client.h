#pragma once
// The CLI's side of the pipeline's topics (docs/dds.md §5): one participant, the topics,
// and reading what the services publish. State topics are transient-local, so a reader
// made now receives each job's (or worker's) latest sample from every live writer; a
// "settled" read takes them until they stop coming (see Settle).

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dtgrasp.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/tree.h"
#include "messages/work.h"
#include "topics.h"
#include "transport/dds.h"
#include "transport/sequence.h"

namespace dtgrasp::cli {

/// Adds --domain N (the DDS domain id, as the services take it; default: the
/// configuration's) reading into `*domain` (-1: the default).
void AddDomainOption(CLI::App* cmd, int* domain);

/// How long a settled read waits: first for a writer to match (discovery), at most
/// `bound` in all; then it takes samples until none arrived and no writer matched for
/// `quiet` (the transient-local histories are in), again within `bound`. With no service
/// running it returns after `bound`.
struct Settle {
  std::chrono::milliseconds bound{2000};
  std::chrono::milliseconds quiet{250};
  /// Never settled sooner: the services' writers are discovered one by one, and on a
  /// loaded machine one may match (and deliver its history) well after the first.
  std::chrono::milliseconds min{1000};
};

/// Samples of one reader, each handed to `on_sample` with its info (data or an
/// instance's state change), until the read settles or `on_sample` returns true
/// ("found"). Returns whether a writer matched.
template <typename T>
bool ReadSettled(transport::Reader<T>& reader,
                 const std::function<bool(const T&, const dds_sample_info_t&)>& on_sample, const Settle& settle = {}) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto deadline = start + settle.bound;
  if (!reader.WaitForWriters(1, settle.bound)) return false;
  std::uint32_t matched = reader.MatchedWriters();
  for (;;) {
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return true;
    if (reader.WaitForData(std::min<Clock::duration>(settle.quiet, left))) {
      const transport::Loan<T> loan = reader.Take(64);
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (on_sample(loan[i], loan.info(i))) return true;
      }
      continue;
    }
    const std::uint32_t now_matched = reader.MatchedWriters();
    if (now_matched == matched && Clock::now() - start >= settle.min) return true;
    matched = now_matched;
  }
}

/// The CLI's participant (created with the loopback configuration unless CYCLONEDDS_URI
/// names another: service::UseLoopbackConfigUnlessSet) and the pipeline's topics.
class PipelineClient {
 public:
  /// `domain` -1: the configuration's default. Throws DdsError, std::runtime_error.
  explicit PipelineClient(int domain);

  transport::Participant participant;
  service::Topics topics;
};

/// Each job's latest status by the rule of idl/job.idl (messages::Supersedes).
class JobStatuses {
 public:
  /// Adds a received sample (invalid ones and samples that do not decode are skipped;
  /// the latter with a warning). Returns the job's status when it changed.
  const messages::JobStatus* Add(const dtgrasp_msg_JobStatus& sample, const dds_sample_info_t& info);
  const std::map<std::string, messages::JobStatus>& jobs() const { return jobs_; }
  const messages::JobStatus* Find(const std::string& job) const;
  /// By stamp, oldest first.
  std::vector<messages::JobStatus> ByStamp() const;

 private:
  std::map<std::string, messages::JobStatus> jobs_;
};

/// The live workers: a worker whose instance is disposed or has no writer left is removed.
class LiveWorkers {
 public:
  void Add(const dtgrasp_msg_WorkerStatus& sample, const dds_sample_info_t& info);
  std::vector<messages::WorkerStatus> List() const;

 private:
  std::map<std::string, messages::WorkerStatus> workers_;
};

/// Every job's latest status, read settled; `*services_seen` (if given): a status writer
/// matched.
JobStatuses ReadStatuses(PipelineClient& client, bool* services_seen = nullptr, const Settle& settle = {});
/// The live workers, read settled.
std::vector<messages::WorkerStatus> ReadWorkers(PipelineClient& client, bool* services_seen = nullptr,
                                                const Settle& settle = {});

/// A job's sample of a per-job state topic, decoded with `decode`, read settled (and
/// returned as soon as it arrives); nullopt if none.
template <typename T, typename D>
std::optional<D> ReadJobSample(transport::Reader<T>& reader, const std::string& job,
                               const std::function<D(const T&)>& decode, const Settle& settle = {}) {
  std::optional<D> found;
  ReadSettled<T>(
      reader,
      [&](const T& sample, const dds_sample_info_t& info) {
        if (!info.valid_data || transport::GetString(sample.job_id) != job) return false;
        found = decode(sample);
        return true;
      },
      settle);
  return found;
}

/// The job's tree, its rounds, its grasp set: read settled, nullopt if not published.
std::optional<messages::TreeMessage> ReadTree(PipelineClient& client, const std::string& job,
                                              const Settle& settle = {});
std::optional<messages::PlanRounds> ReadRounds(PipelineClient& client, const std::string& job,
                                               const Settle& settle = {});
std::optional<messages::GraspSet> ReadGraspSet(PipelineClient& client, const std::string& job,
                                               const Settle& settle = {});

/// "no job 'X' is known to the pipeline", or, when no service answered, "no dtgrasp
/// service answered within 2 s: is the pipeline running (dtgrasp up)?".
std::string UnknownJob(const std::string& job, bool services_seen, const Settle& settle = {});

}  // namespace dtgrasp::cli
