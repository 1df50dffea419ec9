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

Qos Jobs() {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

Qos Status() {
  Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

}  // namespace qos
}  // namespace dtgrasp::transport
