#include "transport/dds.h"

#include "dtgrasp.h"

#include <cstdio>
#include <cstdlib>
#include <limits>

namespace dtgrasp::transport {

DdsError::DdsError(std::string_view call, dds_return_t code)
    : std::runtime_error(std::string(call) + ": " + dds_strretcode(code) + " (dds_return_t " +
                         std::to_string(code) + ")"),
      code_(code) {}

Participant::Participant(dds_domainid_t domain)
    : entity_(internal::Check(dds_create_participant(domain, nullptr, nullptr),
                              "dds_create_participant(domain " +
                                  (domain == DDS_DOMAIN_DEFAULT ? std::string("default")
                                                                : std::to_string(domain)) +
                                  ")")) {}

std::string WorkerPartition(std::string_view worker_id) {
  return dtgrasp_msg_WORKER_PARTITION_PREFIX + std::string(worker_id);
}

namespace internal {

Entity PartitionScope(const Participant& participant, std::string_view partition, MatchKind kind) {
  if (partition.empty()) return Entity();
  Qos qos;
  const std::string name(partition);
  dds_qset_partition1(qos.get(), name.c_str());
  if (kind == MatchKind::kPublication) {
    return Entity(Check(dds_create_publisher(participant.handle(), qos.get(), nullptr),
                        "dds_create_publisher(partition " + name + ")"));
  }
  return Entity(Check(dds_create_subscriber(participant.handle(), qos.get(), nullptr),
                      "dds_create_subscriber(partition " + name + ")"));
}

dds_return_t Check(dds_return_t rc, std::string_view call) {
  if (rc < 0) throw DdsError(call, rc);
  return rc;
}

void Abort(const char* file, int line, std::string_view what) {
  std::fprintf(stderr, "%s:%d: %.*s\n", file, line, static_cast<int>(what.size()), what.data());
  std::abort();
}

dds_duration_t ToDuration(std::chrono::nanoseconds timeout) {
  if (timeout == std::chrono::nanoseconds::max()) return DDS_INFINITY;
  if (timeout.count() < 0) return 0;
  return static_cast<dds_duration_t>(timeout.count());
}

std::uint32_t MatchedCount(dds_entity_t entity, MatchKind kind) {
  if (kind == MatchKind::kPublication) {
    dds_publication_matched_status_t status;
    Check(dds_get_publication_matched_status(entity, &status),
          "dds_get_publication_matched_status");
    return status.current_count;
  }
  dds_subscription_matched_status_t status;
  Check(dds_get_subscription_matched_status(entity, &status),
        "dds_get_subscription_matched_status");
  return status.current_count;
}

bool WaitForMatch(dds_entity_t entity, MatchKind kind, std::uint32_t count,
                  std::chrono::nanoseconds timeout) {
  const dds_entity_t participant = Check(dds_get_participant(entity), "dds_get_participant");
  const Entity waitset(Check(dds_create_waitset(participant), "dds_create_waitset"));
  // The entity triggers the waitset on every enabled status (a reader's DATA_AVAILABLE
  // would wake it at once and keep it awake): enable only the matched status while
  // waiting, and restore the mask afterwards.
  uint32_t saved_mask = 0;
  Check(dds_get_status_mask(entity, &saved_mask), "dds_get_status_mask");
  Check(dds_set_status_mask(entity, kind == MatchKind::kPublication
                                        ? DDS_PUBLICATION_MATCHED_STATUS
                                        : DDS_SUBSCRIPTION_MATCHED_STATUS),
        "dds_set_status_mask");
  struct RestoreMask {
    dds_entity_t entity;
    uint32_t mask;
    ~RestoreMask() { dds_set_status_mask(entity, mask); }
  } restore{entity, saved_mask};
  Check(dds_waitset_attach(waitset.handle(), entity, entity), "dds_waitset_attach");

  // Reading the status resets its trigger, so a match after the read triggers the
  // waitset again: no change is missed between the check and the wait.
  const bool infinite = timeout == std::chrono::nanoseconds::max();
  const auto deadline = infinite ? std::chrono::steady_clock::time_point::max()
                                 : std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (MatchedCount(entity, kind) >= count) return true;
    auto left = std::chrono::nanoseconds::max();
    if (!infinite) {
      left = deadline - std::chrono::steady_clock::now();
      if (left.count() <= 0) return false;
    }
    Check(dds_waitset_wait(waitset.handle(), nullptr, 0, ToDuration(left)), "dds_waitset_wait");
  }
}

}  // namespace internal
}  // namespace dtgrasp::transport
