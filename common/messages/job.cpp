#include "messages/job.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/mesh_io.h"
#include "messages/internal.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {

using internal::At;
using internal::Bad;
using internal::Finite;
using internal::InRange;
using transport::Borrow;
using transport::SetString;

namespace {

constexpr int kJobStates = 7;

dtgrasp_msg_PlanMode ToMsg(planner::Mode mode) {
  switch (mode) {
    case planner::Mode::kGreedy:
      return dtgrasp_msg_PLAN_GREEDY;
    case planner::Mode::kFull:
      return dtgrasp_msg_PLAN_FULL;
    case planner::Mode::kLevel:
      return dtgrasp_msg_PLAN_SINGLE_LEVEL;
  }
  return dtgrasp_msg_PLAN_GREEDY;
}

// The IDL's RefineAlgorithm is planner::RefineAlgorithm in the same order (as JobState
// and WorkerState are theirs): converted by value.
constexpr int kRefineAlgorithms = 4;
static_assert(dtgrasp_msg_REFINE_SBPLX == static_cast<int>(planner::RefineAlgorithm::kSbplx) &&
              dtgrasp_msg_REFINE_BOBYQA == static_cast<int>(planner::RefineAlgorithm::kBobyqa) &&
              dtgrasp_msg_REFINE_COBYLA == static_cast<int>(planner::RefineAlgorithm::kCobyla) &&
              dtgrasp_msg_REFINE_NELDERMEAD == static_cast<int>(planner::RefineAlgorithm::kNelderMead) &&
              dtgrasp_msg_REFINE_NELDERMEAD == kRefineAlgorithms - 1);

}  // namespace

planner::PlannerConfig ToPlannerConfig(const dtgrasp_msg_PlanParams& p, std::string_view where) {
  const std::string w(where);
  const auto field = [&](const char* name) { return w + "." + name; };
  planner::PlannerConfig c;
  c.decomposition.leaves = static_cast<int>(InRange(p.leaves, math::kLeavesRange, field("leaves")));
  switch (internal::Enum<dtgrasp_msg_PlanMode>(p.mode, 3, field("mode"))) {
    case dtgrasp_msg_PLAN_GREEDY:
      c.mode = planner::Mode::kGreedy;
      break;
    case dtgrasp_msg_PLAN_FULL:
      c.mode = planner::Mode::kFull;
      break;
    case dtgrasp_msg_PLAN_SINGLE_LEVEL:
      c.mode = planner::Mode::kLevel;
      if (p.single_level < 1 || p.single_level > p.leaves) {
        Bad(field("single_level"), p.single_level, "is out of range [1, leaves = " + std::to_string(p.leaves) + "]");
      }
      c.level = p.single_level;
      break;
  }
  c.threshold = InRange(p.quality_threshold, math::kQualityThresholdRange, field("quality_threshold"));
  // top_k beyond INT_MAX reports every distinct grasp, as INT_MAX does: no plan has more.
  c.top = static_cast<int>(std::min<std::uint32_t>(p.top_k, std::numeric_limits<int>::max()));
  c.candidates.spacing = InRange(p.spacing, math::kSpacingRange, field("spacing"));
  c.candidates.standoff = InRange(p.standoff, math::kStandoffRange, field("standoff"));
  c.simulation.mu = InRange(p.friction_mu, math::kFrictionMuRange, field("friction_mu"));
  c.decomposition.sample_points =
      static_cast<std::size_t>(InRange(p.sample_points, math::kSamplePointsRange, field("sample_points")));
  c.decomposition.seed = p.seed;
  c.max_simulations = static_cast<std::size_t>(p.max_simulations);
  c.max_candidates = static_cast<std::size_t>(p.max_candidates);
  if (p.has_spread) {
    c.candidates.spread = Finite(p.spread, field("spread"));
  } else if (p.spread != 0.0) {
    Bad(field("spread"), p.spread, "is set but has_spread is false (send 0)");
  }
  if (p.has_aim) {
    c.candidates.aim = InRange(p.aim, math::kAimRange, field("aim"));
  } else if (p.aim != 0.0) {
    Bad(field("aim"), p.aim, "is set but has_aim is false (send 0)");
  }
  c.distinct.position_tolerance =
      InRange(p.position_tolerance, math::kPositionToleranceRange, field("position_tolerance"));
  c.distinct.angle_tolerance_deg =
      InRange(p.angle_tolerance_deg, math::kAngleToleranceDegRange, field("angle_tolerance_deg"));
  c.distinct.joint_tolerance_deg =
      InRange(p.joint_tolerance_deg, math::kJointToleranceDegRange, field("joint_tolerance_deg"));
  c.compute_volume = p.compute_volume;
  // Refinement came last (appendable): a publisher that predates it sends zeros, and with
  // refine_top 0 the other refinement fields are not read.
  c.refine.top = static_cast<int>(InRange(p.refine_top, math::kRefineTopRange, field("refine_top")));
  if (c.refine.top > 0) {
    c.refine.per_grasp =
        static_cast<std::size_t>(InRange(p.refine_per_grasp, math::kRefinePerGraspRange, field("refine_per_grasp")));
    c.refine.budget_share = InRange(p.refine_budget_share, math::kRefineBudgetShareRange, field("refine_budget_share"));
    c.refine.algorithm =
        internal::Enum<planner::RefineAlgorithm>(p.refine_algorithm, kRefineAlgorithms, field("refine_algorithm"));
  }
  try {
    c.Validate();  // the cross-field rules, should the library add any
  } catch (const std::invalid_argument& e) {
    throw BadSample(w + ": " + e.what());
  }
  return c;
}

