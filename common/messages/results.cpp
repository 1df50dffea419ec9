#include "messages/results.h"

#include "archive/plan.h"
#include "messages/internal.h"
#include "messages/work.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {

static_assert(dtgrasp_msg_MAX_REFINE_FOUND == dtgrasp_msg_MAX_REFINE_ITEMS * planner::kMaxRefinementFound,
              "a refinement batch's found grasps: MAX_REFINE_ITEMS x kMaxRefinementFound");

using internal::At;
using internal::Finite;
using transport::Borrow;
using transport::SetString;

EvalResultOut::EvalResultOut(const sim::EvalResult& r) : joint_values_(r.joint_values) {
  for (const sim::FingerOutcome& f : r.fingers) {
    fingers_.push_back(
        {static_cast<dtgrasp_msg_FingerStop>(f.stop), f.value, f.broke_away, f.touched_object, f.touched_obstacle});
  }
  contacts_.resize(r.contacts.size());
  for (std::size_t i = 0; i < r.contacts.size(); ++i) {
    const sim::Contact& c = r.contacts[i];
    dtgrasp_msg_Contact& o = contacts_[i];
    internal::SetVec3(c.p_OC, o.p_OC);
    internal::SetVec3(c.nhat_OC, o.nhat_OC);
    o.link = static_cast<std::uint16_t>(c.link);
    SetString(o.link_name, c.link_name, "EvalResult.contacts[" + std::to_string(i) + "].link_name");
    o.triangle = c.triangle;
    o.merged = static_cast<std::uint32_t>(c.merged);
  }
  sample_.status = static_cast<dtgrasp_msg_EvalStatus>(r.status);
  internal::Encode(r.X_OH, &sample_.X_OH);
  sample_.approach_distance = r.approach_distance;
  sample_.joint_values = Borrow<dds_sequence_double>(joint_values_);
  sample_.fingers = Borrow<dds_sequence_dtgrasp_msg_FingerOutcome>(fingers_);
  sample_.contacts = Borrow<dds_sequence_dtgrasp_msg_Contact>(contacts_);
  sample_.quality_computed = r.quality_computed;
  sample_.epsilon = r.epsilon;
  sample_.has_volume = r.volume.has_value();
  sample_.volume = r.volume.value_or(0.0);
  sample_.force_closure = r.force_closure;
  sample_.quality_status = static_cast<dtgrasp_msg_QualityStatus>(r.quality_status);
  sample_.quality_fell_back = r.quality_fell_back;
  sample_.steps.approach = static_cast<std::uint32_t>(r.steps.approach);
  sample_.steps.approach_bisection = static_cast<std::uint32_t>(r.steps.approach_bisection);
  sample_.steps.close = static_cast<std::uint32_t>(r.steps.close);
  sample_.steps.close_bisection = static_cast<std::uint32_t>(r.steps.close_bisection);
  sample_.steps.collision_queries = static_cast<std::uint64_t>(r.steps.collision_queries);
  sample_.start_blocked = r.start_blocked;
  sample_.approach_stopped = r.approach_stopped;
}

