// dtgrasp plan MESH [--units mm] [--leaves 6] [--mode greedy|full|level=K] [--threshold 0.1]
//              [--top 10] [--threads N] [--budget N] [--max-candidates N] [--force] [-o DIR]
//              [--refine K] [--refine-sims N] [--refine-share F]
//              [--refine-algorithm cobyla|sbplx|bobyqa|neldermead]
//              [--env SCENE.bt|.ot] [--object-pose x,y,z,qw,qx,qy,qz] [--table] [--clearance M]

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "commands.h"
#include "environment_options.h"
#include "messages/environment.h"
#include "grasp_table.h"
#include "plan_options.h"
#include "planner/planner.h"
#include "progress.h"
#include "shared_options.h"
#include "sim/sim.h"

namespace dtgrasp::cli {

namespace {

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
  EnvironmentOptions environment;
};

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
  cmd->add_option("--hand", opts->hand, "Hand: a name (barrett, franka: hands/<name>/<name>.yaml) or a grasp config file (YAML); default barrett");
  cmd->add_option("-o,--output", opts->output, "Directory for grasps.json, grasps.pb and scene.glb");
  cmd->add_option("--cache", opts->cache_dir, "Decomposition cache directory");
  cmd->add_flag("--no-cache", opts->no_cache, "Neither read nor write the decomposition cache");
  AddEnvironmentOptions(cmd, &opts->environment);
  cmd->callback([opts]() {
    planner::PlannerConfig config = PlannerConfigOf(&opts->planner);
    config.threads = opts->threads;
    config.Validate();
    if (const unsigned cores = std::thread::hardware_concurrency();
        cores > 0 && static_cast<unsigned>(config.threads) > cores) {
      Warn("--threads " + std::to_string(config.threads) + " is more than the " + std::to_string(cores) +
           " hardware threads: the simulations will not run faster, only share the cores");
    }
    const unsigned used = config.threads > 0 ? static_cast<unsigned>(config.threads) : std::thread::hardware_concurrency();
    if (used > 1 && !sim::MeshQueriesRunInParallel()) {
      Warn("this build links an ODE without thread-local collision caches (DTGRASP_SYSTEM_ODE): the mesh "
           "queries of the " + std::to_string(used) + " threads are serialised");
    }
    PrepareOutputDir(opts->output);
    const auto hand = LoadHand(opts->hand);
    geometry::LoadedMesh loaded = LoadObject(opts->planner, *hand, "plan");
    const Environment env = LoadEnvironment(opts->environment, loaded.mesh);  // a bad octree fails before the decomposition

    const std::unique_ptr<cache::Cache> cache = OpenCache(opts->cache_dir, opts->no_cache);
    Progress progress("plan");
    progress.Update("decomposing");
    const cache::CachedDecomposition decomposition =
        cache::DecomposeCached(loaded.mesh, config.decomposition, cache.get());
    WarnIfNotStored(decomposition);
    const std::string input_hash = cache::MeshHash(loaded.mesh);
    const sim::SimModel model(hand, std::move(loaded.mesh));
    if (env.occupied) {
      planner::UseEnvironment(config, env.occupied, env.X_WO, opts->environment.clearance, hand,
                              planner::SimulationRegion(*hand, decomposition.tree, config));
    }
    const double start = progress.Seconds();
    const auto report = [&](const planner::PlanProgress& p) {
      const double rate = p.simulated / std::max(1e-9, progress.Seconds() - start);
      std::ostringstream s;
      if (p.refining) {
        s << "refining the best grasps: " << p.done << "/" << p.total << " simulations, best ε "
          << Fixed(p.best_epsilon, 3);
      } else {
        s << "level " << p.level << " (" << p.round << "/" << p.rounds << "): " << p.done << "/" << p.total
          << " candidates, best ε " << Fixed(p.best_epsilon, 3) << ", " << Fixed(rate, 0) << " sim/s";
      }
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
      std::optional<archive::PlanEnvironment> environment;
      if (env.occupied) {
        const EnvironmentOptions& e = opts->environment;
        const std::string source = e.env.empty() ? "table under the mesh"
                                                 : e.env + (e.table ? " and a table under the mesh" : "");
        environment = messages::PlanEnvironmentOf(source, *env.occupied, env.X_WO, e.clearance);
      }
      WritePlanFiles(dir, model, decomposition.tree, config, result, input_hash, mesh,
                     environment ? &*environment : nullptr);
      std::cout << "wrote " << (dir / "grasps.json").string() << ", grasps.pb and scene.glb (object, leaf "
                << "superquadrics, the hand at each grasp)\n";
    }
  });
}

}  // namespace dtgrasp::cli
