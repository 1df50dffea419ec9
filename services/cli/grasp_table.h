#pragma once
// How the CLI shows and writes a plan's result: the statistics and the table of ranked
// grasps (`plan`, `submit --wait`, `result`), and the -o files (grasps.json, grasps.pb,
// scene.glb). One implementation, so the in-process and the distributed plan read alike.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "archive.pb.h"
#include "format.h"

#include "planner/planner.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::cli {

/// What a result carries besides the totals: the in-process plan has its wall time and
/// threads; the pipeline's GraspSet has neither, its levels only when the rounds
/// (rt/dtgrasp/rounds) are known, and its budget only when the job's request is.
struct TableContext {
  bool timing = true;                    ///< print stats.seconds and stats.threads
  std::optional<std::uint64_t> budget;   ///< the simulation budget (--budget), when known
  std::size_t planned_rounds = 0;        ///< rounds the plan had at most; 0: unknown
};

/// The context of a plan made with `config`: its budget and rounds, with timing.
TableContext ContextOf(const planner::PlannerConfig& config);

/// The statistics (totals, numerical trouble, each level in stats.levels, the budget),
/// then the distinct grasps: rank, ε, GWS volume, level, node, candidate id, contacts,
/// final hand position and approach.
void PrintGrasps(const planner::PlanStats& stats, const std::vector<planner::Grasp>& grasps,
                 const TableContext& context, std::ostream& out);

/// Writes dir/grasps.json and dir/grasps.pb (archive::ToProto: the archive's GraspPlan)
/// and dir/scene.glb (the object, the leaf superquadrics, the hand at each grasp).
/// `input_hash` is cache::MeshHash of the mesh as loaded. Throws std::runtime_error
/// naming a file that cannot be written.
void WritePlanFiles(const std::filesystem::path& dir, const sim::SimModel& model,
                    const superquadric::DecompositionTree& tree, const planner::PlannerConfig& config,
                    const planner::PlanResult& result, const std::string& input_hash, const std::string& source,
                    const archive::PlanEnvironment* environment = nullptr);

}  // namespace dtgrasp::cli
