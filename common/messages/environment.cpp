#include "messages/environment.h"

#include <stdexcept>
#include <utility>

#include "archive/convert.h"
#include "cache/cache.h"
#include "environment/octree_io.h"
#include "messages/internal.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {

using transport::SetString;

std::string OctreeHash(std::string_view bytes) { return cache::ContentHasher().Add(bytes).Hex(); }

Environment MakeEnvironment(std::string environment_id, std::string frame_id,
                            std::shared_ptr<const octomap::OcTree> occupied, std::int64_t stamp_us) {
  if (environment_id.empty()) throw std::invalid_argument("Environment.environment_id is empty");
  if (!occupied) throw std::invalid_argument("Environment " + environment_id + ": no octree");
  Environment e;
  e.environment_id = std::move(environment_id);
  e.frame_id = std::move(frame_id);
  e.bytes = environment::BinaryBytes(*occupied);
  e.hash = OctreeHash(e.bytes);
  e.occupied = std::move(occupied);
  e.stamp_us = stamp_us;
  return e;
}

EnvironmentOut::EnvironmentOut(const Environment& e) {
  if (e.bytes.size() > dtgrasp_msg_MAX_OCTREE_BYTES) {
    throw std::length_error("Environment.octree: " + std::to_string(e.bytes.size()) + " bytes, at most " +
                            std::to_string(dtgrasp_msg_MAX_OCTREE_BYTES));
  }
  SetString(sample_.environment_id, e.environment_id, "Environment.environment_id");
  SetString(sample_.frame_id, e.frame_id, "Environment.frame_id");
  sample_.resolution = e.occupied ? e.occupied->getResolution() : 0.0;
  sample_.octree._buffer = reinterpret_cast<std::uint8_t*>(const_cast<char*>(e.bytes.data()));
  sample_.octree._length = static_cast<std::uint32_t>(e.bytes.size());
  sample_.octree._maximum = sample_.octree._length;
  sample_.octree._release = false;
  sample_.stamp_us = e.stamp_us;
}

Environment DecodeEnvironment(const dtgrasp_msg_Environment& s) {
  Environment e;
  e.environment_id = internal::String(s.environment_id, "Environment.environment_id", true);
  const std::string where = "Environment '" + e.environment_id + "'";
  e.frame_id = internal::String(s.frame_id, where + ".frame_id", false);
  const double res = internal::Finite(s.resolution, where + ".resolution");
  if (res < environment::kMinResolution || res > environment::kMaxResolution) {
    internal::Bad(where + ".resolution", res, "m is out of range [1e-4, 1]");
  }
  if (s.octree._length > 0 && s.octree._buffer == nullptr) throw BadSample(where + ".octree has no buffer");
  e.bytes.assign(reinterpret_cast<const char*>(s.octree._buffer), s.octree._length);
  std::unique_ptr<octomap::OcTree> tree;
  try {
    tree = environment::ReadOctree(e.bytes, where + ".octree");
  } catch (const environment::EnvironmentError& err) {
    throw BadSample(err.what());
  }
  if (tree->getResolution() != res) {
    internal::Bad(where + ".resolution", res, "m is not the octree's own (" + std::to_string(tree->getResolution()) + " m)");
  }
  e.occupied = std::move(tree);
  e.hash = OctreeHash(e.bytes);
  e.stamp_us = s.stamp_us;
  return e;
}

void UseJobEnvironment(planner::PlannerConfig& config, const Job& job, const Environment& environment,
                       std::shared_ptr<const hand::HandModel> hand, const Eigen::AlignedBox3d& region_O) {
  if (environment.environment_id != job.environment_id) {
    throw BadSample("job " + job.job_id + " names environment '" + job.environment_id + "', not '" +
                    environment.environment_id + "'");
  }
  if (environment.hash != job.environment_hash) {
    throw BadSample("job " + job.job_id + " was submitted with environment '" + job.environment_id + "' of hash " +
                    job.environment_hash + ", but it now has hash " + environment.hash +
                    " (it changed since: submit the job again)");
  }
  planner::UseEnvironment(config, environment.occupied, job.X_WO, job.clearance, std::move(hand), region_O);
}

archive::PlanEnvironment PlanEnvironmentOf(const Job& job) {
  archive::PlanEnvironment out;
  if (job.environment_id.empty()) return out;
  out.set_source("environment " + job.environment_id);
  out.set_hash(job.environment_hash);
  archive::ToProto(job.X_WO, out.mutable_x_wo());
  out.set_clearance(job.clearance);
  return out;
}

archive::PlanEnvironment PlanEnvironmentOf(const std::string& source, const octomap::OcTree& occupied,
                                           const Eigen::Isometry3d& X_WO, double clearance) {
  archive::PlanEnvironment out;
  out.set_source(source);
  out.set_hash(OctreeHash(environment::BinaryBytes(occupied)));
  archive::ToProto(X_WO, out.mutable_x_wo());
  out.set_clearance(clearance);
  out.set_resolution(occupied.getResolution());
  return out;
}

}  // namespace dtgrasp::messages
