#include "plan_options.h"

#include <optional>
#include <stdexcept>
#include <tuple>

#include "geometry/summary.h"
#include "planner/scale.h"
#include "shared_options.h"

namespace dtgrasp::cli {

void AddPlannerOptions(CLI::App* cmd, PlannerOptions* opts) {
  auto& c = opts->params;
  cmd->add_option("mesh", opts->mesh, "Mesh file (any format assimp reads)")->required();
  cmd->add_option("--units", opts->units, "Length unit of the file's coordinates")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val("m");
  cmd->add_option("--leaves", c.leaves, "n: leaves of the decomposition tree")->default_val(c.leaves);
  cmd->add_option("--mode", opts->mode, "greedy (stop at the first level reaching the threshold), full (all 2n-1 "
                                        "nodes) or level=K (the K-part decomposition only)")
      ->default_val("greedy");
  cmd->add_option("--threshold", c.quality_threshold, "ε of a stable grasp (and greedy's stop)")
      ->default_val(c.quality_threshold);
  cmd->add_option("--top", c.top_k, "Distinct grasps to report")->default_val(c.top_k);
  cmd->add_option("--budget", c.max_simulations,
                  "Simulate at most this many candidates in all (the most promising: approach rays nearest the "
                  "centroid); 0: no limit")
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
  cmd->add_option("--aim", opts->aim,
                  "How far the approach turns from the surface normal toward the object's centroid, 0 (the "
                  "paper's: along the normal) to 1; default: the hand's (Barrett 0.5, Franka 0)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--mu", c.friction_mu, "Friction coefficient (rubber on plastic: 1.0)")->default_val(c.friction_mu);
  cmd->add_option("--points", c.sample_points, "Surface points for the decomposition")
      ->check(Unsigned())
      ->default_val(c.sample_points);
  cmd->add_option("--seed", c.seed, "Seed of the surface sampling")->check(Unsigned())->default_val(c.seed);
  cmd->add_option("--refine", c.refine_top,
                  "Refine the best K distinct grasps by a local search over their start poses (0: off)")
      ->check(CLI::Range(0, 100))
      ->default_val(c.refine_top);
  cmd->add_option("--refine-sims", c.refine_per_grasp, "Simulations per refined grasp at most")
      ->check(CLI::Range(1, 10000))
      ->default_val(c.refine_per_grasp);
  cmd->add_option("--refine-share", c.refine_budget_share,
                  "Under --budget, the share of it kept for refinement at most (the rounds get the rest)")
      ->check(CLI::Range(0.0, 1.0))
      ->default_val(c.refine_budget_share);
  cmd->add_option("--refine-algorithm", opts->refine_algorithm, "NLopt's local derivative-free algorithm")
      ->check(CLI::IsMember({"cobyla", "sbplx", "bobyqa", "neldermead"}))
      ->default_val(opts->refine_algorithm);
}

planner::PlannerConfig PlannerConfigOf(PlannerOptions* opts) {
  planner::PlannerConfig mode;
  std::tie(mode.mode, mode.level) = planner::ParseMode(opts->mode);
  mode.refine.algorithm = planner::ParseRefineAlgorithm(opts->refine_algorithm);
  const dtgrasp_msg_PlanParams parsed = messages::ToPlanParams(mode);
  opts->params.mode = parsed.mode;
  opts->params.single_level = parsed.single_level;
  opts->params.refine_algorithm = parsed.refine_algorithm;
  opts->params.has_aim = opts->aim.has_value();
  opts->params.aim = opts->aim.value_or(0.0);
  return messages::ToPlannerConfig(opts->params);
}

geometry::LoadedMesh LoadObject(const PlannerOptions& opts, const hand::HandModel& hand, std::string_view command) {
  geometry::LoadOptions load;
  load.unit = geometry::ParseLengthUnit(opts.units);
  geometry::LoadedMesh loaded = geometry::LoadMesh(opts.mesh, load);
  const Eigen::AlignedBox3d bounds = loaded.mesh.Bounds();
  const std::optional<std::string> warning = geometry::SizeWarning(bounds.sizes().maxCoeff(), load.unit);
  const planner::ObjectScale scale = planner::CompareScale(bounds, hand);
  if (scale.far_outside && !opts.force) {
    const std::string what = warning ? *warning + "; it is " + scale.relation : scale.message;
    throw std::runtime_error(opts.mesh + ": " + what + ": " + std::string(command) +
                             " refuses it (--force plans anyway)");
  }
  if (warning) Warn(*warning);
  if (scale.far_outside) Warn("it is " + scale.relation + "; planning anyway (--force)");
  return loaded;
}

}  // namespace dtgrasp::cli
