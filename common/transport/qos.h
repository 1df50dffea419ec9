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

/// JobRequest, on both the submitter's writer and the decomposer's reader:
/// - RELIABILITY RELIABLE, max_blocking_time 10 s: a request carries a mesh of up to
///   tens of MB, fragmented; large samples must be reliable (a best-effort reader drops
///   the whole sample when one fragment is lost), and the bound keeps a frozen reader
///   from blocking the submitter forever.
/// - DURABILITY TRANSIENT_LOCAL: a decomposer started after the submitter still gets
///   the job, for as long as the submitter's writer exists (nothing outlives it).
/// - HISTORY KEEP_LAST 1 per instance: one instance per job_id; a job re-sent with the
///   same id replaces the previous one.
/// - WRITER_DATA_LIFECYCLE autodispose_unregistered_instances = false: a submitter
///   that exits does not dispose (cancel) its jobs; readers see NOT_ALIVE_NO_WRITERS.
Qos Jobs();

/// JobStatus (and later per-job state topics), on the services' writers and the
/// monitors' readers:
/// - RELIABILITY RELIABLE, max_blocking_time 1 s
/// - DURABILITY TRANSIENT_LOCAL: a monitor joining late gets every job's latest state
///   at once
/// - HISTORY KEEP_LAST 1 per instance (job_id): only the latest state matters
/// - WRITER_DATA_LIFECYCLE autodispose_unregistered_instances = false: a service that
///   stops leaves the jobs' last states alive-but-writerless (NOT_ALIVE_NO_WRITERS),
///   not disposed
Qos Status();

}  // namespace qos
}  // namespace dtgrasp::transport
