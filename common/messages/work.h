#pragma once
// The work family (idl/work.idl): candidates, WorkAssignment, WorkerStatus, PlanRounds.
// Conventions: messages/messages.h.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dtgrasp.h"
#include "messages/messages.h"
#include "messages/results.h"
#include "pipeline/coordinator.h"
#include "planner/planner.h"

namespace dtgrasp::messages {

/// One candidate, nested in WorkAssignment, SimResults and GraspSet.
void Encode(const planner::Candidate& candidate, dtgrasp_msg_Candidate* out);
/// Throws BadSample naming `where` (e.g. "WorkAssignment.candidates[3]"): a non-finite
/// value, a rotation that is not one, an orientation above 2.
planner::Candidate Decode(const dtgrasp_msg_Candidate& sample, const std::string& where);

struct WorkAssignment {
  std::string worker_id;
  std::string job_id;
  int round = 1;
  int level = 1;
  std::uint64_t batch_id = 0;
  std::uint32_t epoch = 0;
  std::uint32_t deadline_ms = 0;
  std::vector<planner::Candidate> candidates;  ///< empty in a refinement batch
  std::vector<planner::RefineTask> refinements;  ///< a refinement batch's tasks (level 0)
};

class WorkAssignmentOut {
 public:
  /// Throws std::length_error for a string over its bound, over MAX_BATCH_CANDIDATES
  /// candidates or MAX_REFINE_ITEMS refinements, or as EvalResultOut.
  explicit WorkAssignmentOut(const WorkAssignment& work);
  WorkAssignmentOut(const WorkAssignmentOut&) = delete;
  WorkAssignmentOut& operator=(const WorkAssignmentOut&) = delete;
  const dtgrasp_msg_WorkAssignment& sample() const { return sample_; }

 private:
  std::vector<dtgrasp_msg_Candidate> candidates_;
  std::vector<EvalResultOut> starts_;
  std::vector<dtgrasp_msg_RefineItem> refinements_;
  dtgrasp_msg_WorkAssignment sample_{};
};

/// Throws BadSample (empty ids, round 0, a bad candidate or start; neither candidates nor
/// refinements, or both; a refinement's budget over 10000, refine_per_grasp's most).
WorkAssignment DecodeWorkAssignment(const dtgrasp_msg_WorkAssignment& sample);

enum class WorkerState { kStarting, kIdle, kBusy, kStopping };

struct WorkerStatus {
  std::string worker_id;
  std::string host;
  std::int32_t pid = 0;
  int slots = 1;
  int busy = 0;
  int threads = 1;
  WorkerState state = WorkerState::kStarting;
  std::string job_id;  ///< empty when idle
  std::uint64_t batches_done = 0;
  std::uint64_t candidates_done = 0;
  double rate = 0.0;  ///< evaluations per second over the last ~10 s
  std::int64_t started_us = 0;
  std::int64_t stamp_us = 0;
};

/// Throws std::length_error for a string over its bound.
dtgrasp_msg_WorkerStatus Encode(const WorkerStatus& status);
/// Throws BadSample (empty worker_id, state out of range, slots 0, busy > slots).
WorkerStatus DecodeWorkerStatus(const dtgrasp_msg_WorkerStatus& sample);

/// PlanRounds (the candidates service's report of a job's rounds) is the pipeline's own
/// struct: the Coordinator makes it and the Collector reads it (pipeline/coordinator.h).
using pipeline::PlanRounds;
using pipeline::RoundProgress;

class PlanRoundsOut {
 public:
  /// Throws std::length_error for a string or sequence over its bound.
  explicit PlanRoundsOut(const PlanRounds& rounds);
  PlanRoundsOut(const PlanRoundsOut&) = delete;
  PlanRoundsOut& operator=(const PlanRoundsOut&) = delete;
  const dtgrasp_msg_PlanRounds& sample() const { return sample_; }

 private:
  std::vector<dtgrasp_msg_RoundStats> rounds_;
  std::vector<std::vector<std::uint16_t>> nodes_;
  dtgrasp_msg_PlanRounds sample_{};
};

/// Throws BadSample (empty job_id, non-finite numbers).
PlanRounds DecodePlanRounds(const dtgrasp_msg_PlanRounds& sample);

}  // namespace dtgrasp::messages
