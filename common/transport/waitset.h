#pragma once
// One waitset for a service's whole loop: it wakes when any attached reader has samples
// not yet taken, when a guard condition is triggered (a stop request), or at a timeout
// (the next deadline). No sleep-polling.

#include <dds/dds.h>

#include <chrono>

#include "transport/dds.h"

namespace dtgrasp::transport {

/// A DDS guard condition: set by Trigger (from any thread), cleared by Reset.
class GuardCondition {
 public:
  /// Throws DdsError.
  explicit GuardCondition(const Participant& participant);
  void Trigger();
  void Reset();
  bool triggered() const;
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

class Waitset {
 public:
  /// Throws DdsError.
  explicit Waitset(const Participant& participant);

  /// Wakes Wait while `reader` holds samples not yet read or taken (data or instance
  /// state changes: any view and instance state). The condition belongs to the reader:
  /// the reader must outlive the Waitset's use. Throws DdsError.
  template <typename T>
  void Attach(const Reader<T>& reader) {
    AttachReader(reader.handle());
  }
  /// Wakes Wait while `guard` is triggered. Throws DdsError.
  void Attach(const GuardCondition& guard);

  /// Waits until an attached condition holds or `timeout` passes (std::nanoseconds::max():
  /// no timeout; <= 0: just looks). True when a condition holds. Throws DdsError.
  bool Wait(std::chrono::nanoseconds timeout);

 private:
  void AttachReader(dds_entity_t reader);

  Entity entity_;
};

}  // namespace dtgrasp::transport
