#include "archive/plan.h"

#include "archive/grasp.h"
#include "archive/tree.h"

namespace dtgrasp::archive {

namespace {

void ToProto(const planner::LevelStats& s, LevelStats* out) {
  out->set_level(static_cast<std::uint32_t>(s.level));
  for (int n : s.nodes) out->add_nodes(static_cast<std::uint32_t>(n));
  out->set_generated(static_cast<std::uint32_t>(s.generated));
  out->set_simulated(static_cast<std::uint32_t>(s.simulated));
  out->set_start_in_collision(static_cast<std::uint32_t>(s.start_in_collision));
  out->set_missed(static_cast<std::uint32_t>(s.missed));
  out->set_not_force_closure(static_cast<std::uint32_t>(s.not_force_closure));
  out->set_force_closure(static_cast<std::uint32_t>(s.force_closure));
  out->set_stable(static_cast<std::uint32_t>(s.stable));
  out->set_best_epsilon(s.best_epsilon);
  out->set_seconds(s.seconds);
  out->set_quality_failed(static_cast<std::uint32_t>(s.quality_failed));
  out->set_quality_fallbacks(static_cast<std::uint32_t>(s.quality_fallbacks));
  out->set_flat_nodes(static_cast<std::uint32_t>(s.flat_nodes));
}

}  // namespace

GraspPlan ToProto(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                  const planner::PlannerConfig& config, const planner::PlanResult& result,
                  const std::string& input_hash, const std::string& source) {
  GraspPlan out;
  out.set_input_hash(input_hash);
  out.set_source(source);
  PlanParams* p = out.mutable_params();
  p->set_mode(planner::ModeString(config.mode, config.level));
  p->set_threshold(config.threshold);
  p->set_top(static_cast<std::uint32_t>(config.top));
  p->set_spacing(config.candidates.spacing);
  p->set_standoff(config.candidates.standoff);
  p->set_spread(config.candidates.spread.value_or(model.hand().settings().spread_preset));
  p->set_mu(config.simulation.mu);
  p->set_distinct_position_tolerance(config.distinct.position_tolerance);
  p->set_distinct_angle_tolerance_deg(config.distinct.angle_tolerance_deg);
  p->set_distinct_joint_tolerance_deg(config.distinct.joint_tolerance_deg);
  p->set_hand(model.hand().name());
  const hand::HandModel& hand = model.hand();
  const sim::EvalRequest& r = config.simulation;
  p->set_contact_threshold(r.contact_threshold.value_or(hand.settings().contact_threshold));
  p->set_max_travel(r.max_travel.value_or(hand.settings().max_travel));
  p->set_approach_step(r.approach_step.value_or(sim::DefaultApproachStep(hand)));
  p->set_close_step(r.close_step.value_or(hand.settings().close_step));
  p->set_merge_distance(r.merge_distance.value_or(hand.settings().contact_merge_distance));
  p->set_self_collision(r.self_collision);
  p->set_quality_method(std::string(quality::ToString(r.quality_method)));
  p->set_min_cross(config.candidates.min_cross);
  p->set_duplicate_thumb_deg(config.candidates.duplicate_thumb_deg);
  p->set_candidates_per_cell(config.candidates.candidates_per_cell);
  p->set_candidate_seed(config.candidates.seed);
  p->set_max_simulations(config.max_simulations);
  *out.mutable_tree() = ToProto(tree, out.input_hash(), config.decomposition);
  for (const planner::Grasp& g : result.grasps) {
    PlannedGrasp* pg = out.add_grasps();
    pg->set_rank(static_cast<std::uint32_t>(g.rank));
    pg->set_candidate(g.id.ToString());
    pg->set_level(static_cast<std::uint32_t>(g.level));
    pg->set_node(static_cast<std::uint32_t>(g.node));
    pg->set_epsilon(g.epsilon);
    pg->set_stable(g.stable);
    pg->set_cluster_size(static_cast<std::uint32_t>(g.cluster_size));
    *pg->mutable_result() = ToProto(model, g.request, g.result);
  }
  const planner::PlanStats& s = result.stats;
  PlanStats* ps = out.mutable_stats();
  for (const auto& level : s.levels) ToProto(level, ps->add_levels());
  ps->set_generated(static_cast<std::uint32_t>(s.generated));
  ps->set_simulated(static_cast<std::uint32_t>(s.simulated));
  ps->set_start_in_collision(static_cast<std::uint32_t>(s.start_in_collision));
  ps->set_missed(static_cast<std::uint32_t>(s.missed));
  ps->set_not_force_closure(static_cast<std::uint32_t>(s.not_force_closure));
  ps->set_force_closure(static_cast<std::uint32_t>(s.force_closure));
  ps->set_stable(static_cast<std::uint32_t>(s.stable));
  ps->set_distinct(static_cast<std::uint32_t>(s.distinct));
  ps->set_distinct_stable(static_cast<std::uint32_t>(s.distinct_stable));
  ps->set_best_epsilon(s.best_epsilon);
  ps->set_greedy_stopped(s.greedy_stopped);
  ps->set_threads(static_cast<std::uint32_t>(s.threads));
  ps->set_seconds(s.seconds);
  ps->set_budget_reached(s.budget_reached);
  ps->set_quality_failed(static_cast<std::uint32_t>(s.quality_failed));
  ps->set_quality_fallbacks(static_cast<std::uint32_t>(s.quality_fallbacks));
  ps->set_flat_nodes(static_cast<std::uint32_t>(s.flat_nodes));
  return out;
}

}  // namespace dtgrasp::archive
