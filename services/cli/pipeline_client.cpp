#include "pipeline_client.h"

#include <algorithm>
#include <string>

#include "format.h"
#include "service.h"
#include "shared_options.h"
#include "transport/qos.h"

namespace dtgrasp::cli {

namespace {

transport::Participant Join(int domain) {
  service::ConfigureDds("dtgrasp");
  return transport::Participant(domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain));
}

}  // namespace

void AddDomainOption(CLI::App* cmd, int* domain) {
  cmd->add_option("--domain", *domain, "DDS domain id of the pipeline (default: the configuration's)")
      ->check(CLI::Range(0, 230));
}

PipelineClient::PipelineClient(int domain)
    : participant(Join(domain)), topics(participant) {}

const messages::JobStatus* JobStatuses::Add(const dtgrasp_msg_JobStatus& sample, const dds_sample_info_t& info) {
  if (!info.valid_data) return nullptr;
  messages::JobStatus status;
  try {
    status = messages::DecodeJobStatus(sample);
  } catch (const messages::BadSample& e) {
    Warn(std::string("a JobStatus that does not decode was ignored: ") + e.what());
    return nullptr;
  }
  const auto it = jobs_.find(status.job_id);
  if (it != jobs_.end() && !messages::Supersedes(status, it->second)) return nullptr;
  messages::JobStatus& kept = jobs_[status.job_id];
  kept = std::move(status);
  return &kept;
}

const messages::JobStatus* JobStatuses::Find(const std::string& job) const {
  const auto it = jobs_.find(job);
  return it == jobs_.end() ? nullptr : &it->second;
}

std::vector<messages::JobStatus> JobStatuses::ByStamp() const {
  std::vector<messages::JobStatus> out;
  for (const auto& [id, status] : jobs_) out.push_back(status);
  std::stable_sort(out.begin(), out.end(),
                   [](const messages::JobStatus& a, const messages::JobStatus& b) { return a.stamp_us < b.stamp_us; });
  return out;
}

void LiveWorkers::Add(const dtgrasp_msg_WorkerStatus& sample, const dds_sample_info_t& info) {
  const std::string id(transport::GetString(sample.worker_id));
  if (info.instance_state != DDS_IST_ALIVE) {
    workers_.erase(id);
    return;
  }
  if (!info.valid_data) return;
  try {
    workers_[id] = messages::DecodeWorkerStatus(sample);
  } catch (const messages::BadSample& e) {
    Warn(std::string("a WorkerStatus that does not decode was ignored: ") + e.what());
  }
}

std::vector<messages::WorkerStatus> LiveWorkers::List() const {
  std::vector<messages::WorkerStatus> out;
  for (const auto& [id, status] : workers_) out.push_back(status);
  return out;
}

JobStatuses ReadStatuses(PipelineClient& client, bool* services_seen, const Settle& settle) {
  transport::Reader<dtgrasp_msg_JobStatus> reader(client.participant, client.topics.job_status, transport::qos::StatusReader());
  JobStatuses statuses;
  const bool seen = ReadSettled<dtgrasp_msg_JobStatus>(
      reader,
      [&](const dtgrasp_msg_JobStatus& s, const dds_sample_info_t& info) {
        statuses.Add(s, info);
        return false;
      },
      settle);
  if (services_seen != nullptr) *services_seen = seen;
  return statuses;
}

std::vector<messages::WorkerStatus> ReadWorkers(PipelineClient& client, bool* services_seen, const Settle& settle) {
  transport::Reader<dtgrasp_msg_WorkerStatus> reader(client.participant, client.topics.worker_status,
                                                      transport::qos::Heartbeat());
  LiveWorkers workers;
  const bool seen = ReadSettled<dtgrasp_msg_WorkerStatus>(
      reader,
      [&](const dtgrasp_msg_WorkerStatus& s, const dds_sample_info_t& info) {
        workers.Add(s, info);
        return false;
      },
      settle);
  if (services_seen != nullptr) *services_seen = seen;
  return workers.List();
}

std::optional<messages::TreeMessage> ReadTree(PipelineClient& client, const std::string& job, const Settle& settle) {
  transport::Reader<dtgrasp_msg_DecompositionTree> reader(client.participant, client.topics.tree, transport::qos::State());
  return ReadJobSample<dtgrasp_msg_DecompositionTree, messages::TreeMessage>(
      reader, job, [](const dtgrasp_msg_DecompositionTree& s) { return messages::DecodeTree(s); }, settle);
}

std::optional<messages::PlanRounds> ReadRounds(PipelineClient& client, const std::string& job,
                                               const Settle& settle) {
  transport::Reader<dtgrasp_msg_PlanRounds> reader(client.participant, client.topics.rounds, transport::qos::State());
  return ReadJobSample<dtgrasp_msg_PlanRounds, messages::PlanRounds>(
      reader, job, [](const dtgrasp_msg_PlanRounds& s) { return messages::DecodePlanRounds(s); }, settle);
}

std::optional<messages::GraspSet> ReadGraspSet(PipelineClient& client, const std::string& job,
                                               const Settle& settle) {
  transport::Reader<dtgrasp_msg_GraspSet> reader(client.participant, client.topics.grasp_set, transport::qos::State());
  return ReadJobSample<dtgrasp_msg_GraspSet, messages::GraspSet>(
      reader, job, [](const dtgrasp_msg_GraspSet& s) { return messages::DecodeGraspSet(s); }, settle);
}

std::string UnknownJob(const std::string& job, bool services_seen, const Settle& settle) {
  if (!services_seen) {
    return "no job '" + job + "': no dtgrasp service answered within " +
           Number(static_cast<double>(settle.bound.count()) / 1000.0) +
           " s: is the pipeline running (dtgrasp up)?";
  }
  return "no job '" + job + "' is known to the pipeline (dtgrasp status lists the jobs)";
}

}  // namespace dtgrasp::cli
