#pragma once
// A planning job's result in the archive schema (grasps.json / grasps.pb).

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "archive.pb.h"
#include "planner/planner.h"

namespace dtgrasp::archive {

/// `input_hash` is cache::MeshHash of the mesh as loaded (the model's mesh may have had its
/// winding re-oriented); `source` names the file.
GraspPlan ToProto(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                  const planner::PlannerConfig& config, const planner::PlanResult& result,
                  const std::string& input_hash, const std::string& source);

/// What ToProto took of the result, bit for bit: its grasps (every field but each one's
/// request, left default: planner::MakeRequest(grasp.candidate, config) rebuilds it; the
/// grasp's volume is its result's, as planner::AddVolumes sets them) and its statistics,
/// levels included. Evaluations and ranking are not archived: empty. Throws
/// std::invalid_argument naming the field ("grasps[1].candidate = 'x' is not a candidate
/// id ...") for a malformed plan, and for grasps archived by an older dtgrasp, which lack
/// part of the candidate and of the result.
planner::PlanResult FromProto(const GraspPlan& plan);

/// Rounds the plan had at most (planner::Planning::planned_rounds): 1 in mode level=K,
/// else one per level of the tree. Throws std::invalid_argument for an unknown mode.
int PlannedRounds(const GraspPlan& plan);

/// The archives in a results directory (`results`/<job>/grasps.pb, as the ranker writes
/// them), newest first.
struct ArchiveScan {
  /// The job directories of the `max` newest grasps.pb (by their mtime; ties by name).
  std::vector<std::filesystem::path> newest;
  /// The archives left out beyond those.
  std::size_t older = 0;
  /// Entries with no grasps.pb to read (a file, a directory without it), and why.
  std::vector<std::pair<std::filesystem::path, std::string>> skipped;
};

/// Lists `results` (none when it does not exist); reads no archive. Throws
/// std::filesystem::filesystem_error when it cannot be listed.
ArchiveScan ScanArchives(const std::filesystem::path& results, std::size_t max);

}  // namespace dtgrasp::archive
