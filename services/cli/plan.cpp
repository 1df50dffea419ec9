// dtgrasp plan MESH [--units mm] [--leaves 6] [--mode greedy|full|level=K] [--threshold 0.1]
//              [--top 10] [--threads N] [--budget N] [--max-candidates N] [--force] [-o DIR]
//              [--env SCENE.bt|.ot] [--object-pose x,y,z,qw,qx,qy,qz] [--table] [--clearance M]

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "commands.h"
#include "environment/culling.h"
#include "environment/octree_io.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "pose_option.h"
#include "grasp_table.h"
#include "plan_options.h"
#include "planner/planner.h"
#include "progress.h"
#include "shared_options.h"
#include "sim/sim.h"

namespace dtgrasp::cli {

namespace {

/// Voxels of the --table shorthand without --env (with --env: the octree's).
constexpr double kTableResolution = 0.005;

struct PlanOptions {
  /// The options `submit` shares (plan_options.h): the job's parameters as a DDS
  /// JobRequest carries them, mapped to the config by messages::ToPlannerConfig, so
  /// `plan` and the services plan alike.
  PlannerOptions planner;
  std::string output;
  std::string cache_dir;
  std::string hand;
  bool no_cache = false;
  int threads = 0;
  std::string env;
  std::vector<double> object_pose;
  bool table = false;
  double clearance = 0.0;
};

// The environment's culler, or null without --env and --table.
std::shared_ptr<const environment::Culler> MakeCuller(const PlanOptions& o, const geometry::TriangleMesh& mesh,
                                                      const hand::HandModel& hand) {
  if (o.env.empty() && !o.table) {
    if (!o.object_pose.empty()) throw std::invalid_argument("--object-pose needs --env");
    return nullptr;
  }
  const Eigen::Isometry3d X_WO =
      o.object_pose.empty() ? Eigen::Isometry3d::Identity() : PoseFromList(o.object_pose, "--object-pose");
  std::shared_ptr<octomap::OcTree> tree =
      o.env.empty() ? std::make_shared<octomap::OcTree>(kTableResolution) : environment::LoadOctree(o.env);
  if (o.table) {
    // The object resting on a table as scanned: O is W, z up, the table's top the plane
    // through the mesh's lowest point.
    if (!o.object_pose.empty()) throw std::invalid_argument("--table puts the object at W's origin: no --object-pose");
    environment::Scene scene;
    scene.table = environment::TableUnder(mesh);
    std::shared_ptr<octomap::OcTree> table = environment::MakeScene(scene, tree->getResolution());
    if (o.env.empty()) {
      tree = std::move(table);
    } else {
      environment::InsertOccupied(*tree, *table);
    }
  }
  return std::make_shared<const environment::Culler>(tree, X_WO, hand, o.clearance);
}

}  // namespace

void RegisterPlan(CLI::App& app) {
  auto opts = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan stable grasps on a mesh: decompose, sample candidates on the tree, "
                                             "simulate, rank");
  AddPlannerOptions(cmd, &opts->planner);
  cmd->add_option("--threads", opts->threads,
                  "Simulation threads (0: one per core), at most " + std::to_string(planner::kMaxThreads) +
                      "; results do not depend on it")
      ->check(CLI::Range(0, planner::kMaxThreads))
      ->default_val(0);
  cmd->add_option("--hand", opts->hand, "Hand grasp config (YAML); default the Barrett hand");
  cmd->add_option("-o,--output", opts->output, "Directory for grasps.json, grasps.pb and scene.glb");
  cmd->add_option("--cache", opts->cache_dir, "Decomposition cache directory");
  cmd->add_flag("--no-cache", opts->no_cache, "Neither read nor write the decomposition cache");
  cmd->add_option("--env", opts->env,
                  "Obstacles: an OctoMap octree (.bt, .ot) in the world frame W; a candidate whose hand meets "
                  "occupied space at its start pose or on its approach is culled before simulation");
  cmd->add_option("--object-pose", opts->object_pose, "The object's pose X_WO in the octree's frame, x,y,z,qw,qx,qy,qz (m)")
      ->delimiter(',')
      ->expected(7, 12);
  cmd->add_flag("--table", opts->table,
                "The object on a table: O is W (z up), the table's top the plane through the mesh's lowest point, "
                "the space under it occupied (added to --env's octree, or alone at 5 mm voxels)");
  cmd->add_option("--clearance", opts->clearance, "Distance the hand keeps from obstacles when culling, m")
      ->check(CLI::Range(0.0, 0.05))
      ->default_val(opts->clearance);
  cmd->callback([opts]() {
    planner::PlannerConfig config = PlannerConfigOf(&opts->planner);
    config.threads = opts->threads;
    config.Validate();
    if (const unsigned cores = std::thread::hardware_concurrency();
        cores > 0 && static_cast<unsigned>(config.threads) > cores) {
      Warn("--threads " + std::to_string(config.threads) + " is more than the " + std::to_string(cores) +
           " hardware threads: the simulations will not run faster but slower (the mesh queries are "
           "serialised)");
    }
    PrepareOutputDir(opts->output);
    const auto hand = LoadHand(opts->hand);
    geometry::LoadedMesh loaded = LoadObject(opts->planner, *hand, "plan");
    config.culler = MakeCuller(*opts, loaded.mesh, *hand);  // a bad octree fails before the decomposition

    const std::unique_ptr<cache::Cache> cache = OpenCache(opts->cache_dir, opts->no_cache);
    Progress progress("plan");
    progress.Update("decomposing");
    const cache::CachedDecomposition decomposition =
        cache::DecomposeCached(loaded.mesh, config.decomposition, cache.get());
    WarnIfNotStored(decomposition);
    const std::string input_hash = cache::MeshHash(loaded.mesh);
    const sim::SimModel model(hand, std::move(loaded.mesh));
    const double start = progress.Seconds();
    const auto report = [&](const planner::PlanProgress& p) {
      const double rate = p.simulated / std::max(1e-9, progress.Seconds() - start);
      std::ostringstream s;
      s << "level " << p.level << " (" << p.round << "/" << p.rounds << "): " << p.done << "/" << p.total
        << " candidates, best ε " << Fixed(p.best_epsilon, 3) << ", " << Fixed(rate, 0) << " sim/s";
      progress.Update(s.str());
    };
    planner::PlanResult result;
    try {
      result = planner::Plan(model, decomposition.tree, config, report);
    } catch (const planner::CandidateLimitError& e) {
      throw std::runtime_error(std::string(e.what()) + " (--spacing, --max-candidates)");
    }
    progress.Finish();

    const std::string& mesh = opts->planner.mesh;
    std::cout << mesh << ": tree of " << decomposition.tree.nodes.size() << " superquadrics"
              << (decomposition.from_cache ? " (from the cache)" : "") << ", mode "
              << planner::ModeString(config.mode, config.level) << ", threshold " << config.threshold << "\n";
    PrintGrasps(result.stats, result.grasps, ContextOf(config), std::cout);
    if (!opts->output.empty()) {
      const std::filesystem::path dir = opts->output;
      WritePlanFiles(dir, model, decomposition.tree, config, result, input_hash, mesh);
      std::cout << "wrote " << (dir / "grasps.json").string() << ", grasps.pb and scene.glb (object, leaf "
                << "superquadrics, the hand at each grasp)\n";
    }
  });
}

}  // namespace dtgrasp::cli
