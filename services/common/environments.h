#pragma once
// The environments (idl/environment.idl) a service holds for the jobs that name them:
// the decomposer (which republishes them), the candidates service (culling) and the sim
// workers (obstacles). Header-only: each service links dtgrasp::messages.

#include <map>
#include <string>
#include <string_view>

#include "messages/environment.h"
#include "messages/job.h"
#include "service.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"
#include "transport/waitset.h"

namespace dtgrasp::service {

class EnvironmentStore {
 public:
  EnvironmentStore(std::string_view service, const transport::Participant& participant, const Topics& topics)
      : service_(service), reader_(participant, topics.environment, transport::qos::Environments()) {}

  void AttachTo(transport::Waitset& waitset) { waitset.Attach(reader_); }

  /// Takes what arrived: each sample decoded and held by its id (a newer one replaces
  /// it); one that does not decode is remembered with its reason. One that is disposed,
  /// or that no writer serves any more (the decomposer unregisters an environment once no
  /// live job names it, and its submitter has gone), is dropped: memory stays bounded by
  /// the environments in use.
  void Drain() {
    for (auto loan = reader_.Take(1); !loan.empty(); loan = reader_.Take(1)) {
      const std::string id(transport::GetString(loan[0].environment_id));
      if (!loan.info(0).valid_data) {
        const dds_instance_state_t state = loan.info(0).instance_state;
        if ((state == DDS_IST_NOT_ALIVE_DISPOSED || state == DDS_IST_NOT_ALIVE_NO_WRITERS) && held_.erase(id) > 0) {
          Log(service_, "", "environment '" + id + "' dropped: no longer published");
        }
        bad_.erase(id);
        continue;
      }
      if (const auto it = held_.find(id); it != held_.end() && it->second.stamp_us == loan[0].stamp_us) continue;
      try {
        messages::Environment e = messages::DecodeEnvironment(loan[0]);
        Log(service_, "", "environment '" + id + "' received: " + std::to_string(e.bytes.size()) + " bytes, hash " + e.hash);
        bad_.erase(id);
        held_[id] = std::move(e);
      } catch (const std::exception& e) {
        Log(service_, "", "environment '" + id + "' refused: " + e.what());
        held_.erase(id);
        bad_[id] = e.what();
      }
    }
  }

  /// The environment `job` names, when held with the job's hash. Otherwise null, and
  /// `problem` says why the job cannot run (the environment is corrupt, or holds other
  /// bytes than the job was submitted with), or is left empty when it has not come yet.
  const messages::Environment* For(const messages::Job& job, std::string* problem) const {
    problem->clear();
    if (const auto bad = bad_.find(job.environment_id); bad != bad_.end()) {
      *problem = "environment '" + job.environment_id + "' is not a valid octree: " + bad->second;
      return nullptr;
    }
    const auto it = held_.find(job.environment_id);
    if (it == held_.end()) return nullptr;
    if (it->second.hash != job.environment_hash) {
      *problem = "environment '" + job.environment_id + "' has hash " + it->second.hash + ", not the job's " +
                 job.environment_hash + " (it changed since the job was submitted: submit it again)";
      return nullptr;
    }
    return &it->second;
  }

 private:
  std::string service_;
  transport::Reader<dtgrasp_msg_Environment> reader_;
  std::map<std::string, messages::Environment> held_;
  std::map<std::string, std::string> bad_;
};

}  // namespace dtgrasp::service
