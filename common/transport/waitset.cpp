#include "transport/waitset.h"

namespace dtgrasp::transport {

GuardCondition::GuardCondition(const Participant& participant)
    : entity_(internal::Check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

void GuardCondition::Trigger() { internal::Check(dds_set_guardcondition(entity_.handle(), true), "dds_set_guardcondition"); }

void GuardCondition::Reset() { internal::Check(dds_set_guardcondition(entity_.handle(), false), "dds_set_guardcondition"); }

bool GuardCondition::triggered() const {
  bool value = false;
  internal::Check(dds_read_guardcondition(entity_.handle(), &value), "dds_read_guardcondition");
  return value;
}

Waitset::Waitset(const Participant& participant)
    : entity_(internal::Check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void Waitset::AttachReader(dds_entity_t reader) {
  const dds_entity_t condition = internal::Check(
      dds_create_readcondition(reader, DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE),
      "dds_create_readcondition");
  internal::Check(dds_waitset_attach(entity_.handle(), condition, condition), "dds_waitset_attach");
}

void Waitset::Attach(const GuardCondition& guard) {
  internal::Check(dds_waitset_attach(entity_.handle(), guard.handle(), guard.handle()), "dds_waitset_attach");
}

bool Waitset::Wait(std::chrono::nanoseconds timeout) {
  const dds_return_t n =
      internal::Check(dds_waitset_wait(entity_.handle(), nullptr, 0, internal::ToDuration(timeout)), "dds_waitset_wait");
  return n > 0;
}

}  // namespace dtgrasp::transport