dtgrasp_msg_PlanParams ToPlanParams(const planner::PlannerConfig& c) {
  dtgrasp_msg_PlanParams p{};
  p.leaves = static_cast<std::uint16_t>(c.decomposition.leaves);
  p.mode = ToMsg(c.mode);
  p.single_level = c.mode == planner::Mode::kLevel ? static_cast<std::uint16_t>(c.level) : 0;
  p.quality_threshold = c.threshold;
  p.top_k = static_cast<std::uint32_t>(
      std::clamp<long long>(c.top, 0, std::numeric_limits<std::uint32_t>::max()));
  p.spacing = c.candidates.spacing;
  p.standoff = c.candidates.standoff;
  p.friction_mu = c.simulation.mu;
  p.sample_points = static_cast<std::uint32_t>(c.decomposition.sample_points);
  p.seed = c.decomposition.seed;
  p.max_simulations = c.max_simulations;
  p.max_candidates = c.max_candidates;
  p.has_spread = c.candidates.spread.has_value();
  p.spread = c.candidates.spread.value_or(0.0);
  p.has_aim = c.candidates.aim.has_value();
  p.aim = c.candidates.aim.value_or(0.0);
  p.position_tolerance = c.distinct.position_tolerance;
  p.angle_tolerance_deg = c.distinct.angle_tolerance_deg;
  p.joint_tolerance_deg = c.distinct.joint_tolerance_deg;
  p.compute_volume = c.compute_volume;
  p.refine_top = static_cast<std::uint16_t>(std::clamp(c.refine.top, 0, 65535));
  p.refine_per_grasp = static_cast<std::uint32_t>(
      std::min<std::size_t>(c.refine.per_grasp, std::numeric_limits<std::uint32_t>::max()));
  p.refine_budget_share = c.refine.budget_share;
  p.refine_algorithm = static_cast<dtgrasp_msg_RefineAlgorithm>(c.refine.algorithm);
  return p;
}

dtgrasp_msg_PlanParams DefaultPlanParams() { return ToPlanParams(planner::PlannerConfig{}); }

JobRequestOut::JobRequestOut(const Job& job) {
  vertices_.reserve(3 * job.mesh.vertices.size());
  for (const Eigen::Vector3d& v : job.mesh.vertices) vertices_.insert(vertices_.end(), {v.x(), v.y(), v.z()});
  triangles_.reserve(3 * job.mesh.triangles.size());
  for (const geometry::Triangle& t : job.mesh.triangles) triangles_.insert(triangles_.end(), t.begin(), t.end());
  SetString(sample_.job_id, job.job_id, "JobRequest.job_id");
  SetString(sample_.source, job.source, "JobRequest.source");
  SetString(sample_.hand, job.hand, "JobRequest.hand");
  sample_.mesh.vertices = Borrow<dds_sequence_double>(vertices_);
  sample_.mesh.triangles = Borrow<dds_sequence_unsigned_long>(triangles_);
  sample_.params = ToPlanParams(job.config);
  sample_.stamp_us = job.stamp_us;
  SetString(sample_.environment_id, job.environment_id, "JobRequest.environment_id");
  SetString(sample_.environment_hash, job.environment_hash, "JobRequest.environment_hash");
  internal::Encode(job.X_WO, &sample_.X_WO);
  sample_.clearance = job.clearance;
}

