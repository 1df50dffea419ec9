// dtgrasp plan MESH [--units mm] [--leaves 6] [--mode greedy|full|level=K] [--threshold 0.1]
//              [--top 10] [--threads N] [--budget N] [--max-candidates N] [--force] [-o DIR]

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "archive/archive.h"
#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "archive/plan.h"
#include "archive/tree.h"
#include "commands.h"
#include "palette.h"
#include "shared_options.h"
#include "geometry/mesh_io.h"
#include "geometry/summary.h"
#include "hand/hand_mesh.h"
#include "hand/hand_model.h"
#include "messages/job.h"
#include "planner/planner.h"
#include "planner/scale.h"
#include "progress.h"
#include "sim/sim.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::cli {

namespace {

struct PlanOptions {
  std::string mesh;
  std::string units = "m";
  std::string mode = "greedy";
  std::string output;
  std::string cache_dir;
  std::string hand;
  bool no_cache = false;
  bool force = false;
  int threads = 0;
  /// The job's parameters as a DDS JobRequest carries them: messages::ToPlannerConfig
  /// maps them to the config, so `plan` and the services plan alike.
  dtgrasp_msg_PlanParams params = messages::DefaultPlanParams();
  planner::PlannerConfig config;
};

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void PrintGrasps(const planner::PlanResult& result, const planner::PlannerConfig& config, std::ostream& out) {
  const auto& s = result.stats;
  out << "simulated " << s.simulated << " of " << s.generated << " candidates on " << s.levels.size()
      << (s.levels.size() == 1 ? " level" : " levels") << " in " << Fixed(s.seconds, 2) << " s (" << s.threads
      << (s.threads == 1 ? " thread" : " threads") << "): " << s.force_closure << " force closure, " << s.stable
      << " stable, " << s.not_force_closure << " not force closure, " << s.missed << " missed, "
      << s.start_in_collision << " start in collision" << (s.greedy_stopped ? "; greedy stopped" : "") << "\n";
  // Numerical trouble is never folded into the outcomes above without a word.
  if (s.quality_failed > 0) {
    out << "warning: " << s.quality_failed << " grasped candidates have no ε (qhull precision error even with "
        << "joggled input); they are not ranked\n";
  }
  if (s.quality_fallbacks > 0) {
    out << "note: the fast ε fell back to qhull on " << s.quality_fallbacks << " candidates\n";
  }
  if (s.flat_nodes > 0) {
    out << "note: " << s.flat_nodes << " planned nodes are flat parts (coplanar points), a thin box standing in "
        << "for their superquadric\n";
  }
  for (const auto& l : s.levels) {
    out << "  level " << l.level << ": nodes";
    for (int n : l.nodes) out << " " << n;
    out << ", " << l.simulated << " simulated, " << l.stable << " stable, best ε " << Fixed(l.best_epsilon, 4) << "\n";
  }
  if (s.budget_reached) {
    // The budget cut the last round planned short or ended where later rounds were due.
    const std::size_t rounds =
        config.mode == planner::Mode::kLevel ? 1 : static_cast<std::size_t>(config.decomposition.leaves);
    const std::size_t skipped = s.generated - s.simulated;
    out << "simulation budget of " << config.max_simulations << " reached (--budget)";
    if (skipped > 0) {
      out << ": " << skipped << (skipped == 1 ? " candidate" : " candidates") << " of level "
          << s.levels.back().level << " not simulated";
    }
    if (s.levels.size() < rounds) {
      out << (skipped > 0 ? ", " : ": ");
      out << "level" << (s.levels.size() + 1 == rounds ? " " : "s ") << s.levels.size() + 1;
      if (s.levels.size() + 1 < rounds) out << "-" << rounds;
      out << " not planned";
    }
    out << "\n";
  }
  out << s.distinct << " distinct force-closure grasps, " << s.distinct_stable << " of them stable\n";
  if (result.grasps.empty()) {
    out << "no force-closure grasp found\n";
    return;
  }
  out << "rank  epsilon  volume    level node  candidate   contacts  position X_OH (m)            approach\n";
  for (const planner::Grasp& g : result.grasps) {
    const Eigen::Vector3d p = g.result.X_OH.translation();
    const Eigen::Vector3d z = g.result.X_OH.rotation().col(2);
    out << std::setw(4) << g.rank + 1 << "  " << Fixed(g.epsilon, 4) << "  " << std::setw(8)
        << (g.volume ? Fixed(*g.volume, 4) : std::string("-")) << "  " << std::setw(5) << g.level << std::setw(5)
        << g.node << "  " << std::left << std::setw(11) << g.id.ToString() << std::right << std::setw(9)
        << g.result.contacts.size() << "  (" << Fixed(p.x(), 4) << ", " << Fixed(p.y(), 4) << ", " << Fixed(p.z(), 4)
        << ")  (" << Fixed(z.x(), 2) << ", " << Fixed(z.y(), 2) << ", " << Fixed(z.z(), 2) << ")"
        << (g.stable ? "" : "  below threshold") << "\n";
  }
}

void WriteScene(const std::filesystem::path& file, const sim::SimModel& model,
                const superquadric::DecompositionTree& tree, const planner::PlanResult& result) {
  std::vector<geometry::TriangleMesh> meshes;
  std::vector<std::pair<std::string, Eigen::Vector4d>> names;
  meshes.push_back(model.mesh());
  names.emplace_back("object", Eigen::Vector4d(0.75, 0.75, 0.75, 1.0));
  for (int id : tree.Leaves()) {
    meshes.push_back(superquadric::MakeMesh(tree.nodes[id].superquadric, 48));
    names.emplace_back("superquadric_node_" + std::to_string(id), Eigen::Vector4d(0.95, 0.75, 0.30, 0.35));
  }
  for (std::size_t i = 0; i < result.grasps.size(); ++i) {
    const planner::Grasp& g = result.grasps[i];
    meshes.push_back(hand::HandMesh(model.hand(), g.result.joint_values, g.result.X_OH));
    names.emplace_back("grasp_" + std::to_string(i + 1) + "_eps_" + Fixed(g.epsilon, 3), PaletteColour(i));
  }
  std::vector<geometry::SceneMesh> scene;
  for (std::size_t i = 0; i < meshes.size(); ++i) scene.push_back({names[i].first, &meshes[i], names[i].second});
  geometry::SaveScene(scene, file);
}

// Warns as inspect does about an implausible size, and refuses an object far outside
// the hand's scale (a file in the wrong unit) unless --force.
void CheckScale(const std::string& file, const geometry::TriangleMesh& mesh, geometry::LengthUnit unit,
                const hand::HandModel& hand, bool force) {
  const Eigen::AlignedBox3d bounds = mesh.Bounds();
  const std::optional<std::string> warning = geometry::SizeWarning(bounds.sizes().maxCoeff(), unit);
  const planner::ObjectScale scale = planner::CompareScale(bounds, hand);
  if (scale.far_outside && !force) {
    const std::string what = warning ? *warning + "; it is " + scale.relation : scale.message;
    throw std::runtime_error(file + ": " + what + ": plan refuses it (--force plans anyway)");
  }
  if (warning) Warn(*warning);
  if (scale.far_outside) Warn("it is " + scale.relation + "; planning anyway (--force)");
}

}  // namespace

