// dtgrasp submit MESH [planner options] [--hand NAME] [--id JOB] [--wait [-o DIR]]
//                [--timeout S] [--domain N]
//                [--env SCENE.bt|.ot] [--object-pose x,y,z,qw,qx,qy,qz] [--table] [--clearance M]

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "environment_options.h"
#include "messages/environment.h"
#include "format.h"
#include "hand/hand_model.h"
#include "messages/job.h"
#include "pipeline_client.h"
#include "pipeline_result.h"
#include "plan_options.h"
#include "progress.h"
#include "service.h"
#include "shared_options.h"
#include "transport/qos.h"
#include "transport/waitset.h"
#include "views.h"

namespace dtgrasp::cli {

namespace {

struct SubmitOptions {
  PlannerOptions planner;
  std::string hand = "barrett";
  std::string id;
  bool wait = false;
  std::string output;
  double timeout = 30.0;
  int domain = -1;
  EnvironmentOptions environment;
};

/// "<host>-<pid>-<UTC time>-<4 random hex digits>": unique across hosts, processes and
/// time, readable, at most 56 characters (the host is cut to 24).
std::string MakeJobId() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "host");
  std::string h(host);
  h = h.substr(0, h.find('.')).substr(0, 24);
  for (char& c : h) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%S", &utc);
  std::random_device random;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "%04x", static_cast<unsigned>(random() & 0xFFFF));
  return h + "-" + std::to_string(getpid()) + "-" + stamp + "-" + suffix;
}

}  // namespace

