#pragma once
// The job family (idl/job.idl): JobRequest, JobStatus, JobControl, and the one mapping
// between PlanParams and planner::PlannerConfig. Conventions: messages/messages.h.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dtgrasp.h"
#include "geometry/triangle_mesh.h"
#include "messages/messages.h"
#include "planner/planner.h"

namespace dtgrasp::messages {

/// The planner config a job's PlanParams stand for: planner::PlannerConfig{} (the
/// libraries' defaults) with every field PlanParams carries set from it; threads 0.
/// `dtgrasp plan` builds its config with this too, so the CLI and the services plan with
/// the same config for the same options. Throws BadSample naming "<where>.<field>", the
/// value and the range (math/ranges.h), e.g. "PlanParams.leaves = 0 is out of range
/// [1, 64]"; the result passes PlannerConfig::Validate.
planner::PlannerConfig ToPlannerConfig(const dtgrasp_msg_PlanParams& params, std::string_view where = "PlanParams");
/// The PlanParams of a config: the fields ToPlannerConfig reads (so
/// ToPlannerConfig(ToPlanParams(c)) equals c on them; PlannerConfig::top beyond 2^32 - 1
/// is sent as 2^32 - 1).
dtgrasp_msg_PlanParams ToPlanParams(const planner::PlannerConfig& config);
/// ToPlanParams(planner::PlannerConfig{}): the DEFAULT_* values of idl/job.idl.
dtgrasp_msg_PlanParams DefaultPlanParams();

/// A planning job as the services see it.
struct Job {
  std::string job_id;               ///< not empty, at most MAX_JOB_ID_LENGTH characters
  std::string source;               ///< for logs and archives
  std::string hand;                 ///< hand name for hand::HandConfigPath, e.g. "barrett"
  geometry::TriangleMesh mesh;      ///< in O, metres
  planner::PlannerConfig config;    ///< threads 0; no obstacles (see UseJobEnvironment)
  std::int64_t stamp_us = 0;        ///< submission time, µs since the Unix epoch
  /// The obstacles: an Environment's id (empty: none), the hash of the bytes it was
  /// submitted with, the object's pose in its frame W, the clearance (m, [0, 0.05]).
  std::string environment_id;
  std::string environment_hash;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  double clearance = 0.0;
};

/// How large a received mesh may be: the receiving service's own limit.
struct MeshLimits {
  std::size_t max_vertices = 10'000'000;
  std::size_t max_triangles = 20'000'000;
};

/// A JobRequest borrowing the mesh copied from a Job. Throws std::length_error for a
/// string over its bound (transport::SetString), std::invalid_argument for a config
/// PlanParams cannot carry (a candidate spread is the only optional).
class JobRequestOut {
 public:
  explicit JobRequestOut(const Job& job);
  JobRequestOut(const JobRequestOut&) = delete;
  JobRequestOut& operator=(const JobRequestOut&) = delete;
  const dtgrasp_msg_JobRequest& sample() const { return sample_; }

 private:
  std::vector<double> vertices_;
  std::vector<std::uint32_t> triangles_;
  dtgrasp_msg_JobRequest sample_{};
};

/// Throws BadSample: an empty job_id or hand, a mesh with no triangle, over `limits`,
/// with a non-finite coordinate or one beyond geometry::kMaxCoordinate, an index out of
/// range, sequence lengths not multiples of 3, params as ToPlannerConfig; an
/// environment_id without a hash, or a hash without an id; with an id, X_WO not rigid or
/// a clearance out of [0, 0.05] (without one, X_WO and clearance are not read).
Job DecodeJobRequest(const dtgrasp_msg_JobRequest& sample, const MeshLimits& limits = {});

/// idl/job.idl's JobState, in the same order (the order readers compare).
enum class JobState { kQueued, kDecomposing, kSimulating, kRanking, kDone, kFailed, kCancelled };
/// "queued", "decomposing", "simulating", "ranking", "done", "failed", "cancelled".
std::string_view ToString(JobState state);
/// A final state: done, failed or cancelled (no state follows it).
bool Final(JobState state);
/// The same for a received sample's state (no decoding needed to filter).
bool Final(dtgrasp_msg_JobState state);

struct LevelCount {
  int level = 1;
  std::size_t generated = 0;
  std::size_t simulated = 0;
  std::size_t stable = 0;
  double best_epsilon = 0.0;
};

struct JobStatus {
  std::string job_id;
  JobState state = JobState::kQueued;
  int level = 0;
  int round = 0;
  int level_count = 0;
  std::size_t candidates_generated = 0;
  std::size_t candidates_simulated = 0;
  std::size_t grasps_stable = 0;
  double best_quality = 0.0;
  std::vector<LevelCount> levels;
  double rate = 0.0;  ///< simulations per second
  std::string message;
  std::int64_t stamp_us = 0;
  /// Refinement's progress once the rounds are done: tasks, refined, simulations.
  std::size_t refine_tasks = 0;
  std::size_t refined = 0;
  std::size_t refinement_simulations = 0;
};

/// The rule of idl/job.idl for a job's statuses from several writers: `a` replaces `b`
/// when its (state, stamp_us) is higher, compared in that order.
bool Supersedes(const JobStatus& a, const JobStatus& b);

class JobStatusOut {
 public:
  /// Throws std::length_error for a string over its bound, more than MAX_LEVELS levels.
  explicit JobStatusOut(const JobStatus& status);
  JobStatusOut(const JobStatusOut&) = delete;
  JobStatusOut& operator=(const JobStatusOut&) = delete;
  const dtgrasp_msg_JobStatus& sample() const { return sample_; }

 private:
  std::vector<dtgrasp_msg_LevelCount> levels_;
  dtgrasp_msg_JobStatus sample_{};
};

/// Throws BadSample (empty job_id, state out of range, non-finite numbers).
JobStatus DecodeJobStatus(const dtgrasp_msg_JobStatus& sample);

enum class JobCommand { kCancel, kReplay };

struct JobControl {
  std::string job_id;
  JobCommand command = JobCommand::kCancel;
  std::string reason;
  std::int64_t stamp_us = 0;
};

/// Throws std::length_error for a string over its bound.
dtgrasp_msg_JobControl Encode(const JobControl& control);
/// Throws BadSample (empty job_id, command out of range).
JobControl DecodeJobControl(const dtgrasp_msg_JobControl& sample);

}  // namespace dtgrasp::messages
