#pragma once
// Small RAII wrappers over Cyclone DDS's C API (Debian 12 packages no C++ binding): a
// participant, typed topics, and writers and readers of the idlc-generated C types
// (idl/*.idl, "dtgrasp.h"). Matching and data are awaited on waitsets with a
// timeout, never by polling.
//
// Lifetimes: a Topic, Writer or Reader must not outlive its Participant (Cyclone deletes
// children with their participant), and a Loan must not outlive its Reader.
// Threads: one Reader's waits and takes belong to one thread at a time.
//
// Every process that creates a Participant must run with CYCLONEDDS_URI naming a
// configuration — for tests and local runs the loopback one, through
// scripts/with-loopback-dds.

#include <dds/dds.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "transport/qos.h"

namespace dtgrasp::transport {

/// A Cyclone call failed. what() is "<call>: <dds_strretcode(code)> (dds_return_t
/// <code>)", e.g. "dds_create_topic(x*): Bad Parameter (dds_return_t -3)"; code() is
/// the (negative) DDS_RETCODE_* value.
class DdsError : public std::runtime_error {
 public:
  DdsError(std::string_view call, dds_return_t code);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

namespace internal {

/// Returns rc when rc >= 0; throws DdsError(call, rc) otherwise.
dds_return_t Check(dds_return_t rc, std::string_view call);

/// A broken invariant (our bug): prints file:line and what, then aborts.
[[noreturn]] void Abort(const char* file, int line, std::string_view what);

enum class MatchKind { kPublication, kSubscription };

/// Current matched count of a writer (kPublication) or reader (kSubscription).
std::uint32_t MatchedCount(dds_entity_t entity, MatchKind kind);

/// Waits on a waitset until `entity` matches at least `count` peers or `timeout`
/// passes; true when matched.
bool WaitForMatch(dds_entity_t entity, MatchKind kind, std::uint32_t count,
                  std::chrono::nanoseconds timeout);

/// A relative timeout for dds_waitset_wait: clamped at 0, std::nanoseconds::max() is
/// DDS_INFINITY.
dds_duration_t ToDuration(std::chrono::nanoseconds timeout);

}  // namespace internal

/// Owns one DDS entity handle and deletes it (with its children) on destruction.
/// Move-only; a default-constructed or moved-from Entity owns nothing.
class Entity {
 public:
  Entity() = default;
  /// Takes ownership of `handle` (> 0).
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }

  dds_entity_t handle() const { return handle_; }

 private:
  // The result is ignored: it fails only for an entity already deleted with its parent.
  void Reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

  dds_entity_t handle_ = 0;
};

/// A domain participant: one per process and domain.
class Participant {
 public:
  /// Joins `domain` (0..230; DDS_DOMAIN_DEFAULT: the configuration's default) with the
  /// configuration CYCLONEDDS_URI names.
  /// Throws DdsError when Cyclone refuses, e.g. an invalid configuration or no free
  /// participant index (more processes than MaxAutoParticipantIndex).
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

/// The partition of worker `worker_id`'s WorkAssignments: "worker-<id>"
/// (dtgrasp_msg_WORKER_PARTITION_PREFIX, idl/work.idl).
std::string WorkerPartition(std::string_view worker_id);

namespace internal {

/// For a non-empty `partition`: a publisher (kPublication) or subscriber (kSubscription)
/// of `participant` in that one partition (PARTITION QoS, dds_qset_partition1); for an
/// empty one, an empty Entity (the writer or reader then belongs to the participant and
/// the default partition ""). Throws DdsError.
Entity PartitionScope(const Participant& participant, std::string_view partition, MatchKind kind);

/// The parent of a writer or reader: its scope when it has one, else the participant.
inline dds_entity_t Parent(const Participant& participant, const Entity& scope) {
  return scope.handle() > 0 ? scope.handle() : participant.handle();
}

}  // namespace internal

/// A topic of the idlc-generated C type T.
template <typename T>
class Topic {
 public:
  /// `descriptor` is T's generated descriptor: dtgrasp_msg_JobRequest_desc for
  /// T = dtgrasp_msg_JobRequest (a descriptor of another size aborts: our bug). `name`
  /// is the topic name, e.g. dtgrasp_msg_JOB_REQUEST_TOPIC.
  /// Throws DdsError, e.g. for an invalid name or a name already used with another type.
  Topic(const Participant& participant, const dds_topic_descriptor_t& descriptor,
        const std::string& name)
      : descriptor_(&descriptor) {
    if (descriptor.m_size != sizeof(T)) {
      internal::Abort(__FILE__, __LINE__,
                      "descriptor " + std::string(descriptor.m_typename) +
                          " does not describe the C type of this Topic");
    }
    entity_ = Entity(internal::Check(
        dds_create_topic(participant.handle(), &descriptor, name.c_str(), nullptr, nullptr),
        "dds_create_topic(" + name + ")"));
  }

