#pragma once
// The planner's options, shared by `plan` (in process) and `submit` (to the pipeline) so
// that the two cannot drift: the same flags, defaults and checks, the same mapping to the
// config (messages::ToPlannerConfig), the same mesh loading and scale check.

#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "dtgrasp.h"
#include "geometry/mesh_io.h"
#include "hand/hand_model.h"
#include "messages/job.h"
#include "planner/planner.h"

namespace dtgrasp::cli {

/// What the planner options set: the mesh and its unit, the mode, --force and the job's
/// parameters as a DDS JobRequest carries them.
struct PlannerOptions {
  std::string mesh;
  std::string units = "m";
  std::string mode = "greedy";
  bool force = false;
  std::string refine_algorithm = "cobyla";
  std::optional<double> aim;  // --aim; unset: the hand's approach_aim
  dtgrasp_msg_PlanParams params = messages::DefaultPlanParams();
};

/// Adds MESH, --units, --leaves, --mode, --threshold, --top, --budget, --max-candidates,
/// --force, --spacing, --standoff, --aim, --mu, --points, --seed, --refine, --refine-sims,
/// --refine-share and --refine-algorithm to `cmd`, reading into
/// `*opts` (which must outlive the parse).
void AddPlannerOptions(CLI::App* cmd, PlannerOptions* opts);

/// The config the options stand for (threads 0): --mode, --refine-algorithm and --aim
/// put into the params, then
/// messages::ToPlannerConfig, the one mapping the services use too. Throws
/// std::invalid_argument naming the option's field for a value out of range.
planner::PlannerConfig PlannerConfigOf(PlannerOptions* opts);

/// Loads the mesh in its unit, warns as inspect does about an implausible size, and
/// refuses an object far outside `hand`'s scale (a file read in the wrong unit) unless
/// --force: "<file>: ...: <command> refuses it (--force plans anyway)".
geometry::LoadedMesh LoadObject(const PlannerOptions& opts, const hand::HandModel& hand, std::string_view command);

}  // namespace dtgrasp::cli
