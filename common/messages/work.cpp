#include "messages/work.h"

#include "messages/internal.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {

using internal::At;
using internal::Finite;
using transport::Borrow;
using transport::SetString;

void Encode(const planner::Candidate& c, dtgrasp_msg_Candidate* out) {
  out->id.node = static_cast<std::uint16_t>(c.id.node);
  out->id.point = static_cast<std::uint32_t>(c.id.point);
  out->id.orientation = static_cast<std::uint8_t>(c.id.orientation);
  out->level = static_cast<std::uint16_t>(c.level);
  internal::SetVec3(c.p_OA, out->p_OA);
  internal::SetVec3(c.nhat_OA, out->nhat_OA);
  internal::SetVec3(c.approach_O, out->approach_O);
  internal::SetVec3(c.thumb_O, out->thumb_O);
  internal::Encode(c.X_OH, &out->X_OH);
  out->spread = c.spread;
  out->refined = c.refined;
}

planner::Candidate Decode(const dtgrasp_msg_Candidate& s, const std::string& where) {
  planner::Candidate c;
  c.id.node = s.id.node;
  c.id.point = static_cast<int>(s.id.point);
  if (s.id.orientation > 2) internal::Bad(where + ".id.orientation", int{s.id.orientation}, "is out of range [0, 2]");
  c.id.orientation = s.id.orientation;
  c.level = s.level;
  c.p_OA = internal::Vec3(s.p_OA, where + ".p_OA");
  c.nhat_OA = internal::Vec3(s.nhat_OA, where + ".nhat_OA");
  c.approach_O = internal::Vec3(s.approach_O, where + ".approach_O");
  c.thumb_O = internal::Vec3(s.thumb_O, where + ".thumb_O");
  c.X_OH = internal::Decode(s.X_OH, where + ".X_OH");
  c.spread = Finite(s.spread, where + ".spread");
  c.refined = s.refined;
  return c;
}

WorkAssignmentOut::WorkAssignmentOut(const WorkAssignment& w) {
  if (w.candidates.size() > dtgrasp_msg_MAX_BATCH_CANDIDATES) {
    throw std::length_error("WorkAssignment.candidates: " + std::to_string(w.candidates.size()) +
                            " candidates, at most " + std::to_string(dtgrasp_msg_MAX_BATCH_CANDIDATES));
  }
  if (w.refinements.size() > dtgrasp_msg_MAX_REFINE_ITEMS) {
    throw std::length_error("WorkAssignment.refinements: " + std::to_string(w.refinements.size()) +
                            " refinements, at most " + std::to_string(dtgrasp_msg_MAX_REFINE_ITEMS));
  }
  candidates_.resize(w.candidates.size());
  for (std::size_t i = 0; i < w.candidates.size(); ++i) Encode(w.candidates[i], &candidates_[i]);
  starts_.reserve(w.refinements.size());
  refinements_.resize(w.refinements.size());
  for (std::size_t i = 0; i < w.refinements.size(); ++i) {
    const planner::RefineTask& t = w.refinements[i];
    refinements_[i].grasp = static_cast<std::uint32_t>(t.grasp);
    Encode(t.candidate, &refinements_[i].candidate);
    refinements_[i].start = starts_.emplace_back(t.start).sample();
    refinements_[i].budget = static_cast<std::uint32_t>(std::min<std::size_t>(t.budget, UINT32_MAX));
  }
  SetString(sample_.worker_id, w.worker_id, "WorkAssignment.worker_id");
  SetString(sample_.job_id, w.job_id, "WorkAssignment.job_id");
  sample_.round = static_cast<std::uint16_t>(w.round);
  sample_.level = static_cast<std::uint16_t>(w.level);
  sample_.batch_id = w.batch_id;
  sample_.epoch = w.epoch;
  sample_.deadline_ms = w.deadline_ms;
  sample_.candidates = Borrow<dds_sequence_dtgrasp_msg_Candidate>(candidates_);
  sample_.refinements = Borrow<dds_sequence_dtgrasp_msg_RefineItem>(refinements_);
}

