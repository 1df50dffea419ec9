// dtgrasp-ranker [--results DIR] [--republish N] [--domain N]
//
// Collects every job's simulation results by (round, candidate) — a duplicate is
// harmless, nothing is counted twice (pipeline::Collector) — and publishes its JobStatus
// (SIMULATING with the progress, about twice a second). When the candidates service
// reports the plan complete and every result is in, it ranks and clusters them with the
// planner's own final stages (with refinement, once every refinement is in too, merging
// them as Plan does), computes the reported grasps' volumes on the job's mesh,
// writes the same archive as `dtgrasp plan -o` (DIR/<job>/grasps.json, grasps.pb) and
// publishes the GraspSet and JobStatus DONE.
//
// A ranker restarted mid-job has lost the results it had: when results of rounds the
// candidates service reports complete stay missing, it asks a replay (JobControl), and
// the job is planned again from its first round — the same grasps, since results are
// deterministic.
//
// At start it republishes what it had finished: for each of the N newest archives in DIR
// (--republish, default 100, 0 for none; by the mtime of grasps.pb) the job's GraspSet,
// equal to the one published when the job finished but for its stamp, and its JobStatus
// DONE, and takes the job as finished, so that its request, still published by a
// submitter, does not start it again. An archive that cannot be republished (no or an
// unreadable grasps.pb, the archive of another job than its directory names, one written
// by an older dtgrasp) is logged and skipped. Older archives are not republished: a
// request of one of their jobs plans it again.

#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "archive/archive.h"
#include "archive/plan.h"
#include "hand/hand_model.h"
#include "messages/environment.h"
#include "messages/job.h"
#include "messages/results.h"
#include "messages/tree.h"
#include "messages/work.h"
#include "pipeline/collector.h"
#include "service.h"
#include "status.h"
#include "sim/sim.h"
#include "topics.h"
#include "transport/qos.h"
#include "transport/sequence.h"

namespace dtgrasp {
namespace {

constexpr std::string_view kName = "ranker";
using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::milliseconds(500);
// Results still missing this long after the report of their round completing are lost:
// the job is replayed (planned again from round 1), at most kMaxReplays times.
constexpr auto kMissingGrace = std::chrono::seconds(10);
constexpr int kMaxReplays = 2;

struct Options {
  std::string results = "results";
  int republish = 100;
  int domain = -1;
};

class Ranker {
 public:
  Ranker(const Options& options, const transport::Participant& participant)
      : options_(options),
        topics_(participant),
        requests_(participant, topics_.job_request, transport::qos::Jobs()),
        trees_(participant, topics_.tree, transport::qos::State()),
        rounds_(participant, topics_.rounds, transport::qos::State()),
        results_(participant, topics_.sim_results, transport::qos::Results()),
        statuses_(participant, topics_.job_status, transport::qos::StatusReader()),
        status_(participant, topics_.job_status, transport::qos::Status()),
        control_(participant, topics_.job_control, transport::qos::State()),
        grasps_(participant, topics_.grasp_set, transport::qos::State()) {}

  /// Publishes again the GraspSet and JobStatus DONE of the jobs archived in the results
  /// directory, the options_.republish newest, and takes them as finished. Before the
  /// first Drain, so that no request of theirs starts them again. A damaged or foreign
  /// archive is logged and skipped.
  void Republish() {
    archive::ArchiveScan scan;
    try {
      scan = archive::ScanArchives(options_.results, static_cast<std::size_t>(options_.republish));
    } catch (const std::exception& e) {
      service::Log(kName, "", std::string("no archive republished: ") + e.what());
      return;
    }
    for (const auto& [dir, why] : scan.skipped) {
      service::Log(kName, dir.filename().string(), "not republished: " + dir.string() + ": " + why);
    }
    std::size_t republished = 0;
    for (const std::filesystem::path& dir : scan.newest) republished += Republish(dir) ? 1 : 0;
    std::string summary =
        "republished " + std::to_string(republished) + " finished jobs of " + options_.results;
    if (scan.older > 0) {
      summary += "; " + std::to_string(scan.older) + " older ones not (--republish " +
                 std::to_string(options_.republish) + ")";
    }
    if (republished > 0 || scan.older > 0) service::Log(kName, "", summary);
  }

  void AttachTo(transport::Waitset& waitset) {
    waitset.Attach(requests_);
    waitset.Attach(trees_);
    waitset.Attach(rounds_);
    waitset.Attach(results_);
    waitset.Attach(statuses_);
  }

