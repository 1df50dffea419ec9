#pragma once
// A pipeline job's result as the CLI shows and writes it (`submit --wait`, `result`): the
// GraspSet printed with plan's table, and the -o files plan writes, rebuilt from what the
// pipeline publishes (the request's mesh and parameters, the tree, the rounds, the
// GraspSet).

#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include <octomap/OcTree.h>

#include "messages/job.h"
#include "messages/results.h"
#include "pipeline_client.h"
#include "planner/planner.h"

namespace dtgrasp::cli {

/// The job's plan as planner::Plan returns it, as far as the pipeline carries it: the
/// GraspSet's totals and grasps (each grasp's request rebuilt with planner::MakeRequest),
/// the levels from `rounds` when known, the wall time from submission (`submitted_us`, 0:
/// unknown) to the result, threads 0 (distributed).
planner::PlanResult PlanResultOf(const messages::GraspSet& set, const planner::PlannerConfig& config,
                                 const std::optional<messages::PlanRounds>& rounds, std::int64_t submitted_us);

/// Prints "<source>: job <id>, mode M, threshold T" (given the job; else "job <id>") and
/// plan's statistics and table, the levels from `rounds` when known.
void PrintResult(const messages::GraspSet& set, const messages::Job* job,
                 const std::optional<messages::PlanRounds>& rounds, std::ostream& out);

/// Writes dir/grasps.json, grasps.pb and scene.glb as `plan -o` does, reading the job's
/// tree from the pipeline; prints "wrote ...". `occupied`: the job's environment's octree
/// when the caller has it (scene.glb then shows the occupied voxels, as plan's does).
/// Throws std::runtime_error when the tree is no longer published or a file cannot be
/// written.
void WriteResult(PipelineClient& client, const std::string& dir, const messages::GraspSet& set,
                 const messages::Job& job, const std::optional<messages::PlanRounds>& rounds, std::ostream& out,
                 std::shared_ptr<const octomap::OcTree> occupied = nullptr);

/// Copies the ranker's archive of the job (set.archive_path: grasps.json, grasps.pb, on
/// the ranker's host) into dir; prints "wrote ...". Throws std::runtime_error when the
/// ranker wrote none or it cannot be read here (another host).
void CopyArchive(const std::string& dir, const messages::GraspSet& set, std::ostream& out);

/// Throws std::runtime_error for a GraspSet whose job failed: "job X failed: <message>".
void CheckSucceeded(const messages::GraspSet& set);

}  // namespace dtgrasp::cli
