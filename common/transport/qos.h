#pragma once
// Named QoS profiles, defined once. Every reader and writer in dtgrasp takes one of these
// explicitly: Cyclone's defaults differ between readers (BEST_EFFORT) and writers
// (RELIABLE) and are never what we want by accident.

#include <dds/dds.h>

#include <cstdint>

namespace dtgrasp::transport {

/// Owns a dds_qos_t. Copyable (dds_copy_qos). A moved-from Qos holds nullptr, which
/// Cyclone reads as "all defaults": only assign to or destroy it.
class Qos {
 public:
  Qos();  ///< empty: every policy unset
  ~Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;

  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

namespace qos {

/// Generic reliable stream, for readers and writers alike:
/// - RELIABILITY RELIABLE, max_blocking_time 1 s (a write blocks at most that long on
///   a slow reader, then fails with DDS_RETCODE_TIMEOUT)
/// - DURABILITY VOLATILE (a reader that joins late misses earlier samples)
/// - HISTORY KEEP_LAST `depth` per instance, depth >= 1
Qos Reliable(std::int32_t depth = 1);

/// Jobs at most in the per-job state topics' histories (max_instances), and the JobRequests
/// (which carry meshes of up to tens of MB) a reader or writer holds at most.
inline constexpr std::int32_t kMaxJobs = 1000;
inline constexpr std::int32_t kMaxQueuedRequests = 256;
/// Workers at most in WorkerStatus's history.
inline constexpr std::int32_t kMaxWorkers = 256;
/// Samples per job kept at a JobStatus reader until taken (StatusReader): more than the
/// services that write a job's status (decomposer, candidates, ranker, a failing worker).
inline constexpr std::int32_t kStatusDepth = 16;

/// JobRequest, on both the submitter's writer and the services' readers:
/// - RELIABILITY RELIABLE, max_blocking_time 10 s: a request carries a mesh of up to
///   tens of MB, fragmented; large samples must be reliable (a best-effort reader drops
///   the whole sample when one fragment is lost), and the bound keeps a frozen reader
///   from blocking the submitter forever.
/// - DURABILITY TRANSIENT_LOCAL: a service started after the submitter still gets the
///   job, for as long as the submitter's writer exists (nothing outlives it).
/// - HISTORY KEEP_LAST 1 per instance: one instance per job_id; a job re-sent with the
///   same id replaces the previous one.
/// - RESOURCE_LIMITS max_instances = max_samples = kMaxQueuedRequests, 1 sample per
///   instance: a flood of requests is refused (the reader rejects, the writer's write
///   fails) instead of exhausting memory; a submitter unregisters finished jobs.
/// - WRITER_DATA_LIFECYCLE autodispose_unregistered_instances = false: a submitter
///   that exits does not dispose (cancel) its jobs; readers see NOT_ALIVE_NO_WRITERS.
Qos Jobs();

/// Environments at most that a reader or writer holds (each an octree of up to 64 MiB).
inline constexpr std::int32_t kMaxEnvironments = 64;

/// Environment, on writers and readers alike: Jobs()'s policies (RELIABLE with a 10 s
/// blocking bound, as large fragmented samples need; TRANSIENT_LOCAL, so that a service
/// started late gets the environments its jobs name; KEEP_LAST 1 per environment_id; no
/// autodispose), with RESOURCE_LIMITS max_instances = max_samples = kMaxEnvironments.
Qos Environments();

/// The per-job state topics (DecompositionTree, PlanRounds, GraspSet, JobControl; JobStatus
/// through Status()), on writers and readers alike:
/// - RELIABILITY RELIABLE, max_blocking_time 1 s
/// - DURABILITY TRANSIENT_LOCAL: a reader joining late gets every job's latest state at
///   once
/// - HISTORY KEEP_LAST 1 per instance (job_id): only the latest state matters
/// - RESOURCE_LIMITS max_instances = max_samples = `max_instances` (>= 1), 1 sample per
///   instance: bounded memory whatever is published
/// - WRITER_DATA_LIFECYCLE autodispose_unregistered_instances = false: a service that
///   stops leaves the jobs' last states alive-but-writerless (NOT_ALIVE_NO_WRITERS),
///   not disposed
Qos State(std::int32_t max_instances = kMaxJobs);

/// JobStatus, on the services' writers and the monitors' readers: State(), the same
/// policies (a separate name because every service writes it, and readers apply the
/// highest-(state, stamp) rule of idl/job.idl).
Qos Status();

/// JobStatus on the readers (the monitors' and the services'): Status() with HISTORY
/// KEEP_LAST kStatusDepth per instance (RESOURCE_LIMITS max_samples_per_instance the same,
/// max_samples kMaxJobs x kStatusDepth). Several services write a job's status; with one
/// sample per instance at the reader, the latest-arriving sample would replace the others
/// before they are taken — a late joiner could get a writer's old DECOMPOSING after another
/// writer's CANCELLED and never see the cancel. The depth keeps one per writer until
/// taken, and the reader applies the highest-(state, stamp) rule.
Qos StatusReader();

/// WorkAssignment (keyless), on the dispatcher's writer and each worker's reader, in the
/// worker's partition:
/// - RELIABILITY RELIABLE, max_blocking_time 1 s: a batch is never lost silently; a
///   worker that holds its queue full blocks the dispatcher's write at most 1 s
///   (DDS_RETCODE_TIMEOUT), and the dispatcher sends the batch elsewhere
/// - DURABILITY VOLATILE: a batch is for a worker that is there now; a restarted worker
///   gets new batches, the lost ones are re-sent after their deadline
/// - HISTORY KEEP_ALL: every batch is delivered, none replaces another
/// - RESOURCE_LIMITS max_samples = 64 (max_instances 1, the one keyless instance): the
///   batches queued at a reader or unacknowledged at a writer; the bound is the
///   back-pressure (a worker holds at most its slots, a few batches)
Qos Work();

/// SimResults (keyless), on the workers' writers and the candidates service's and
/// ranker's readers: the policies of Work(), with max_samples = 256 (results of many
/// workers queue at one reader).
Qos Results();

/// WorkerStatus, on each worker's writer and the dispatcher's and CLI's readers:
/// - RELIABILITY RELIABLE, max_blocking_time 1 s
/// - DURABILITY TRANSIENT_LOCAL, HISTORY KEEP_LAST 1 per instance (worker_id): a reader
///   joining late sees every live worker at once
/// - RESOURCE_LIMITS max_instances = max_samples = kMaxWorkers, 1 sample per instance
/// - LIVELINESS AUTOMATIC, lease 1 s: a worker process that dies (or loses the network)
///   turns NOT_ALIVE_NO_WRITERS at its readers about 1 s later, so its batches can be
///   re-sent
/// - DEADLINE 3 s: a worker publishes at least once a second; one whose main loop hangs
///   (its participant still asserting liveliness) makes its readers' REQUESTED_DEADLINE
///   _MISSED fire
/// - WRITER_DATA_LIFECYCLE autodispose_unregistered_instances = false: needed for the
///   NOT_ALIVE_NO_WRITERS above (docs/dds.md §4); a worker stopping cleanly disposes its
///   instance itself
Qos Heartbeat();

}  // namespace qos
}  // namespace dtgrasp::transport