  dds_entity_t handle() const { return entity_.handle(); }
  const dds_topic_descriptor_t& descriptor() const { return *descriptor_; }

 private:
  const dds_topic_descriptor_t* descriptor_;
  Entity entity_;
};

/// A writer of T with an explicit QoS profile (transport/qos.h), in the default partition
/// or, given a `partition` (e.g. WorkerPartition(id)), in that one only: it then reaches
/// only readers in the same partition.
template <typename T>
class Writer {
 public:
  /// Throws DdsError.
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos,
         std::string_view partition = {})
      : publisher_(internal::PartitionScope(participant, partition, internal::MatchKind::kPublication)),
        entity_(internal::Check(dds_create_writer(internal::Parent(participant, publisher_),
                                                  topic.handle(), qos.get(), nullptr),
                                "dds_create_writer")) {}

  /// Publishes `sample`; Cyclone serialises (copies) it before returning, so sequences
  /// may borrow caller memory (transport/sequence.h).
  /// Throws DdsError: DDS_RETCODE_TIMEOUT when a reliable reader stayed behind for the
  /// profile's max_blocking_time, DDS_RETCODE_BAD_PARAMETER for a sample that does not
  /// serialise (e.g. a bounded string or sequence over its bound).
  void Write(const T& sample) { internal::Check(dds_write(entity_.handle(), &sample), "dds_write"); }

  /// Disposes the instance whose key fields `key` holds (the other fields are not read):
  /// readers see it NOT_ALIVE_DISPOSED and the writer drops its history. Throws DdsError.
  void Dispose(const T& key) { internal::Check(dds_dispose(entity_.handle(), &key), "dds_dispose"); }

  /// Unregisters the instance whose key fields `key` holds: the writer drops its history
  /// of it, without disposing it (another writer of the instance still serves it; with
  /// none, readers see NOT_ALIVE_NO_WRITERS). Throws DdsError.
  void Unregister(const T& key) {
    internal::Check(dds_unregister_instance(entity_.handle(), &key), "dds_unregister_instance");
  }

  /// Readers currently matched.
  std::uint32_t MatchedReaders() const {
    return internal::MatchedCount(entity_.handle(), internal::MatchKind::kPublication);
  }

  /// Waits until at least `count` readers are matched; false when `timeout` passes
  /// first. Matched means discovered with compatible QoS, not "has received data".
  bool WaitForReaders(std::uint32_t count, std::chrono::nanoseconds timeout) {
    return internal::WaitForMatch(entity_.handle(), internal::MatchKind::kPublication, count,
                                  timeout);
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity publisher_;  // empty in the default partition
  Entity entity_;     // declared after publisher_: deleted before it
};

template <typename T>
class Reader;

/// Samples on loan from a Reader: valid until Release() or destruction, which return
/// them (dds_return_loan). Move-only.
template <typename T>
class Loan {
 public:
  Loan() = default;
  ~Loan() { Release(); }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  Loan(Loan&& other) noexcept
      : reader_(std::exchange(other.reader_, 0)),
        samples_(std::move(other.samples_)),
        infos_(std::move(other.infos_)) {
    other.samples_.clear();
    other.infos_.clear();
  }
  Loan& operator=(Loan&& other) noexcept {
    if (this != &other) {
      Release();
      reader_ = std::exchange(other.reader_, 0);
      samples_ = std::move(other.samples_);
      infos_ = std::move(other.infos_);
      other.samples_.clear();
      other.infos_.clear();
    }
    return *this;
  }

  std::size_t size() const { return infos_.size(); }
  bool empty() const { return infos_.empty(); }
  /// Sample i < size(). Only its key fields are meaningful unless info(i).valid_data
  /// (an invalid sample reports a disposed or writerless instance).
  const T& operator[](std::size_t i) const { return *static_cast<const T*>(samples_[i]); }
  const dds_sample_info_t& info(std::size_t i) const { return infos_[i]; }

  /// Returns the samples to the reader now (the destructor does it otherwise).
  void Release() {
    if (reader_ > 0 && !samples_.empty()) {
      const dds_return_t rc =
          dds_return_loan(reader_, samples_.data(), static_cast<int32_t>(samples_.size()));
      if (rc < 0) internal::Abort(__FILE__, __LINE__, "dds_return_loan failed: Loan outlived its Reader?");
    }
    reader_ = 0;
    samples_.clear();
    infos_.clear();
  }

