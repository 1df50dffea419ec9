#include "archive/plan.h"

#include <algorithm>
#include <cstdio>
#include <system_error>
#include <tuple>

#include "archive/convert.h"
#include "archive/grasp.h"
#include "archive/tree.h"

namespace dtgrasp::archive {

namespace {

namespace fs = std::filesystem;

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
  out->set_start_blocked(static_cast<std::uint32_t>(s.start_blocked));
  out->set_final_blocked(static_cast<std::uint32_t>(s.final_blocked));
  out->set_approach_blocked(static_cast<std::uint32_t>(s.approach_blocked));
}

// The counters planner::LevelStats and planner::PlanStats share, and their best ε and
// wall time, from their messages.
template <typename Message, typename Stats>
void CountsFromProto(const Message& m, const std::string& where, Stats& out) {
  out.generated = m.generated();
  out.simulated = m.simulated();
  out.start_in_collision = m.start_in_collision();
  out.missed = m.missed();
  out.not_force_closure = m.not_force_closure();
  out.quality_failed = m.quality_failed();
  out.force_closure = m.force_closure();
  out.stable = m.stable();
  out.quality_fallbacks = m.quality_fallbacks();
  out.flat_nodes = m.flat_nodes();
  out.start_blocked = m.start_blocked();
  out.final_blocked = m.final_blocked();
  out.approach_blocked = m.approach_blocked();
  out.best_epsilon = Finite(m.best_epsilon(), where + ".best_epsilon");
  out.seconds = Finite(m.seconds(), where + ".seconds");
}

planner::LevelStats FromProto(const LevelStats& s, const std::string& where) {
  planner::LevelStats out;
  out.level = static_cast<int>(s.level());
  for (std::uint32_t n : s.nodes()) out.nodes.push_back(static_cast<int>(n));
  CountsFromProto(s, where, out);
  return out;
}

// "node/point/orientation", exactly as planner::CandidateId::ToString writes it.
planner::CandidateId ParseCandidateId(const std::string& text, const std::string& field) {
  planner::CandidateId id;
  if (std::sscanf(text.c_str(), "%d/%d/%d", &id.node, &id.point, &id.orientation) != 3 || id.node < 0 ||
      id.point < 0 || id.orientation < 0 || id.orientation > 2 || id.ToString() != text) {
    throw std::invalid_argument(field + " = '" + text + "' is not a candidate id (node/point/orientation)");
  }
  return id;
}

planner::Grasp FromProto(const PlannedGrasp& g, const std::string& where) {
  if (!g.has_p_oa() || !g.has_nhat_oa() || !g.has_approach_o() || !g.has_thumb_o()) {
    throw std::invalid_argument(
        where + " has no p_OA, nhat_OA, approach_O or thumb_O (archived by an older dtgrasp)");
  }
  planner::Grasp out;
  out.rank = static_cast<int>(g.rank());
  out.id = ParseCandidateId(g.candidate(), where + ".candidate");
  out.level = static_cast<int>(g.level());
  out.node = static_cast<int>(g.node());
  out.epsilon = Finite(g.epsilon(), where + ".epsilon");
  out.stable = g.stable();
  if (g.cluster_size() == 0) {
    throw std::invalid_argument(where + ".cluster_size = 0 is out of range [1, inf)");
  }
  out.cluster_size = g.cluster_size();
  out.result = FromProto(g.result(), where + ".result");
  out.volume = out.result.volume;
  planner::Candidate& c = out.candidate;
  c.id = out.id;
  c.level = out.level;
  c.p_OA = Finite(FromProto(g.p_oa()), where + ".p_OA");
  c.nhat_OA = Finite(FromProto(g.nhat_oa()), where + ".nhat_OA");
  c.approach_O = Finite(FromProto(g.approach_o()), where + ".approach_O");
  c.thumb_O = Finite(FromProto(g.thumb_o()), where + ".thumb_O");
  c.refined = g.refined();
  c.X_OH = FromProto(g.result().x_oh_start(), where + ".result.X_OH_start");
  c.spread = Finite(g.result().spread(), where + ".result.spread");
  return out;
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
  p->set_aim(config.candidates.aim.value_or(model.hand().settings().approach_aim));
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
  p->set_refine_top(static_cast<std::uint32_t>(config.refine.top));
  p->set_refine_per_grasp(config.refine.per_grasp);
  p->set_refine_budget_share(config.refine.budget_share);
  p->set_refine_algorithm(std::string(planner::ToString(config.refine.algorithm)));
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
    ToProto(g.candidate.p_OA, pg->mutable_p_oa());
    ToProto(g.candidate.nhat_OA, pg->mutable_nhat_oa());
    ToProto(g.candidate.approach_O, pg->mutable_approach_o());
    ToProto(g.candidate.thumb_O, pg->mutable_thumb_o());
    pg->set_refined(g.candidate.refined);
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
  ps->set_start_blocked(static_cast<std::uint32_t>(s.start_blocked));
  ps->set_final_blocked(static_cast<std::uint32_t>(s.final_blocked));
  ps->set_approach_blocked(static_cast<std::uint32_t>(s.approach_blocked));
  ps->set_refined(static_cast<std::uint32_t>(s.refined));
  ps->set_refined_improved(static_cast<std::uint32_t>(s.refined_improved));
  ps->set_refinement_simulations(static_cast<std::uint32_t>(s.refinement_simulations));
  return out;
}

planner::PlanResult FromProto(const GraspPlan& plan) {
  planner::PlanResult out;
  for (int i = 0; i < plan.grasps_size(); ++i) {
    out.grasps.push_back(FromProto(plan.grasps(i), "grasps[" + std::to_string(i) + "]"));
  }
  const PlanStats& ps = plan.stats();
  planner::PlanStats& s = out.stats;
  for (int i = 0; i < ps.levels_size(); ++i) {
    s.levels.push_back(FromProto(ps.levels(i), "stats.levels[" + std::to_string(i) + "]"));
  }
  CountsFromProto(ps, "stats", s);
  s.distinct = ps.distinct();
  s.distinct_stable = ps.distinct_stable();
  s.greedy_stopped = ps.greedy_stopped();
  s.budget_reached = ps.budget_reached();
  s.threads = static_cast<int>(ps.threads());
  s.refined = ps.refined();
  s.refined_improved = ps.refined_improved();
  s.refinement_simulations = ps.refinement_simulations();
  return out;
}

int PlannedRounds(const GraspPlan& plan) {
  return planner::ParseMode(plan.params().mode()).first == planner::Mode::kLevel
             ? 1
             : static_cast<int>(plan.tree().leaves());
}

ArchiveScan ScanArchives(const std::filesystem::path& results, std::size_t max) {
  ArchiveScan scan;
  std::error_code error;
  if (!fs::exists(results, error)) return scan;
  std::vector<std::tuple<fs::file_time_type, std::string, fs::path>> found;  // (mtime, name, dir)
  for (const fs::directory_entry& entry : fs::directory_iterator(results)) {
    const fs::path pb = entry.path() / "grasps.pb";
    const fs::file_time_type mtime = fs::last_write_time(pb, error);
    if (error) {
      scan.skipped.emplace_back(entry.path(), pb.filename().string() + ": " + error.message());
      continue;
    }
    found.emplace_back(mtime, entry.path().filename().string(), entry.path());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(b), std::get<1>(a)) < std::tie(std::get<0>(a), std::get<1>(b));
  });
  for (const auto& [mtime, name, dir] : found) {
    if (scan.newest.size() == max) {
      ++scan.older;
    } else {
      scan.newest.push_back(dir);
    }
  }
  return scan;
}

}  // namespace dtgrasp::archive
