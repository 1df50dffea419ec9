#include "transport/qos.h"

#include <cstdio>
#include <cstdlib>
#include <utility>

namespace dtgrasp::transport {
namespace {

dds_qos_t* CreateOrAbort() {
  dds_qos_t* qos = dds_create_qos();
  if (qos == nullptr) {  // only on out of memory
    std::fprintf(stderr, "%s:%d: dds_create_qos returned null\n", __FILE__, __LINE__);
    std::abort();
  }
  return qos;
}

}  // namespace

Qos::Qos() : qos_(CreateOrAbort()) {}

Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos::Qos(const Qos& other) : qos_(other.qos_ ? CreateOrAbort() : nullptr) {
  if (qos_ != nullptr) dds_copy_qos(qos_, other.qos_);
}

Qos& Qos::operator=(const Qos& other) {
  if (this != &other) *this = Qos(other);
  return *this;
}

Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}

Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}

namespace qos {

Qos Reliable(std::int32_t depth) {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

namespace {

// RELIABLE with the given blocking bound, TRANSIENT_LOCAL, KEEP_LAST 1, bounded instances,
// no autodispose: the common part of the per-instance state profiles.
Qos LatestPerInstance(dds_duration_t max_blocking, std::int32_t max_instances) {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, max_blocking);
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_resource_limits(q.get(), max_instances, max_instances, 1);
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

// RELIABLE (1 s), VOLATILE, KEEP_ALL, at most max_samples: the keyless work streams.
Qos BoundedStream(std::int32_t max_samples) {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_resource_limits(q.get(), max_samples, 1, max_samples);
  return q;
}

}  // namespace

Qos Jobs() { return LatestPerInstance(DDS_SECS(10), kMaxQueuedRequests); }

Qos Environments() { return LatestPerInstance(DDS_SECS(10), kMaxEnvironments); }

Qos State(std::int32_t max_instances) { return LatestPerInstance(DDS_SECS(1), max_instances); }

Qos Status() { return State(); }

Qos StatusReader() {
  Qos q = State();
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kStatusDepth);
  dds_qset_resource_limits(q.get(), kMaxJobs * kStatusDepth, kMaxJobs, kStatusDepth);
  return q;
}

Qos Work() { return BoundedStream(64); }

Qos Results() { return BoundedStream(256); }

Qos Heartbeat() {
  Qos q = LatestPerInstance(DDS_SECS(1), kMaxWorkers);
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  dds_qset_deadline(q.get(), DDS_SECS(3));
  return q;
}

}  // namespace qos
}  // namespace dtgrasp::transport