WorkAssignment DecodeWorkAssignment(const dtgrasp_msg_WorkAssignment& s) {
  WorkAssignment w;
  w.worker_id = internal::String(s.worker_id, "WorkAssignment.worker_id", true);
  w.job_id = internal::String(s.job_id, "WorkAssignment.job_id", true);
  if (s.round == 0) internal::Bad("WorkAssignment.round", 0, "is out of range [1, 64]");
  w.round = s.round;
  w.level = s.level;
  w.batch_id = s.batch_id;
  w.epoch = s.epoch;
  w.deadline_ms = s.deadline_ms;
  if (s.candidates._length == 0 && s.refinements._length == 0) {
    throw BadSample("WorkAssignment has no candidate and no refinement");
  }
  if (s.candidates._length > 0 && s.refinements._length > 0) {
    throw BadSample("WorkAssignment has both candidates and refinements");
  }
  for (std::uint32_t i = 0; i < s.candidates._length; ++i) {
    w.candidates.push_back(Decode(s.candidates._buffer[i], At("WorkAssignment.candidates", i)));
  }
  for (std::uint32_t i = 0; i < s.refinements._length; ++i) {
    const dtgrasp_msg_RefineItem& r = s.refinements._buffer[i];
    const std::string field = At("WorkAssignment.refinements", i);
    planner::RefineTask t;
    t.grasp = r.grasp;
    t.candidate = Decode(r.candidate, field + ".candidate");
    t.start = Decode(r.start, field + ".start");
    // 0 when a total budget left the task nothing (planner::RefineTasks).
    if (r.budget > math::kRefinePerGraspRange.max) {
      const math::Range range{0, math::kRefinePerGraspRange.max};
      internal::Bad(field + ".budget", r.budget, "is out of range " + range.ToString());
    }
    t.budget = r.budget;
    w.refinements.push_back(std::move(t));
  }
  return w;
}

dtgrasp_msg_WorkerStatus Encode(const WorkerStatus& w) {
  dtgrasp_msg_WorkerStatus m{};
  SetString(m.worker_id, w.worker_id, "WorkerStatus.worker_id");
  SetString(m.host, w.host, "WorkerStatus.host");
  m.pid = w.pid;
  m.slots = static_cast<std::uint16_t>(w.slots);
  m.busy = static_cast<std::uint16_t>(w.busy);
  m.threads = static_cast<std::uint16_t>(w.threads);
  m.state = static_cast<dtgrasp_msg_WorkerState>(w.state);
  SetString(m.job_id, w.job_id, "WorkerStatus.job_id");
  m.batches_done = w.batches_done;
  m.candidates_done = w.candidates_done;
  m.rate = w.rate;
  m.started_us = w.started_us;
  m.stamp_us = w.stamp_us;
  return m;
}

WorkerStatus DecodeWorkerStatus(const dtgrasp_msg_WorkerStatus& m) {
  WorkerStatus w;
  w.worker_id = internal::String(m.worker_id, "WorkerStatus.worker_id", true);
  w.host = internal::String(m.host, "WorkerStatus.host", false);
  w.pid = m.pid;
  if (m.slots == 0) internal::Bad("WorkerStatus.slots", 0, "is out of range [1, 65535]");
  if (m.busy > m.slots) internal::Bad("WorkerStatus.busy", m.busy, "is more than slots = " + std::to_string(m.slots));
  w.slots = m.slots;
  w.busy = m.busy;
  w.threads = m.threads;
  w.state = internal::Enum<WorkerState>(m.state, 4, "WorkerStatus.state");
  w.job_id = internal::String(m.job_id, "WorkerStatus.job_id", false);
  w.batches_done = m.batches_done;
  w.candidates_done = m.candidates_done;
  w.rate = Finite(m.rate, "WorkerStatus.rate");
  w.started_us = m.started_us;
  w.stamp_us = m.stamp_us;
  return w;
}

