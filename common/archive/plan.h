#pragma once
// A planning job's result in the archive schema (grasps.json / grasps.pb).

#include <string>

#include "archive.pb.h"
#include "planner/planner.h"

namespace dtgrasp::archive {

/// `input_hash` is cache::MeshHash of the mesh as loaded (the model's mesh may have had its
/// winding re-oriented); `source` names the file.
GraspPlan ToProto(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                  const planner::PlannerConfig& config, const planner::PlanResult& result,
                  const std::string& input_hash, const std::string& source);

}  // namespace dtgrasp::archive