void RegisterPlan(CLI::App& app) {
  auto opts = std::make_shared<PlanOptions>();
  auto& c = opts->params;
  CLI::App* cmd = app.add_subcommand("plan", "Plan stable grasps on a mesh: decompose, sample candidates on the tree, "
                                             "simulate, rank");
  cmd->add_option("mesh", opts->mesh, "Mesh file (any format assimp reads)")->required();
  cmd->add_option("--units", opts->units, "Length unit of the file's coordinates")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val("m");
  cmd->add_option("--leaves", c.leaves, "n: leaves of the decomposition tree")->default_val(c.leaves);
  cmd->add_option("--mode", opts->mode, "greedy (stop at the first level reaching the threshold), full (all 2n-1 "
                                        "nodes) or level=K (the K-part decomposition only)")
      ->default_val("greedy");
  cmd->add_option("--threshold", c.quality_threshold, "ε of a stable grasp (and greedy's stop)")->default_val(c.quality_threshold);
  cmd->add_option("--top", c.top_k, "Distinct grasps to report")->default_val(c.top_k);
  cmd->add_option("--threads", opts->threads,
                  "Simulation threads (0: one per core), at most " + std::to_string(planner::kMaxThreads) +
                      "; results do not depend on it")
      ->check(CLI::Range(0, planner::kMaxThreads))
      ->default_val(0);
  cmd->add_option("--budget", c.max_simulations,
                  "Stop after this many simulations in all (the first in planning order); 0: no limit")
      ->check(Unsigned())
      ->default_val(0);
  cmd->add_option("--max-candidates", c.max_candidates,
                  "Refuse a level with more candidates than this (an object far larger than the hand); "
                  "0: no cap")
      ->check(Unsigned())
      ->default_val(c.max_candidates);
  cmd->add_flag("--force", opts->force,
                "Plan even on an object far outside the hand's scale (over 10 times its span or under "
                "1/100)");
  cmd->add_option("--spacing", c.spacing, "Approach points on each superquadric, m apart")->default_val(c.spacing);
  cmd->add_option("--standoff", c.standoff, "Start distance of the palm off the superquadric, m")
      ->default_val(c.standoff);
  cmd->add_option("--mu", c.friction_mu, "Friction coefficient (rubber on plastic: 1.0)")->default_val(c.friction_mu);
  cmd->add_option("--points", c.sample_points, "Surface points for the decomposition")
      ->check(Unsigned())
      ->default_val(c.sample_points);
  cmd->add_option("--seed", c.seed, "Seed of the surface sampling")->check(Unsigned())->default_val(c.seed);
  cmd->add_option("--hand", opts->hand, "Hand grasp config (YAML); default the Barrett hand");
  cmd->add_option("-o,--output", opts->output, "Directory for grasps.json, grasps.pb and scene.glb");
  cmd->add_option("--cache", opts->cache_dir, "Decomposition cache directory");
  cmd->add_flag("--no-cache", opts->no_cache, "Neither read nor write the decomposition cache");
  cmd->callback([opts]() {
    auto& config = opts->config;
    planner::PlannerConfig mode;
    std::tie(mode.mode, mode.level) = planner::ParseMode(opts->mode);
    const dtgrasp_msg_PlanParams parsed = messages::ToPlanParams(mode);
    opts->params.mode = parsed.mode;
    opts->params.single_level = parsed.single_level;
    config = messages::ToPlannerConfig(opts->params);
    config.threads = opts->threads;
    config.Validate();
    if (const unsigned cores = std::thread::hardware_concurrency();
        cores > 0 && static_cast<unsigned>(config.threads) > cores) {
      Warn("--threads " + std::to_string(config.threads) + " is more than the " + std::to_string(cores) +
           " hardware threads: the simulations will not run faster but slower (the mesh queries are "
           "serialised)");
    }
    PrepareOutputDir(opts->output);
    geometry::LoadOptions load;
    load.unit = geometry::ParseLengthUnit(opts->units);
    geometry::LoadedMesh loaded = geometry::LoadMesh(opts->mesh, load);
    const auto hand = LoadHand(opts->hand);
    CheckScale(opts->mesh, loaded.mesh, load.unit, *hand, opts->force);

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

    std::cout << opts->mesh << ": tree of " << decomposition.tree.nodes.size() << " superquadrics"
              << (decomposition.from_cache ? " (from the cache)" : "") << ", mode "
              << planner::ModeString(config.mode, config.level) << ", threshold " << config.threshold << "\n";
    PrintGrasps(result, config, std::cout);
    if (!opts->output.empty()) {
      const std::filesystem::path dir = opts->output;
      const archive::GraspPlan plan = archive::ToProto(model, decomposition.tree, config, result, input_hash, opts->mesh);
      std::ofstream json(dir / "grasps.json");
      json << archive::ToJson(plan);
      if (!json) throw std::runtime_error((dir / "grasps.json").string() + ": cannot write");
      archive::WriteBinary(dir / "grasps.pb", plan);
      WriteScene(dir / "scene.glb", model, decomposition.tree, result);
      std::cout << "wrote " << (dir / "grasps.json").string() << ", grasps.pb and scene.glb (object, leaf "
                << "superquadrics, the hand at each grasp)\n";
    }
  });
}

}  // namespace dtgrasp::cli
