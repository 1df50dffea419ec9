#include "pipeline_result.h"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "cache/cache.h"
#include "grasp_table.h"
#include "hand/hand_model.h"
#include "messages/environment.h"
#include "sim/sim.h"

namespace dtgrasp::cli {

planner::PlanResult PlanResultOf(const messages::GraspSet& set, const planner::PlannerConfig& config,
                                 const std::optional<messages::PlanRounds>& rounds, std::int64_t submitted_us) {
  planner::PlanResult result;
  result.stats = set.stats;
  if (rounds) result.stats.levels = rounds->rounds;
  result.stats.threads = 0;
  result.stats.seconds = submitted_us > 0 ? static_cast<double>(set.stamp_us - submitted_us) / 1e6 : 0.0;
  result.grasps = set.grasps;
  for (planner::Grasp& g : result.grasps) g.request = planner::MakeRequest(g.candidate, config);
  return result;
}

void PrintResult(const messages::GraspSet& set, const messages::Job* job,
                 const std::optional<messages::PlanRounds>& rounds, std::ostream& out) {
  planner::PlanStats stats = set.stats;
  if (rounds) stats.levels = rounds->rounds;
  TableContext context;
  if (job != nullptr) {
    context = ContextOf(job->config);
    out << job->source << ": job " << set.job_id << ", mode "
        << planner::ModeString(job->config.mode, job->config.level) << ", threshold " << job->config.threshold << "\n";
  } else {
    if (rounds) context.planned_rounds = static_cast<std::size_t>(rounds->planned_rounds);
    out << "job " << set.job_id << "\n";
  }
  context.timing = false;
  PrintGrasps(stats, set.grasps, context, out);
}

void WriteResult(PipelineClient& client, const std::string& dir, const messages::GraspSet& set,
                 const messages::Job& job, const std::optional<messages::PlanRounds>& rounds, std::ostream& out,
                 std::shared_ptr<const octomap::OcTree> occupied) {
  const std::optional<messages::TreeMessage> tree = ReadTree(client, set.job_id);
  if (!tree) {
    throw std::runtime_error("job " + set.job_id + ": its decomposition tree is no longer published "
                             "(rt/dtgrasp/tree), so -o cannot write grasps.json");
  }
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath(job.hand)));
  const std::string input_hash = cache::MeshHash(job.mesh);
  const sim::SimModel model(hand, job.mesh);
  const planner::PlanResult result = PlanResultOf(set, job.config, rounds, job.stamp_us);
  const std::filesystem::path path = dir;
  const archive::PlanEnvironment environment = messages::PlanEnvironmentOf(job);
  planner::PlannerConfig config = job.config;
  if (occupied && !job.environment_id.empty()) {  // for the scene's obstacles
    planner::UseEnvironment(config, std::move(occupied), job.X_WO, job.clearance, hand,
                            planner::SimulationRegion(*hand, tree->tree, config));
  }
  WritePlanFiles(path, model, tree->tree, config, result, input_hash, job.source,
                 job.environment_id.empty() ? nullptr : &environment);
  out << "wrote " << (path / "grasps.json").string() << ", grasps.pb and scene.glb (object, leaf "
      << "superquadrics, the hand at each grasp)\n";
}

void CopyArchive(const std::string& dir, const messages::GraspSet& set, std::ostream& out) {
  if (set.archive_path.empty()) {
    throw std::runtime_error("job " + set.job_id + ": the ranker wrote no archive, so -o has nothing to write "
                             "(dtgrasp submit --wait -o writes one from what it submitted)");
  }
  const std::filesystem::path from = set.archive_path, to = dir;
  for (const char* file : {"grasps.json", "grasps.pb"}) {
    std::error_code ec;
    std::filesystem::copy_file(from / file, to / file, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) {
      throw std::runtime_error("job " + set.job_id + ": cannot copy the ranker's archive " + (from / file).string() +
                               " (" + ec.message() + "; it is on the ranker's host)");
    }
  }
  out << "wrote " << (to / "grasps.json").string() << " and grasps.pb (the ranker's archive, " << from.string()
      << ")\n";
}

void CheckSucceeded(const messages::GraspSet& set) {
  if (set.state != messages::JobState::kDone) {
    throw std::runtime_error("job " + set.job_id + " " + std::string(messages::ToString(set.state)) +
                             (set.message.empty() ? "" : ": " + set.message));
  }
}

}  // namespace dtgrasp::cli
