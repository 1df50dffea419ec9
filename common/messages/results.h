#pragma once
// The results family (idl/results.idl): simulation results and a job's GraspSet.
// Conventions: messages/messages.h.

#include <cstdint>
#include <string>
#include <vector>

#include "dtgrasp.h"
#include "messages/job.h"
#include "messages/messages.h"
#include "pipeline/coordinator.h"
#include "planner/planner.h"
#include "sim/sim.h"

namespace dtgrasp::archive {
class GraspPlan;
}  // namespace dtgrasp::archive

namespace dtgrasp::messages {

/// One EvalResult sample borrowing copies of the result's joints, fingers and contacts.
/// Movable (the borrowed buffers move with it), not copyable.
class EvalResultOut {
 public:
  /// Throws std::length_error for a link name or a sequence over its bound.
  explicit EvalResultOut(const sim::EvalResult& result);
  EvalResultOut(EvalResultOut&&) noexcept = default;
  EvalResultOut(const EvalResultOut&) = delete;
  EvalResultOut& operator=(const EvalResultOut&) = delete;
  const dtgrasp_msg_EvalResult& sample() const { return sample_; }

 private:
  std::vector<double> joint_values_;
  std::vector<dtgrasp_msg_FingerOutcome> fingers_;
  std::vector<dtgrasp_msg_Contact> contacts_;
  dtgrasp_msg_EvalResult sample_{};
};

/// Equal to the encoded sim::EvalResult bit for bit. Throws BadSample naming `where`
/// (non-finite values, a rotation that is not one, enums out of range, volume without
/// has_volume).
sim::EvalResult Decode(const dtgrasp_msg_EvalResult& sample, const std::string& where);

struct SimResults {
  std::string job_id;
  std::string worker_id;
  std::uint64_t batch_id = 0;
  std::uint32_t epoch = 0;
  int round = 1;
  std::vector<planner::Evaluation> results;  ///< in the batch's order
  double evaluation_seconds = 0.0;
  /// A refinement batch's outcomes, in the batch's order (results is empty then).
  std::vector<pipeline::RefineResult> refinements;
};

class SimResultsOut {
 public:
  /// Throws std::length_error as EvalResultOut, or over MAX_BATCH_CANDIDATES results,
  /// MAX_REFINE_ITEMS refinements or planner::kMaxRefinementFound grasps found by one.
  explicit SimResultsOut(const SimResults& results);
  SimResultsOut(const SimResultsOut&) = delete;
  SimResultsOut& operator=(const SimResultsOut&) = delete;
  const dtgrasp_msg_SimResults& sample() const { return sample_; }

 private:
  std::vector<EvalResultOut> results_;
  std::vector<dtgrasp_msg_CandidateResult> items_;
  std::vector<EvalResultOut> refined_results_;
  std::vector<dtgrasp_msg_RefinedGrasp> refinements_;
  std::vector<EvalResultOut> found_results_;
  std::vector<dtgrasp_msg_FoundGrasp> found_;
  dtgrasp_msg_SimResults sample_{};
};

/// Throws BadSample (empty ids, a bad candidate or result; both results and
/// refinements; an improved refinement whose candidate is not marked refined; a found
/// grasp of no refinement, out of order, not marked refined, not force closure, or over
/// planner::kMaxRefinementFound of one refinement).
SimResults DecodeSimResults(const dtgrasp_msg_SimResults& sample);

struct GraspSet {
  std::string job_id;
  JobState state = JobState::kDone;  ///< kDone or kFailed
  std::string message;
  /// The totals; levels, threads and seconds are not sent (the rounds are in PlanRounds).
  planner::PlanStats stats;
  std::string mesh_hash;
  /// Best first. Grasp::request is not sent: planner::MakeRequest(grasp.candidate,
  /// config) rebuilds it; decoded grasps have a default one.
  std::vector<planner::Grasp> grasps;
  std::string archive_path;  ///< empty if the ranker wrote none
  std::int64_t stamp_us = 0;
};

class GraspSetOut {
 public:
  /// Throws std::length_error for a string or sequence over its bound.
  explicit GraspSetOut(const GraspSet& set);
  GraspSetOut(const GraspSetOut&) = delete;
  GraspSetOut& operator=(const GraspSetOut&) = delete;
  const dtgrasp_msg_GraspSet& sample() const { return sample_; }

 private:
  std::vector<EvalResultOut> results_;
  std::vector<dtgrasp_msg_RankedGrasp> grasps_;
  dtgrasp_msg_GraspSet sample_{};
};

/// Throws BadSample (empty job_id, a state other than done or failed, a bad grasp).
GraspSet DecodeGraspSet(const dtgrasp_msg_GraspSet& sample);

/// The GraspSet of a job the ranker finished: done, `result`'s totals (levels included,
/// for DoneStatus) and grasps, the message "N distinct grasps, M stable"; stamp_us 0.
GraspSet DoneGraspSet(const std::string& job_id, planner::PlanResult result, const std::string& mesh_hash,
                      const std::string& archive_path);

/// The same from the job's archive as the ranker writes it (`plan` its grasps.pb,
/// `archive_path` its directory): equal to the GraspSet it published when the job
/// finished, field for field, but stamp_us (0). Throws std::invalid_argument as
/// archive::FromProto(GraspPlan) does.
GraspSet DoneGraspSet(const archive::GraspPlan& plan, const std::string& archive_path);

/// The JobStatus DONE of the job of `set` (from DoneGraspSet; `planned_rounds` the rounds
/// it had at most): the totals, the levels, the message and where the archive is.
JobStatus DoneStatus(const GraspSet& set, int planned_rounds);

}  // namespace dtgrasp::messages