 private:
  friend class Reader<T>;
  dds_entity_t reader_ = 0;
  std::vector<void*> samples_;
  std::vector<dds_sample_info_t> infos_;
};

/// A T owned by the caller: zero-initialised, filled by Reader::TakeOne, its contents
/// (sequences, unbounded strings) freed by dds_sample_free on destruction. Not copyable
/// or movable (Cyclone may own buffers inside it).
template <typename T>
class Sample {
 public:
  explicit Sample(const dds_topic_descriptor_t& descriptor) : descriptor_(&descriptor) {
    if (descriptor.m_size != sizeof(T)) {
      internal::Abort(__FILE__, __LINE__,
                      "descriptor " + std::string(descriptor.m_typename) +
                          " does not describe the C type of this Sample");
    }
  }
  ~Sample() { dds_sample_free(&value_, descriptor_, DDS_FREE_CONTENTS); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;

  const T& get() const { return value_; }
  const T* operator->() const { return &value_; }
  const dds_topic_descriptor_t& descriptor() const { return *descriptor_; }

 private:
  friend class Reader<T>;
  const dds_topic_descriptor_t* descriptor_;
  T value_{};
};

/// A reader of T with an explicit QoS profile (transport/qos.h), in the default partition
/// or, given a `partition`, in that one only: it then receives only from writers in it.
template <typename T>
class Reader {
 public:
  /// Throws DdsError.
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos,
         std::string_view partition = {})
      : descriptor_(&topic.descriptor()),
        subscriber_(internal::PartitionScope(participant, partition, internal::MatchKind::kSubscription)),
        entity_(internal::Check(dds_create_reader(internal::Parent(participant, subscriber_),
                                                  topic.handle(), qos.get(), nullptr),
                                "dds_create_reader")),
        waitset_(internal::Check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {
    // Deleted with the reader (its parent); triggers while unread samples are present.
    const dds_entity_t condition = internal::Check(
        dds_create_readcondition(entity_.handle(), DDS_NOT_READ_SAMPLE_STATE |
                                                       DDS_ANY_VIEW_STATE |
                                                       DDS_ANY_INSTANCE_STATE),
        "dds_create_readcondition");
    internal::Check(dds_waitset_attach(waitset_.handle(), condition, condition),
                    "dds_waitset_attach");
  }

  /// Writers currently matched.
  std::uint32_t MatchedWriters() const {
    return internal::MatchedCount(entity_.handle(), internal::MatchKind::kSubscription);
  }

  /// Waits until at least `count` writers are matched; false when `timeout` passes first.
  bool WaitForWriters(std::uint32_t count, std::chrono::nanoseconds timeout) {
    return internal::WaitForMatch(entity_.handle(), internal::MatchKind::kSubscription, count,
                                  timeout);
  }

  /// Waits until a sample not yet taken is available; false when `timeout` passes first.
  /// Returns at once when one already is.
  bool WaitForData(std::chrono::nanoseconds timeout) {
    const dds_return_t n = internal::Check(
        dds_waitset_wait(waitset_.handle(), nullptr, 0, internal::ToDuration(timeout)),
        "dds_waitset_wait");
    return n > 0;
  }

  /// Takes up to `max_samples` (>= 1) samples on loan, without waiting; empty when none.
  /// Includes invalid samples (instance state changes): check info(i).valid_data.
  /// Throws DdsError.
  Loan<T> Take(std::size_t max_samples = 16) {
    Loan<T> loan;
    loan.samples_.assign(max_samples, nullptr);  // samples_[0] == nullptr: loan, please
    loan.infos_.resize(max_samples);
    const auto max = static_cast<std::uint32_t>(max_samples);
    const dds_return_t n = internal::Check(
        dds_take(entity_.handle(), loan.samples_.data(), loan.infos_.data(), max, max),
        "dds_take");
    // With no data Cyclone has already taken its loan back.
    loan.samples_.resize(static_cast<std::size_t>(n));
    loan.infos_.resize(static_cast<std::size_t>(n));
    if (n > 0) loan.reader_ = entity_.handle();
    return loan;
  }

  /// Takes one sample into `*sample` (replacing its contents), without waiting; false
  /// when none is available. The sample may be invalid (an instance state change):
  /// check info->valid_data. Precondition: sample != nullptr, made for this reader's
  /// type. Throws DdsError.
  bool TakeOne(Sample<T>* sample, dds_sample_info_t* info) {
    if (sample->descriptor_ != descriptor_) {
      internal::Abort(__FILE__, __LINE__, "Sample of another topic type passed to TakeOne");
    }
    void* buffer = &sample->value_;
    dds_sample_info_t local_info;
    const dds_return_t n = internal::Check(
        dds_take(entity_.handle(), &buffer, info != nullptr ? info : &local_info, 1, 1),
        "dds_take");
    return n > 0;
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  const dds_topic_descriptor_t* descriptor_;
  Entity subscriber_;  // empty in the default partition
  Entity entity_;      // the reader (and its read condition); deleted before subscriber_
  Entity waitset_;     // declared after entity_: deleted before it
};

}  // namespace dtgrasp::transport