sim::EvalResult Decode(const dtgrasp_msg_EvalResult& s, const std::string& where) {
  sim::EvalResult r;
  r.status = internal::Enum<sim::EvalStatus>(s.status, 4, where + ".status");
  r.X_OH = internal::Decode(s.X_OH, where + ".X_OH");
  r.approach_distance = Finite(s.approach_distance, where + ".approach_distance");
  for (std::uint32_t i = 0; i < s.joint_values._length; ++i) {
    r.joint_values.push_back(Finite(s.joint_values._buffer[i], At(where + ".joint_values", i)));
  }
  for (std::uint32_t i = 0; i < s.fingers._length; ++i) {
    const dtgrasp_msg_FingerOutcome& f = s.fingers._buffer[i];
    const std::string field = At(where + ".fingers", i);
    r.fingers.push_back({internal::Enum<sim::FingerStop>(f.stop, 3, field + ".stop"),
                         Finite(f.value, field + ".value"), f.broke_away, f.touched_object, f.touched_obstacle});
  }
  for (std::uint32_t i = 0; i < s.contacts._length; ++i) {
    const dtgrasp_msg_Contact& c = s.contacts._buffer[i];
    const std::string field = At(where + ".contacts", i);
    sim::Contact o;
    o.p_OC = internal::Vec3(c.p_OC, field + ".p_OC");
    o.nhat_OC = internal::Vec3(c.nhat_OC, field + ".nhat_OC");
    o.link = c.link;
    o.link_name = internal::String(c.link_name, field + ".link_name", true);
    o.triangle = c.triangle;
    if (c.merged == 0) internal::Bad(field + ".merged", 0, "is out of range [1, inf)");
    o.merged = static_cast<int>(c.merged);
    r.contacts.push_back(std::move(o));
  }
  r.quality_computed = s.quality_computed;
  r.epsilon = Finite(s.epsilon, where + ".epsilon");
  if (s.has_volume) {
    r.volume = Finite(s.volume, where + ".volume");
  } else if (s.volume != 0.0) {
    internal::Bad(where + ".volume", s.volume, "is set but has_volume is false (send 0)");
  }
  r.force_closure = s.force_closure;
  r.quality_status = internal::Enum<quality::QualityStatus>(s.quality_status, 5, where + ".quality_status");
  r.quality_fell_back = s.quality_fell_back;
  r.steps.approach = static_cast<int>(s.steps.approach);
  r.steps.approach_bisection = static_cast<int>(s.steps.approach_bisection);
  r.steps.close = static_cast<int>(s.steps.close);
  r.steps.close_bisection = static_cast<int>(s.steps.close_bisection);
  r.steps.collision_queries = static_cast<long>(s.steps.collision_queries);
  r.start_blocked = s.start_blocked;
  r.approach_stopped = s.approach_stopped;
  return r;
}

SimResultsOut::SimResultsOut(const SimResults& r) {
  if (r.results.size() > dtgrasp_msg_MAX_BATCH_CANDIDATES) {
    throw std::length_error("SimResults.results: " + std::to_string(r.results.size()) + " results, at most " +
                            std::to_string(dtgrasp_msg_MAX_BATCH_CANDIDATES));
  }
  results_.reserve(r.results.size());
  items_.resize(r.results.size());
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    Encode(r.results[i].candidate, &items_[i].candidate);
    items_[i].result = results_.emplace_back(r.results[i].result).sample();
  }
  SetString(sample_.job_id, r.job_id, "SimResults.job_id");
  SetString(sample_.worker_id, r.worker_id, "SimResults.worker_id");
  sample_.batch_id = r.batch_id;
  sample_.epoch = r.epoch;
  sample_.round = static_cast<std::uint16_t>(r.round);
  sample_.results = Borrow<dds_sequence_dtgrasp_msg_CandidateResult>(items_);
  sample_.evaluation_seconds = r.evaluation_seconds;
  if (r.refinements.size() > dtgrasp_msg_MAX_REFINE_ITEMS) {
    throw std::length_error("SimResults.refinements: " + std::to_string(r.refinements.size()) +
                            " refinements, at most " + std::to_string(dtgrasp_msg_MAX_REFINE_ITEMS));
  }
  refined_results_.reserve(r.refinements.size());
  refinements_.resize(r.refinements.size());
  for (std::size_t i = 0; i < r.refinements.size(); ++i) {
    const pipeline::RefineResult& in = r.refinements[i];
    dtgrasp_msg_RefinedGrasp& o = refinements_[i];
    o.grasp = static_cast<std::uint32_t>(in.grasp);
    o.improved = in.refinement.improved;
    Encode(in.refinement.candidate, &o.candidate);
    o.result = refined_results_.emplace_back(in.refinement.result).sample();
    o.simulations = static_cast<std::uint32_t>(std::min<std::size_t>(in.refinement.simulations, UINT32_MAX));
  }
  sample_.refinements = Borrow<dds_sequence_dtgrasp_msg_RefinedGrasp>(refinements_);
  std::size_t found = 0;
  for (std::size_t i = 0; i < r.refinements.size(); ++i) {
    const std::size_t n = r.refinements[i].refinement.found.size();
    if (n > planner::kMaxRefinementFound) {
      throw std::length_error(At("SimResults.refinements", i) + ".found: " + std::to_string(n) + " grasps, at most " +
                              std::to_string(planner::kMaxRefinementFound));
    }
    found += n;
  }
  found_results_.reserve(found);  // the samples point into them
  found_.resize(found);
  std::size_t k = 0;
  for (std::size_t i = 0; i < r.refinements.size(); ++i) {
    for (const planner::SearchGrasp& g : r.refinements[i].refinement.found) {
      dtgrasp_msg_FoundGrasp& o = found_[k++];
      o.refinement = static_cast<std::uint32_t>(i);
      Encode(g.candidate, &o.candidate);
      o.result = found_results_.emplace_back(g.result).sample();
    }
  }
  sample_.found = Borrow<dds_sequence_dtgrasp_msg_FoundGrasp>(found_);
}