namespace {

geometry::TriangleMesh DecodeMesh(const dtgrasp_msg_Mesh& m, const std::string& field, const MeshLimits& limits) {
  const std::uint32_t nv = m.vertices._length, nt = m.triangles._length;
  if (nv % 3 != 0) Bad(field + ".vertices length", nv, "is not a multiple of 3");
  if (nt % 3 != 0) Bad(field + ".triangles length", nt, "is not a multiple of 3");
  if (nt == 0) throw BadSample(field + " has 0 triangles, at least 1 is needed");
  if (nv / 3 > limits.max_vertices) {
    throw BadSample(field + " has " + std::to_string(nv / 3) + " vertices, more than the limit of " +
                    std::to_string(limits.max_vertices));
  }
  if (nt / 3 > limits.max_triangles) {
    throw BadSample(field + " has " + std::to_string(nt / 3) + " triangles, more than the limit of " +
                    std::to_string(limits.max_triangles));
  }
  geometry::TriangleMesh mesh;
  mesh.vertices.resize(nv / 3);
  for (std::uint32_t i = 0; i < nv; ++i) {
    const double x = Finite(m.vertices._buffer[i], At(field + ".vertices", i));
    if (std::abs(x) > geometry::kMaxCoordinate) {
      Bad(At(field + ".vertices", i), x, "m is beyond 10 km (geometry::kMaxCoordinate)");
    }
    mesh.vertices[i / 3][i % 3] = x;
  }
  mesh.triangles.resize(nt / 3);
  for (std::uint32_t i = 0; i < nt; ++i) {
    const std::uint32_t v = m.triangles._buffer[i];
    if (v >= nv / 3) Bad(At(field + ".triangles", i), v, "is out of range for " + std::to_string(nv / 3) + " vertices");
    mesh.triangles[i / 3][i % 3] = v;
  }
  return mesh;
}

}  // namespace

Job DecodeJobRequest(const dtgrasp_msg_JobRequest& s, const MeshLimits& limits) {
  Job job;
  job.job_id = internal::String(s.job_id, "JobRequest.job_id", true);
  job.source = internal::String(s.source, "JobRequest.source", false);
  job.hand = internal::String(s.hand, "JobRequest.hand", true);
  job.mesh = DecodeMesh(s.mesh, "JobRequest.mesh", limits);
  job.config = ToPlannerConfig(s.params, "JobRequest.params");
  job.stamp_us = s.stamp_us;
  // The environment fields came last (appendable): a publisher that predates them sends
  // none, and without an environment_id they are not read.
  job.environment_id = internal::String(s.environment_id, "JobRequest.environment_id", false);
  job.environment_hash = internal::String(s.environment_hash, "JobRequest.environment_hash", false);
  if (job.environment_id.empty()) {
    if (!job.environment_hash.empty()) {
      throw BadSample("JobRequest.environment_hash = '" + job.environment_hash + "' is set without an environment_id");
    }
    return job;
  }
  if (job.environment_hash.empty()) {
    throw BadSample("JobRequest.environment_hash is empty: it must name the environment's bytes (messages::OctreeHash)");
  }
  job.X_WO = internal::Decode(s.X_WO, "JobRequest.X_WO");
  job.clearance = internal::Finite(s.clearance, "JobRequest.clearance");
  if (job.clearance < 0.0 || job.clearance > 0.05) {
    internal::Bad("JobRequest.clearance", job.clearance, "m is out of range [0, 0.05]");
  }
  return job;
}

std::string_view ToString(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "queued";
    case JobState::kDecomposing:
      return "decomposing";
    case JobState::kSimulating:
      return "simulating";
    case JobState::kRanking:
      return "ranking";
    case JobState::kDone:
      return "done";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
  }
  return "?";
}

bool Supersedes(const JobStatus& a, const JobStatus& b) {
  return std::pair(static_cast<int>(a.state), a.stamp_us) > std::pair(static_cast<int>(b.state), b.stamp_us);
}

