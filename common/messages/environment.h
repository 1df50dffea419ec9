#pragma once
// The environment family (idl/environment.idl): an OctoMap octree of obstacles that jobs
// name, and how a job's config takes it. Conventions: messages/messages.h.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <octomap/OcTree.h>

#include "archive.pb.h"
#include "dtgrasp.h"
#include "hand/hand_model.h"
#include "messages/job.h"
#include "messages/messages.h"
#include "planner/planner.h"

namespace dtgrasp::messages {

/// The hash of an octree's serialised bytes, 32 hexadecimal digits: what
/// JobRequest.environment_hash names.
std::string OctreeHash(std::string_view bytes);

struct Environment {
  std::string environment_id;                       ///< not empty
  std::string frame_id;                             ///< W's name, for logs
  std::shared_ptr<const octomap::OcTree> occupied;  ///< in W
  std::string bytes;                                ///< the octree's binary serialisation
  std::string hash;                                 ///< OctreeHash(bytes)
  std::int64_t stamp_us = 0;
};

/// An environment of this octree: its binary bytes (environment::BinaryBytes) and their
/// hash. Throws std::invalid_argument for an empty id or a null octree.
Environment MakeEnvironment(std::string environment_id, std::string frame_id,
                            std::shared_ptr<const octomap::OcTree> occupied, std::int64_t stamp_us);

/// An Environment sample borrowing the environment's bytes. Throws std::length_error for
/// a string or the octree over its bound.
class EnvironmentOut {
 public:
  explicit EnvironmentOut(const Environment& environment);
  EnvironmentOut(const EnvironmentOut&) = delete;
  EnvironmentOut& operator=(const EnvironmentOut&) = delete;
  const dtgrasp_msg_Environment& sample() const { return sample_; }

 private:
  dtgrasp_msg_Environment sample_{};
};

/// Throws BadSample: an empty environment_id, a resolution out of range or other than
/// the octree's, octree bytes that are not a valid OcTree (the reason named, as
/// environment::ReadOctree gives it).
Environment DecodeEnvironment(const dtgrasp_msg_Environment& sample);

/// Sets config's obstacles (planner::UseEnvironment) from the environment a job names,
/// for the job's hand, the simulation's obstacles taken within region_O (in O). Throws
/// BadSample when the environment is not the one the job names (id) or not the bytes it
/// was submitted with (hash), naming both.
void UseJobEnvironment(planner::PlannerConfig& config, const Job& job, const Environment& environment,
                       std::shared_ptr<const hand::HandModel> hand, const Eigen::AlignedBox3d& region_O);

/// What grasps.json records of a job's environment (archive::GraspPlan.environment):
/// source "environment <id>", its hash, X_WO, clearance (resolution 0: not known here).
/// Empty for a job without one.
archive::PlanEnvironment PlanEnvironmentOf(const Job& job);

/// The same for an octree from elsewhere (`dtgrasp plan --env`, `--table`): `source`
/// names it; the hash of its binary serialisation and its resolution.
archive::PlanEnvironment PlanEnvironmentOf(const std::string& source, const octomap::OcTree& occupied,
                                           const Eigen::Isometry3d& X_WO, double clearance);

}  // namespace dtgrasp::messages