SimResults DecodeSimResults(const dtgrasp_msg_SimResults& s) {
  SimResults r;
  r.job_id = internal::String(s.job_id, "SimResults.job_id", true);
  r.worker_id = internal::String(s.worker_id, "SimResults.worker_id", true);
  r.batch_id = s.batch_id;
  r.epoch = s.epoch;
  r.round = s.round;
  for (std::uint32_t i = 0; i < s.results._length; ++i) {
    const std::string field = At("SimResults.results", i);
    r.results.push_back({Decode(s.results._buffer[i].candidate, field + ".candidate"),
                         Decode(s.results._buffer[i].result, field + ".result")});
  }
  r.evaluation_seconds = Finite(s.evaluation_seconds, "SimResults.evaluation_seconds");
  if (s.results._length > 0 && s.refinements._length > 0) {
    throw BadSample("SimResults has both results and refinements");
  }
  for (std::uint32_t i = 0; i < s.refinements._length; ++i) {
    const dtgrasp_msg_RefinedGrasp& o = s.refinements._buffer[i];
    const std::string field = At("SimResults.refinements", i);
    pipeline::RefineResult out;
    out.grasp = o.grasp;
    out.refinement.improved = o.improved;
    out.refinement.candidate = Decode(o.candidate, field + ".candidate");
    if (o.improved && !out.refinement.candidate.refined) {
      throw BadSample(field + ".candidate is improved but not marked refined");
    }
    out.refinement.result = Decode(o.result, field + ".result");
    out.refinement.simulations = o.simulations;
    r.refinements.push_back(std::move(out));
  }
  for (std::uint32_t i = 0; i < s.found._length; ++i) {
    const dtgrasp_msg_FoundGrasp& o = s.found._buffer[i];
    const std::string field = At("SimResults.found", i);
    if (o.refinement >= r.refinements.size()) {
      throw BadSample(field + ".refinement = " + std::to_string(o.refinement) + " is not one of the " +
                      std::to_string(r.refinements.size()) + " refinements");
    }
    if (i > 0 && o.refinement < s.found._buffer[i - 1].refinement) {
      throw BadSample(field + " is out of order: by refinement, each one's best first");
    }
    std::vector<planner::SearchGrasp>& found = r.refinements[o.refinement].refinement.found;
    planner::SearchGrasp g{Decode(o.candidate, field + ".candidate"), Decode(o.result, field + ".result")};
    if (!g.candidate.refined) throw BadSample(field + ".candidate is not marked refined");
    if (g.result.status != sim::EvalStatus::kGrasped || !g.result.force_closure) {
      throw BadSample(field + ".result is not a force-closure grasp");
    }
    if (!found.empty() && g.result.epsilon > found.back().result.epsilon) {
      throw BadSample(field + " is out of order: by refinement, each one's best first");
    }
    if (found.size() == planner::kMaxRefinementFound) {
      throw BadSample(field + ": more than " + std::to_string(planner::kMaxRefinementFound) +
                      " grasps found by one refinement");
    }
    found.push_back(std::move(g));
  }
  return r;
}