  void Drain() {
    for (auto loan = requests_.Take(1); !loan.empty(); loan = requests_.Take(1)) {
      if (!loan.info(0).valid_data) continue;
      const std::string id(transport::GetString(loan[0].job_id));
      if (finished_.count(id) > 0) {
        service::Log(kName, id, "request ignored: the job is finished");  // a submitter's, after a restart
        continue;
      }
      if (jobs_.count(id) > 0) continue;
      try {
        messages::Job job = messages::DecodeJobRequest(loan[0]);
        collector_.StartJob(id, job.config);
        Job& j = jobs_[id];
        j.job = std::move(job);
        // A tree or a plan report that came before the request (each topic's history
        // arrives on its own after a restart).
        if (auto t = early_trees_.extract(id)) j.tree = std::move(t.mapped());
        if (auto r = early_rounds_.extract(id)) {
          j.rounds = r.mapped();
          collector_.OnReport(r.mapped());
        }
      } catch (const std::exception&) {
        // The decomposer fails it with the reason.
      }
    }
    for (auto loan = trees_.Take(1); !loan.empty(); loan = trees_.Take(1)) {
      if (!loan.info(0).valid_data) continue;
      const std::string id(transport::GetString(loan[0].job_id));
      const auto it = jobs_.find(id);
      if (it == jobs_.end() && finished_.count(id) > 0) continue;
      try {
        messages::TreeMessage tree = messages::DecodeTree(loan[0]);
        if (it != jobs_.end()) {
          it->second.tree = std::move(tree);
        } else {
          KeepEarly(early_trees_, id, std::move(tree));  // its request has not come yet
        }
      } catch (const std::exception&) {
        // The candidates service fails it with the reason.
      }
    }
    for (auto loan = rounds_.Take(4); !loan.empty(); loan = rounds_.Take(4)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        try {
          const messages::PlanRounds r = messages::DecodePlanRounds(loan[i]);
          const auto it = jobs_.find(r.job_id);
          if (it == jobs_.end()) {
            if (finished_.count(r.job_id) == 0) KeepEarly(early_rounds_, r.job_id, r);  // before its request
            continue;
          }
          // What is due changes with the rounds completed and, for refinements, when the
          // report turns complete: the grace for missing results starts then.
          if (!it->second.rounds || it->second.rounds->rounds.size() != r.rounds.size() ||
              it->second.rounds->complete != r.complete) {
            it->second.report_changed = Clock::now();
          }
          it->second.rounds = r;
          collector_.OnReport(r);
        } catch (const std::exception& e) {
          service::Log(kName, std::string(transport::GetString(loan[i].job_id)), std::string("rounds ignored: ") + e.what());
        }
      }
    }
    for (auto loan = results_.Take(8); !loan.empty(); loan = results_.Take(8)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data) continue;
        try {
          const messages::SimResults r = messages::DecodeSimResults(loan[i]);
          if (jobs_.count(r.job_id) == 0) continue;
          collector_.OnResults(r.job_id, r.round, r.results);
          collector_.OnRefinements(r.job_id, r.round, r.refinements);
          jobs_[r.job_id].evaluation_seconds += r.evaluation_seconds;
        } catch (const std::exception& e) {
          service::Log(kName, std::string(transport::GetString(loan[i].job_id)), std::string("results ignored: ") + e.what());
        }
      }
    }
    for (auto loan = statuses_.Take(16); !loan.empty(); loan = statuses_.Take(16)) {
      for (std::size_t i = 0; i < loan.size(); ++i) {
        if (!loan.info(i).valid_data || !messages::Final(loan[i].state) || loan[i].state == dtgrasp_msg_JOB_DONE) continue;
        const std::string id(transport::GetString(loan[i].job_id));
        early_trees_.erase(id);
        early_rounds_.erase(id);
        if (jobs_.erase(id) > 0) {
          collector_.RemoveJob(id);
          finished_.insert(id);
          service::Log(kName, id, "dropped: the job failed or was cancelled");
        }
      }
    }
  }

  /// Publishes progress and finishes the jobs that are ready.
  void Tick() {
    const auto now = Clock::now();
    std::vector<std::string> ready, lost;
    for (auto& [id, job] : jobs_) {
      const auto progress = collector_.Progress(id);
      if (progress->ready && job.tree) {
        ready.push_back(id);
        continue;
      }
      if (progress->missing > 0 && now - job.report_changed > kMissingGrace) {
        lost.push_back(id);
        continue;
      }
      if (now - job.last_status >= kStatusPeriod) {
        Progress(id, job, *progress);
        job.last_status = now;
      }
    }
    for (const std::string& id : ready) Finish(id);
    for (const std::string& id : lost) {
      Job& job = jobs_.at(id);
      const std::size_t missing = collector_.Progress(id)->missing;
      if (job.replays >= kMaxReplays) {
        Fail(id, std::to_string(missing) + " results of completed rounds or refinements never reached the ranker, "
                 "also after " + std::to_string(kMaxReplays) + " replays: submit the job again");
        continue;
      }
      ++job.replays;
      collector_.Reset(id);
      job.rounds.reset();
      job.report_changed = Clock::now();
      messages::JobControl replay;
      replay.job_id = id;
      replay.command = messages::JobCommand::kReplay;
      replay.reason =
          std::to_string(missing) + " results of completed rounds or refinements never reached the ranker (restarted?)";
      replay.stamp_us = service::NowMicros();
      control_.Write(messages::Encode(replay));
      service::Log(kName, id, "asked a replay: " + replay.reason);
    }
  }

 private:
  struct Job {
    messages::Job job;
    std::optional<messages::TreeMessage> tree;
    std::optional<messages::PlanRounds> rounds;
    Clock::time_point report_changed = Clock::now();
    Clock::time_point last_status{};
    double evaluation_seconds = 0.0;
    int replays = 0;
  };

  void Write(const messages::JobStatus& status) { status_.Write(messages::JobStatusOut(status).sample()); }

  void Progress(const std::string& id, const Job& job, const pipeline::CollectedProgress& progress) {
    if (!job.rounds) return;  // the decomposer reports until the plan starts
    messages::JobStatus s;
    s.job_id = id;
    s.state = messages::JobState::kSimulating;
    const messages::PlanRounds& r = *job.rounds;
    s.level_count = r.planned_rounds;
    s.round = r.current.round != 0 ? r.current.round : static_cast<int>(r.rounds.size());
    s.level = r.current.round != 0 ? r.current.level : (r.rounds.empty() ? 0 : r.rounds.back().level);
    for (const planner::LevelStats& l : r.rounds) {
      s.candidates_generated += l.generated;
      s.levels.push_back({l.level, l.generated, l.simulated, l.stable, l.best_epsilon});
    }
    s.candidates_generated += r.current.generated + r.generated_ahead;
    s.candidates_simulated = progress.results;
    s.grasps_stable = progress.stable;
    s.best_quality = progress.best_epsilon;
    const std::size_t simulations = progress.results + progress.refinement_simulations;
    s.rate = job.evaluation_seconds > 0 ? static_cast<double>(simulations) / job.evaluation_seconds : 0.0;
    if (r.current.round == 0 && r.refine_tasks > 0) {
      s.refine_tasks = r.refine_tasks;
      s.refined = progress.refined;
      s.refinement_simulations = progress.refinement_simulations;
      s.message = "refining: " + std::to_string(progress.refined) + "/" + std::to_string(r.refine_tasks) +
                  " grasps, " + std::to_string(progress.refinement_simulations) + " simulations";
    } else {
      s.message = "level " + std::to_string(s.level) + ": " + std::to_string(r.current.done) + "/" +
                  std::to_string(r.current.generated) + " candidates";
    }
    s.stamp_us = service::NowMicros();
    Write(s);
  }

  void Finish(const std::string& id) {
    Job& job = jobs_.at(id);
    service::PublishStatus(status_, id, messages::JobState::kRanking, "");
    messages::GraspSet set;
    try {
      planner::PlanResult result = collector_.Finish(id);
      const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath(job.job.hand)));
      const sim::SimModel model(hand, std::move(job.job.mesh));
      if (job.job.config.compute_volume) planner::AddVolumes(model, result, 1);
      const std::string archive_path = Archive(id, model, job, result);
      set = messages::DoneGraspSet(id, std::move(result), job.tree->mesh_hash, archive_path);
    } catch (const std::exception& e) {
      Fail(id, std::string("ranking failed: ") + e.what());
      return;
    }
    Publish(set, job.rounds->planned_rounds, "done: ");
    collector_.RemoveJob(id);
    jobs_.erase(id);
    finished_.insert(id);
  }

  // The job's GraspSet and JobStatus DONE, stamped now; logs `what` and the status.
  void Publish(messages::GraspSet& set, int planned_rounds, const std::string& what) {
    set.stamp_us = service::NowMicros();
    grasps_.Write(messages::GraspSetOut(set).sample());
    messages::JobStatus s = messages::DoneStatus(set, planned_rounds);
    s.stamp_us = service::NowMicros();
    Write(s);
    service::Log(kName, set.job_id, what + s.message);
  }

  // The archive's job as Finish published it (but the stamps); false when it cannot be.
  bool Republish(const std::filesystem::path& dir) {
    const std::string id = dir.filename().string();
    try {
      archive::GraspPlan plan;
      archive::ReadBinary(dir / "grasps.pb", &plan);
      if (plan.job_id() != id) throw std::invalid_argument("the archive of job '" + plan.job_id() + "'");
      messages::GraspSet set = messages::DoneGraspSet(plan, std::filesystem::absolute(dir).string());
      messages::DecodeGraspSet(messages::GraspSetOut(set).sample());  // what every reader checks
      Publish(set, archive::PlannedRounds(plan), "republished: ");
      finished_.insert(id);
      return true;
    } catch (const std::exception& e) {
      service::Log(kName, id, "not republished: " + dir.string() + ": " + e.what());
      return false;
    }
  }

  // The same archive as `dtgrasp plan -o`; returns its directory, or "" when it cannot be
  // written (logged: the GraspSet is the result).
  std::string Archive(const std::string& id, const sim::SimModel& model, const Job& job,
                      const planner::PlanResult& result) {
    const std::filesystem::path dir = std::filesystem::path(options_.results) / id;
    if (const auto problem = archive::MakeWritableDirectory(dir)) {
      service::Log(kName, id, "archive not written: " + *problem);
      return "";
    }
    archive::GraspPlan plan =
        archive::ToProto(model, job.tree->tree, job.job.config, result, job.tree->mesh_hash, job.job.source);
    plan.set_job_id(id);  // what a restarted ranker checks against the directory's name
    if (!job.job.environment_id.empty()) *plan.mutable_environment() = messages::PlanEnvironmentOf(job.job);
    std::ofstream json(dir / "grasps.json");
    json << archive::ToJson(plan);
    archive::WriteBinary(dir / "grasps.pb", plan);
    return std::filesystem::absolute(dir).string();
  }

  void Fail(const std::string& id, const std::string& message) {
    service::Log(kName, id, "failed: " + message);
    service::PublishStatus(status_, id, messages::JobState::kFailed, message);
    collector_.RemoveJob(id);
    jobs_.erase(id);
    finished_.insert(id);
  }

  const Options& options_;
  service::Topics topics_;
  pipeline::Collector collector_;
  transport::Reader<dtgrasp_msg_JobRequest> requests_;
  transport::Reader<dtgrasp_msg_DecompositionTree> trees_;
  transport::Reader<dtgrasp_msg_PlanRounds> rounds_;
  transport::Reader<dtgrasp_msg_SimResults> results_;
  transport::Reader<dtgrasp_msg_JobStatus> statuses_;
  transport::Writer<dtgrasp_msg_JobStatus> status_;
  transport::Writer<dtgrasp_msg_JobControl> control_;
  transport::Writer<dtgrasp_msg_GraspSet> grasps_;
  std::map<std::string, Job> jobs_;
  std::set<std::string> finished_;
  // Trees and plan reports of jobs whose request has not come yet: without them a job
  // whose tree came first would never be ready. At most kMaxQueuedRequests of each (the
  // request topic's own bound); beyond it the first by job id is forgotten.
  std::map<std::string, messages::TreeMessage> early_trees_;
  std::map<std::string, messages::PlanRounds> early_rounds_;

  template <typename T>
  static void KeepEarly(std::map<std::string, T>& early, const std::string& id, T value) {
    early.insert_or_assign(id, std::move(value));
    while (early.size() > transport::qos::kMaxQueuedRequests) early.erase(early.begin());
  }
};

}  // namespace
}  // namespace dtgrasp

int main(int argc, char** argv) {
  using namespace dtgrasp;
  service::StopSignal stop;
  Options options;
  CLI::App app{"dtgrasp-ranker: ranks each job's results and publishes its grasps", "dtgrasp-ranker"};
  app.add_option("--results", options.results, "Directory of the archives (DIR/<job>/grasps.json, grasps.pb)")
      ->default_val(options.results);
  app.add_option("--republish", options.republish,
                 "Finished jobs whose GraspSet and JobStatus DONE are published again at start, the newest "
                 "archives of --results (0: none)")
      ->default_val(options.republish)
      ->check(CLI::Range(0, 1000));
  app.add_option("--domain", options.domain, "DDS domain id (default: the configuration's)")->check(CLI::Range(0, 230));
  CLI11_PARSE(app, argc, argv);
  return service::Run(kName, [&] {
    service::Loop loop(kName, stop, options.domain);
    Ranker ranker(options, loop.participant());
    ranker.AttachTo(loop.waitset());
    loop.Started(", archives in " + options.results);
    ranker.Republish();
    while (loop.Wait(kStatusPeriod)) {
      ranker.Drain();
      ranker.Tick();
    }
    return 0;
  });
}