PlanRoundsOut::PlanRoundsOut(const PlanRounds& r) {
  if (r.rounds.size() > dtgrasp_msg_MAX_LEVELS) {
    throw std::length_error("PlanRounds.rounds: " + std::to_string(r.rounds.size()) + " rounds, at most " +
                            std::to_string(dtgrasp_msg_MAX_LEVELS));
  }
  rounds_.resize(r.rounds.size());
  nodes_.reserve(r.rounds.size());
  for (std::size_t i = 0; i < r.rounds.size(); ++i) {
    const planner::LevelStats& l = r.rounds[i];
    dtgrasp_msg_RoundStats& o = rounds_[i];
    o.level = static_cast<std::uint16_t>(l.level);
    nodes_.emplace_back(l.nodes.begin(), l.nodes.end());
    o.nodes = Borrow<dds_sequence_unsigned_short>(nodes_.back());
    o.generated = static_cast<std::uint32_t>(l.generated);
    o.simulated = static_cast<std::uint32_t>(l.simulated);
    o.start_in_collision = static_cast<std::uint32_t>(l.start_in_collision);
    o.missed = static_cast<std::uint32_t>(l.missed);
    o.not_force_closure = static_cast<std::uint32_t>(l.not_force_closure);
    o.quality_failed = static_cast<std::uint32_t>(l.quality_failed);
    o.force_closure = static_cast<std::uint32_t>(l.force_closure);
    o.stable = static_cast<std::uint32_t>(l.stable);
    o.quality_fallbacks = static_cast<std::uint32_t>(l.quality_fallbacks);
    o.flat_nodes = static_cast<std::uint32_t>(l.flat_nodes);
    o.start_blocked = static_cast<std::uint32_t>(l.start_blocked);
    o.approach_blocked = static_cast<std::uint32_t>(l.approach_blocked);
    o.final_blocked = static_cast<std::uint32_t>(l.final_blocked);
    o.best_epsilon = l.best_epsilon;
    o.seconds = l.seconds;
  }
  SetString(sample_.job_id, r.job_id, "PlanRounds.job_id");
  sample_.rounds = Borrow<dds_sequence_dtgrasp_msg_RoundStats>(rounds_);
  sample_.planned_rounds = static_cast<std::uint16_t>(r.planned_rounds);
  sample_.complete = r.complete;
  sample_.greedy_stopped = r.greedy_stopped;
  sample_.budget_reached = r.budget_reached;
  sample_.round = static_cast<std::uint16_t>(r.current.round);
  sample_.level = static_cast<std::uint16_t>(r.current.level);
  sample_.generated = static_cast<std::uint32_t>(r.current.generated);
  sample_.dispatched = static_cast<std::uint32_t>(r.current.dispatched);
  sample_.done = static_cast<std::uint32_t>(r.current.done);
  sample_.stamp_us = r.stamp_us;
  sample_.generated_ahead = static_cast<std::uint32_t>(r.generated_ahead);
  sample_.refine_tasks = static_cast<std::uint32_t>(r.refine_tasks);
  sample_.refine_dispatched = static_cast<std::uint32_t>(r.refine_dispatched);
  sample_.refine_done = static_cast<std::uint32_t>(r.refine_done);
}

PlanRounds DecodePlanRounds(const dtgrasp_msg_PlanRounds& s) {
  PlanRounds r;
  r.job_id = internal::String(s.job_id, "PlanRounds.job_id", true);
  for (std::uint32_t i = 0; i < s.rounds._length; ++i) {
    const dtgrasp_msg_RoundStats& o = s.rounds._buffer[i];
    const std::string field = At("PlanRounds.rounds", i);
    planner::LevelStats l;
    l.level = o.level;
    for (std::uint32_t k = 0; k < o.nodes._length; ++k) l.nodes.push_back(o.nodes._buffer[k]);
    l.generated = o.generated;
    l.simulated = o.simulated;
    l.start_in_collision = o.start_in_collision;
    l.missed = o.missed;
    l.not_force_closure = o.not_force_closure;
    l.quality_failed = o.quality_failed;
    l.force_closure = o.force_closure;
    l.stable = o.stable;
    l.quality_fallbacks = o.quality_fallbacks;
    l.flat_nodes = o.flat_nodes;
    l.start_blocked = o.start_blocked;
    l.approach_blocked = o.approach_blocked;
    l.final_blocked = o.final_blocked;
    l.best_epsilon = Finite(o.best_epsilon, field + ".best_epsilon");
    l.seconds = Finite(o.seconds, field + ".seconds");
    r.rounds.push_back(std::move(l));
  }
  r.planned_rounds = s.planned_rounds;
  r.complete = s.complete;
  r.greedy_stopped = s.greedy_stopped;
  r.budget_reached = s.budget_reached;
  r.current = {s.round, s.level, s.generated, s.dispatched, s.done};
  r.stamp_us = s.stamp_us;
  r.generated_ahead = s.generated_ahead;
  r.refine_tasks = s.refine_tasks;
  r.refine_dispatched = s.refine_dispatched;
  r.refine_done = s.refine_done;
  return r;
}

}  // namespace dtgrasp::messages