void RegisterSubmit(CLI::App& app) {
  auto opts = std::make_shared<SubmitOptions>();
  CLI::App* cmd = app.add_subcommand("submit", "Submit a planning job to the pipeline (dtgrasp up) and print its id");
  cmd->footer("The options are plan's: the mesh is loaded and checked as plan does. With --wait, follows the job "
              "and prints the grasps as plan does.");
  AddPlannerOptions(cmd, &opts->planner);
  cmd->add_option("--hand", opts->hand, "Hand name, hands/<name>/<name>.yaml, as every service resolves it")
      ->default_val("barrett");
  cmd->add_option("--id", opts->id,
                  "Job id (default: <host>-<pid>-<time>-<random>), at most " +
                      std::to_string(dtgrasp_msg_MAX_JOB_ID_LENGTH) +
                      " characters; statuses older than the submission (an earlier job with this id) are ignored");
  CLI::Option* wait = cmd->add_flag("--wait", opts->wait,
                                    "Follow the job (progress on a terminal's stderr) until it ends, then print the "
                                    "grasps; Ctrl-C stops only the waiting");
  cmd->add_option("-o,--output", opts->output,
                  "With --wait: directory for grasps.json, grasps.pb and scene.glb, as plan -o writes them "
                  "(rebuilt from the job's request, tree, rounds and GraspSet; stats.threads is 0 and "
                  "stats.seconds the time from submission to the result)")
      ->needs(wait);
  cmd->add_option("--timeout", opts->timeout, "Seconds to wait for the decomposer to accept or refuse the job")
      ->check(CLI::PositiveNumber)
      ->default_val(30);
  AddDomainOption(cmd, &opts->domain);
  AddEnvironmentOptions(cmd, &opts->environment);
  cmd->callback([opts]() {
    const planner::PlannerConfig config = [&] {
      planner::PlannerConfig c = PlannerConfigOf(&opts->planner);
      c.Validate();
      return c;
    }();
    PrepareOutputDir(opts->output);
    const auto hand =
        std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath(opts->hand)));
    messages::Job job;
    job.job_id = opts->id.empty() ? MakeJobId() : opts->id;
    if (job.job_id.size() > dtgrasp_msg_MAX_JOB_ID_LENGTH) {
      throw std::invalid_argument("--id " + job.job_id + ": " + std::to_string(job.job_id.size()) +
                                  " characters, at most " + std::to_string(dtgrasp_msg_MAX_JOB_ID_LENGTH));
    }
    job.source = opts->planner.mesh;
    job.hand = opts->hand;
    job.mesh = LoadObject(opts->planner, *hand, "submit").mesh;
    job.config = config;
    // The obstacles travel as an Environment (its id from its bytes' hash, so the same
    // octree is the same environment) that the job names.
    std::optional<messages::Environment> environment;
    if (const Environment env = LoadEnvironment(opts->environment, job.mesh); env.occupied) {
      environment = messages::MakeEnvironment("pending", "world", env.occupied, 0);
      environment->environment_id = "env-" + environment->hash;
      job.environment_id = environment->environment_id;
      job.environment_hash = environment->hash;
      job.X_WO = env.X_WO;
      job.clearance = opts->environment.clearance;
    }

    // Before the participant: Cyclone's threads inherit the blocked signals.
    std::optional<service::StopSignal> stop;
    if (opts->wait) stop.emplace();
    PipelineClient client(opts->domain);
    transport::Reader<dtgrasp_msg_JobStatus> statuses(client.participant, client.topics.job_status,
                                                      transport::qos::StatusReader());
    std::optional<transport::Reader<dtgrasp_msg_GraspSet>> sets;
    if (opts->wait) sets.emplace(client.participant, client.topics.grasp_set, transport::qos::State());
    transport::Writer<dtgrasp_msg_JobRequest> writer(client.participant, client.topics.job_request, transport::qos::Jobs());
    transport::Waitset waitset(client.participant);
    waitset.Attach(statuses);
    if (sets) waitset.Attach(*sets);
    transport::GuardCondition guard(client.participant);
    if (stop) {
      waitset.Attach(guard);
      stop->Attach(&guard);
    }
    job.stamp_us = service::NowMicros();
    // Written before the request: the decomposer accepts the job once it holds it (and
    // republishes it, so it outlives this process).
    std::optional<transport::Writer<dtgrasp_msg_Environment>> environment_writer;
    if (environment) {
      environment->stamp_us = job.stamp_us;
      environment_writer.emplace(client.participant, client.topics.environment, transport::qos::Environments());
      environment_writer->Write(messages::EnvironmentOut(*environment).sample());
    }
    {
      const messages::JobRequestOut request(job);
      writer.Write(request.sample());
    }

    JobStatuses tracker;
    const messages::JobStatus* latest = nullptr;
    const auto take_statuses = [&] {
      const auto loan = statuses.Take(64);
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data || transport::GetString(loan[i].job_id) != job.job_id ||
            loan[i].stamp_us < job.stamp_us) {
          continue;
        }
        if (const messages::JobStatus* changed = tracker.Add(loan[i], loan.info(i))) latest = changed;
      }
    };
    const auto interrupted = [&](bool answered) {
      std::cerr << "dtgrasp: stopped waiting; job " << job.job_id
                << (answered ? " goes on in the pipeline" : " may or may not have been received")
                << ": `dtgrasp status " << job.job_id << "` follows it, `dtgrasp cancel " << job.job_id
                << "` stops it\n";
      throw ExitCode{130};
    };
    const auto failed = [&](const messages::JobStatus& s) {
      throw std::runtime_error("job " + job.job_id + " " + std::string(messages::ToString(s.state)) +
                               (s.message.empty() ? "" : ": " + s.message));
    };

    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(opts->timeout));
    while (latest == nullptr) {
      const auto left = deadline - Clock::now();
      if (left <= Clock::duration::zero()) {
        throw std::runtime_error("no dtgrasp decomposer answered within " + Number(opts->timeout) +
                                 " s: is the pipeline running (dtgrasp up)?");
      }
      waitset.Wait(left);
      if (stop && stop->requested()) interrupted(false);
      take_statuses();
    }
    std::cout << job.job_id << std::endl;
    if (latest->state == messages::JobState::kFailed || latest->state == messages::JobState::kCancelled) {
      failed(*latest);
    }
    if (!opts->wait) return;

    Progress progress("submit:");
    std::optional<messages::GraspSet> set;
    while (!set) {
      progress.Update(ProgressLine(*latest));
      if (latest->state == messages::JobState::kFailed || latest->state == messages::JobState::kCancelled) {
        progress.Finish();
        failed(*latest);
      }
      waitset.Wait(std::chrono::nanoseconds::max());
      if (stop->requested()) {
        progress.Finish();
        interrupted(true);
      }
      take_statuses();
      const auto loan = sets->Take(16);
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (loan.info(i).valid_data && transport::GetString(loan[i].job_id) == job.job_id &&
            loan[i].stamp_us >= job.stamp_us) {
          set = messages::DecodeGraspSet(loan[i]);
        }
      }
    }
    progress.Finish();
    CheckSucceeded(*set);
    const std::optional<messages::PlanRounds> rounds = ReadRounds(client, job.job_id);
    PrintResult(*set, &job, rounds, std::cout);
    if (!opts->output.empty()) {
      WriteResult(client, opts->output, *set, job, rounds, std::cout,
                  environment ? environment->occupied : nullptr);
    }
  });
}

}  // namespace dtgrasp::cli
