// dtgrasp status [JOB] [--json]; dtgrasp result JOB [-o DIR] [--json];
// dtgrasp cancel JOB [--reason TEXT] [--timeout S]; dtgrasp workers [--json]
// (all [--domain N]).

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "format.h"
#include "messages/job.h"
#include "pipeline_client.h"
#include "pipeline_result.h"
#include "service.h"
#include "shared_options.h"
#include "transport/qos.h"
#include "transport/waitset.h"
#include "views.h"

namespace dtgrasp::cli {

namespace {

struct JobOptions {
  std::string job;
  std::string output;
  std::string reason = "requested with dtgrasp cancel";
  double timeout = 10.0;
  bool json = false;
  int domain = -1;
};

const char* kSettleNote =
    "Reads the services' transient-local samples until they settle: until writers are matched and no sample "
    "has come for 0.25 s, at least 1 s and at most 2 s (with no service running it takes the 2 s).";

/// The job's status, or throws "no job ..." (exit 1).
messages::JobStatus KnownJob(PipelineClient& client, const std::string& job) {
  bool seen = false;
  const JobStatuses statuses = ReadStatuses(client, &seen);
  const messages::JobStatus* status = statuses.Find(job);
  if (status == nullptr) throw std::runtime_error(UnknownJob(job, seen));
  return *status;
}

}  // namespace

void RegisterStatus(CLI::App& app) {
  auto opts = std::make_shared<JobOptions>();
  CLI::App* cmd = app.add_subcommand("status", "Every job's latest status, or one job's in detail");
  cmd->footer(kSettleNote);
  cmd->add_option("job", opts->job, "Job id (default: every job)");
  cmd->add_flag("--json", opts->json, "One JSON document: an array of jobs, or the one job");
  AddDomainOption(cmd, &opts->domain);
  cmd->callback([opts]() {
    PipelineClient client(opts->domain);
    if (!opts->job.empty()) {
      const messages::JobStatus status = KnownJob(client, opts->job);
      std::cout << (opts->json ? JobJson(status) + "\n" : JobDetail(status));
      return;
    }
    bool seen = false;
    const std::vector<messages::JobStatus> jobs = ReadStatuses(client, &seen).ByStamp();
    if (opts->json) {
      std::cout << JobsJson(jobs) << "\n";
    } else if (jobs.empty()) {
      std::cout << (seen ? "no jobs\n" : "no jobs: no dtgrasp service answered (is the pipeline running? dtgrasp up)\n");
    } else {
      std::cout << JobTable(jobs, 0);
    }
  });
}

void RegisterResult(CLI::App& app) {
  auto opts = std::make_shared<JobOptions>();
  CLI::App* cmd = app.add_subcommand(
      "result", "A finished job's grasps (its GraspSet), printed as plan prints them");
  cmd->add_option("job", opts->job, "Job id")->required();
  cmd->add_option("-o,--output", opts->output,
                  "Directory to copy the ranker's archive to (grasps.json and grasps.pb, as plan -o writes them; "
                  "read from the GraspSet's archive_path, so on the ranker's host)");
  cmd->add_flag("--json", opts->json, "The GraspSet as JSON (totals, grasps with poses, joints, contacts)");
  AddDomainOption(cmd, &opts->domain);
  cmd->callback([opts]() {
    PrepareOutputDir(opts->output);
    PipelineClient client(opts->domain);
    const std::optional<messages::GraspSet> set = ReadGraspSet(client, opts->job);
    if (!set) {
      const messages::JobStatus status = KnownJob(client, opts->job);
      throw std::runtime_error("job " + opts->job + " is " + std::string(messages::ToString(status.state)) +
                               ": it has no result" +
                               (messages::Final(status.state) ? "" : " yet (dtgrasp status " + opts->job + ")"));
    }
    if (opts->json) std::cout << GraspSetJson(*set) << "\n";
    CheckSucceeded(*set);
    if (!opts->json) PrintResult(*set, nullptr, ReadRounds(client, opts->job), std::cout);
    if (!opts->output.empty()) CopyArchive(opts->output, *set, opts->json ? std::cerr : std::cout);
  });
}

void RegisterCancel(CLI::App& app) {
  auto opts = std::make_shared<JobOptions>();
  CLI::App* cmd = app.add_subcommand(
      "cancel", "Cancel a job (JobControl CANCEL) and wait for its status to become cancelled");
  cmd->add_option("job", opts->job, "Job id")->required();
  cmd->add_option("--reason", opts->reason, "Why, for the services' logs and the job's final message")
      ->default_val(opts->reason);
  cmd->add_option("--timeout", opts->timeout, "Seconds to wait for the confirmation")
      ->check(CLI::PositiveNumber)
      ->default_val(10);
  AddDomainOption(cmd, &opts->domain);
  cmd->callback([opts]() {
    PipelineClient client(opts->domain);
    const messages::JobStatus before = KnownJob(client, opts->job);
    if (messages::Final(before.state)) {
      throw std::runtime_error("job " + opts->job + " is already " + std::string(messages::ToString(before.state)) +
                               ": nothing to cancel");
    }
    transport::Reader<dtgrasp_msg_JobStatus> statuses(client.participant, client.topics.job_status,
                                                      transport::qos::StatusReader());
    transport::Writer<dtgrasp_msg_JobControl> writer(client.participant, client.topics.job_control, transport::qos::State());
    messages::JobControl control;
    control.job_id = opts->job;
    control.reason = opts->reason;
    control.stamp_us = service::NowMicros();
    writer.Write(messages::Encode(control));

    // The writer lives while we wait: the services read the command from its
    // transient-local history.
    JobStatuses tracker;
    messages::JobStatus latest = before;
    using Clock = std::chrono::steady_clock;
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opts->timeout));
    while (!messages::Final(latest.state)) {
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero() || !statuses.WaitForData(left)) break;
      const auto loan = statuses.Take(64);
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data || transport::GetString(loan[i].job_id) != opts->job) continue;
        if (const messages::JobStatus* s = tracker.Add(loan[i], loan.info(i));
            s != nullptr && messages::Supersedes(*s, latest)) {
          latest = *s;
        }
      }
    }
    if (latest.state == messages::JobState::kCancelled) {
      std::cout << "job " << opts->job << " cancelled" << (latest.message.empty() ? "" : ": " + latest.message)
                << "\n";
      return;
    }
    if (messages::Final(latest.state)) {
      throw std::runtime_error("job " + opts->job + " finished (" + std::string(messages::ToString(latest.state)) +
                               ") before the cancel took effect");
    }
    throw std::runtime_error("cancel of job " + opts->job + " sent, not confirmed within " + Number(opts->timeout) +
                             " s (its status: " + std::string(messages::ToString(latest.state)) + ")");
  });
}

void RegisterWorkers(CLI::App& app) {
  auto opts = std::make_shared<JobOptions>();
  CLI::App* cmd = app.add_subcommand("workers", "The live simulation workers (their WorkerStatus)");
  cmd->footer(kSettleNote);
  cmd->add_flag("--json", opts->json, "One JSON document: an array of workers");
  AddDomainOption(cmd, &opts->domain);
  cmd->callback([opts]() {
    PipelineClient client(opts->domain);
    bool seen = false;
    const std::vector<messages::WorkerStatus> workers = ReadWorkers(client, &seen);
    const std::int64_t now = service::NowMicros();
    if (opts->json) {
      std::cout << WorkersJson(workers, now) << "\n";
    } else if (workers.empty()) {
      std::cout << (seen ? "no live workers\n" : "no live workers: none answered (is the pipeline running? dtgrasp up)\n");
    } else {
      std::cout << WorkerTable(workers, now);
    }
  });
}

}  // namespace dtgrasp::cli