GraspSetOut::GraspSetOut(const GraspSet& g) {
  results_.reserve(g.grasps.size());
  grasps_.resize(g.grasps.size());
  for (std::size_t i = 0; i < g.grasps.size(); ++i) {
    const planner::Grasp& in = g.grasps[i];
    dtgrasp_msg_RankedGrasp& o = grasps_[i];
    o.rank = static_cast<std::uint32_t>(in.rank);
    Encode(in.candidate, &o.candidate);
    o.level = static_cast<std::uint16_t>(in.level);
    o.node = static_cast<std::uint16_t>(in.node);
    o.epsilon = in.epsilon;
    o.has_volume = in.volume.has_value();
    o.volume = in.volume.value_or(0.0);
    o.stable = in.stable;
    o.cluster_size = static_cast<std::uint32_t>(in.cluster_size);
    o.result = results_.emplace_back(in.result).sample();
  }
  const planner::PlanStats& s = g.stats;
  SetString(sample_.job_id, g.job_id, "GraspSet.job_id");
  sample_.state = static_cast<dtgrasp_msg_JobState>(g.state);
  SetString(sample_.message, g.message, "GraspSet.message");
  sample_.generated = static_cast<std::uint32_t>(s.generated);
  sample_.simulated = static_cast<std::uint32_t>(s.simulated);
  sample_.start_in_collision = static_cast<std::uint32_t>(s.start_in_collision);
  sample_.missed = static_cast<std::uint32_t>(s.missed);
  sample_.not_force_closure = static_cast<std::uint32_t>(s.not_force_closure);
  sample_.quality_failed = static_cast<std::uint32_t>(s.quality_failed);
  sample_.force_closure = static_cast<std::uint32_t>(s.force_closure);
  sample_.stable = static_cast<std::uint32_t>(s.stable);
  sample_.quality_fallbacks = static_cast<std::uint32_t>(s.quality_fallbacks);
  sample_.flat_nodes = static_cast<std::uint32_t>(s.flat_nodes);
  sample_.start_blocked = static_cast<std::uint32_t>(s.start_blocked);
  sample_.approach_blocked = static_cast<std::uint32_t>(s.approach_blocked);
  sample_.final_blocked = static_cast<std::uint32_t>(s.final_blocked);
  sample_.refined = static_cast<std::uint32_t>(s.refined);
  sample_.refined_improved = static_cast<std::uint32_t>(s.refined_improved);
  sample_.refinement_simulations = static_cast<std::uint32_t>(s.refinement_simulations);
  sample_.distinct = static_cast<std::uint32_t>(s.distinct);
  sample_.distinct_stable = static_cast<std::uint32_t>(s.distinct_stable);
  sample_.best_epsilon = s.best_epsilon;
  sample_.greedy_stopped = s.greedy_stopped;
  sample_.budget_reached = s.budget_reached;
  SetString(sample_.mesh_hash, g.mesh_hash, "GraspSet.mesh_hash");
  sample_.grasps = Borrow<dds_sequence_dtgrasp_msg_RankedGrasp>(grasps_);
  SetString(sample_.archive_path, g.archive_path, "GraspSet.archive_path");
  sample_.stamp_us = g.stamp_us;
}