JobStatusOut::JobStatusOut(const JobStatus& s) {
  if (s.levels.size() > dtgrasp_msg_MAX_LEVELS) {
    throw std::length_error("JobStatus.levels: " + std::to_string(s.levels.size()) + " levels, at most " +
                            std::to_string(dtgrasp_msg_MAX_LEVELS));
  }
  for (const LevelCount& l : s.levels) {
    levels_.push_back({static_cast<std::uint16_t>(l.level), static_cast<std::uint32_t>(l.generated),
                       static_cast<std::uint32_t>(l.simulated), static_cast<std::uint32_t>(l.stable), l.best_epsilon});
  }
  SetString(sample_.job_id, s.job_id, "JobStatus.job_id");
  sample_.state = static_cast<dtgrasp_msg_JobState>(s.state);
  sample_.level = static_cast<std::uint16_t>(s.level);
  sample_.round = static_cast<std::uint16_t>(s.round);
  sample_.level_count = static_cast<std::uint16_t>(s.level_count);
  sample_.candidates_generated = static_cast<std::uint32_t>(s.candidates_generated);
  sample_.candidates_simulated = static_cast<std::uint32_t>(s.candidates_simulated);
  sample_.grasps_stable = static_cast<std::uint32_t>(s.grasps_stable);
  sample_.best_quality = s.best_quality;
  sample_.levels = Borrow<dds_sequence_dtgrasp_msg_LevelCount>(levels_);
  sample_.rate = s.rate;
  SetString(sample_.message, s.message, "JobStatus.message");
  sample_.stamp_us = s.stamp_us;
  sample_.refine_tasks = static_cast<std::uint32_t>(s.refine_tasks);
  sample_.refined = static_cast<std::uint32_t>(s.refined);
  sample_.refinement_simulations = static_cast<std::uint32_t>(s.refinement_simulations);
}

bool Final(JobState state) {
  return state == JobState::kDone || state == JobState::kFailed || state == JobState::kCancelled;
}

bool Final(dtgrasp_msg_JobState state) {
  return state == dtgrasp_msg_JOB_DONE || state == dtgrasp_msg_JOB_FAILED || state == dtgrasp_msg_JOB_CANCELLED;
}

JobStatus DecodeJobStatus(const dtgrasp_msg_JobStatus& m) {
  JobStatus s;
  s.job_id = internal::String(m.job_id, "JobStatus.job_id", true);
  s.state = internal::Enum<JobState>(m.state, kJobStates, "JobStatus.state");
  s.level = m.level;
  s.round = m.round;
  s.level_count = m.level_count;
  s.candidates_generated = m.candidates_generated;
  s.candidates_simulated = m.candidates_simulated;
  s.grasps_stable = m.grasps_stable;
  s.best_quality = Finite(m.best_quality, "JobStatus.best_quality");
  for (std::uint32_t i = 0; i < m.levels._length; ++i) {
    const dtgrasp_msg_LevelCount& l = m.levels._buffer[i];
    s.levels.push_back({l.level, l.generated, l.simulated, l.stable,
                        Finite(l.best_epsilon, At("JobStatus.levels", i) + ".best_epsilon")});
  }
  s.rate = Finite(m.rate, "JobStatus.rate");
  s.message = internal::String(m.message, "JobStatus.message", false);
  s.stamp_us = m.stamp_us;
  s.refine_tasks = m.refine_tasks;
  s.refined = m.refined;
  s.refinement_simulations = m.refinement_simulations;
  return s;
}

dtgrasp_msg_JobControl Encode(const JobControl& c) {
  dtgrasp_msg_JobControl m{};
  SetString(m.job_id, c.job_id, "JobControl.job_id");
  m.command = c.command == JobCommand::kReplay ? dtgrasp_msg_JOB_REPLAY : dtgrasp_msg_JOB_CANCEL;
  SetString(m.reason, c.reason, "JobControl.reason");
  m.stamp_us = c.stamp_us;
  return m;
}

JobControl DecodeJobControl(const dtgrasp_msg_JobControl& m) {
  JobControl c;
  c.job_id = internal::String(m.job_id, "JobControl.job_id", true);
  c.command = internal::Enum<JobCommand>(m.command, 2, "JobControl.command");
  c.reason = internal::String(m.reason, "JobControl.reason", false);
  c.stamp_us = m.stamp_us;
  return c;
}

}  // namespace dtgrasp::messages