GraspSet DecodeGraspSet(const dtgrasp_msg_GraspSet& m) {
  GraspSet g;
  g.job_id = internal::String(m.job_id, "GraspSet.job_id", true);
  g.state = internal::Enum<JobState>(m.state, 7, "GraspSet.state");
  if (g.state != JobState::kDone && g.state != JobState::kFailed) {
    internal::Bad("GraspSet.state", ToString(g.state), "is neither done nor failed");
  }
  g.message = internal::String(m.message, "GraspSet.message", false);
  planner::PlanStats& s = g.stats;
  s.generated = m.generated;
  s.simulated = m.simulated;
  s.start_in_collision = m.start_in_collision;
  s.missed = m.missed;
  s.not_force_closure = m.not_force_closure;
  s.quality_failed = m.quality_failed;
  s.force_closure = m.force_closure;
  s.stable = m.stable;
  s.quality_fallbacks = m.quality_fallbacks;
  s.flat_nodes = m.flat_nodes;
  s.start_blocked = m.start_blocked;
  s.approach_blocked = m.approach_blocked;
  s.final_blocked = m.final_blocked;
  s.refined = m.refined;
  s.refined_improved = m.refined_improved;
  s.refinement_simulations = m.refinement_simulations;
  s.distinct = m.distinct;
  s.distinct_stable = m.distinct_stable;
  s.best_epsilon = Finite(m.best_epsilon, "GraspSet.best_epsilon");
  s.greedy_stopped = m.greedy_stopped;
  s.budget_reached = m.budget_reached;
  g.mesh_hash = internal::String(m.mesh_hash, "GraspSet.mesh_hash", false);
  for (std::uint32_t i = 0; i < m.grasps._length; ++i) {
    const dtgrasp_msg_RankedGrasp& o = m.grasps._buffer[i];
    const std::string field = At("GraspSet.grasps", i);
    planner::Grasp grasp;
    grasp.rank = static_cast<int>(o.rank);
    grasp.candidate = Decode(o.candidate, field + ".candidate");
    grasp.id = grasp.candidate.id;
    grasp.level = o.level;
    grasp.node = o.node;
    grasp.epsilon = Finite(o.epsilon, field + ".epsilon");
    if (o.has_volume) grasp.volume = Finite(o.volume, field + ".volume");
    grasp.stable = o.stable;
    if (o.cluster_size == 0) internal::Bad(field + ".cluster_size", 0, "is out of range [1, inf)");
    grasp.cluster_size = o.cluster_size;
    grasp.result = Decode(o.result, field + ".result");
    g.grasps.push_back(std::move(grasp));
  }
  g.archive_path = internal::String(m.archive_path, "GraspSet.archive_path", false);
  g.stamp_us = m.stamp_us;
  return g;
}

GraspSet DoneGraspSet(const std::string& job_id, planner::PlanResult result, const std::string& mesh_hash,
                      const std::string& archive_path) {
  GraspSet set;
  set.job_id = job_id;
  set.state = JobState::kDone;
  set.stats = std::move(result.stats);
  set.mesh_hash = mesh_hash;
  set.grasps = std::move(result.grasps);
  set.archive_path = archive_path;
  set.message = std::to_string(set.stats.distinct) + " distinct grasps, " +
                std::to_string(set.stats.distinct_stable) + " stable";
  return set;
}

GraspSet DoneGraspSet(const archive::GraspPlan& plan, const std::string& archive_path) {
  return DoneGraspSet(plan.job_id(), archive::FromProto(plan), plan.input_hash(), archive_path);
}

JobStatus DoneStatus(const GraspSet& set, int planned_rounds) {
  JobStatus s;
  s.job_id = set.job_id;
  s.state = JobState::kDone;
  s.best_quality = set.stats.best_epsilon;
  s.candidates_generated = set.stats.generated;
  s.candidates_simulated = set.stats.simulated;
  s.grasps_stable = set.stats.stable;
  s.level_count = planned_rounds;
  for (const planner::LevelStats& l : set.stats.levels) {
    s.levels.push_back({l.level, l.generated, l.simulated, l.stable, l.best_epsilon});
  }
  s.message = set.message + (set.archive_path.empty() ? "" : "; archive " + set.archive_path);
  return s;
}

}  // namespace dtgrasp::messages
