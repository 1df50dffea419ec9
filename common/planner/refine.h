#pragma once
// Local refinement of the best grasps (beyond the paper): a bounded derivative-free
// search (NLopt) over each start pose's neighbourhood — offsets in the plane across the
// approach, the distance along it, roll about it, tilt of it about the approach point, and
// the spread — whose objective is the simulated ε on the original mesh (a grasp that is
// not force closure scores below every force-closure one). Deterministic: fixed start
// steps and bounds, no random numbers; each grasp's search runs on one thread, so the
// result does not depend on the number of threads.

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hand/hand_model.h"
#include "planner/candidates.h"
#include "sim/sim.h"

namespace dtgrasp::planner {

/// NLopt's local derivative-free algorithms (the objective is discontinuous: contacts
/// appear and vanish at thresholds).
enum class RefineAlgorithm { kSbplx, kBobyqa, kCobyla, kNelderMead };

/// "sbplx", "bobyqa", "cobyla", "neldermead".
std::string_view ToString(RefineAlgorithm algorithm);
/// The inverse; throws std::invalid_argument naming the text.
RefineAlgorithm ParseRefineAlgorithm(std::string_view text);

struct RefineConfig {
  /// Distinct grasps refined, best first, math::kRefineTopRange ([0, 100]); 0: no
  /// refinement.
  int top = 0;
  /// Simulations per refined grasp at most, math::kRefinePerGraspRange ([1, 10000]). (40:
  /// the best of planner_bench's sweep, bench/planner.)
  std::size_t per_grasp = 40;
  /// Under a total simulation budget (PlannerConfig::max_simulations), the share of it
  /// kept for refinement at most, math::kRefineBudgetShareRange ([0, 1]): the planning rounds get the rest, and
  /// refinement what they leave (at most top x per_grasp). 0.3 from planner_bench with the
  /// Barrett after GraspIt!'s meshes: against the better naive sampler at 100 / 300 / 1 000
  /// simulations, shares 0.5, 0.3, 0.2 gave x0.84 / 0.98 / 1.04, x0.90 / 1.00 / 1.04 and
  /// x0.90 / 1.00 / 1.04 (ahead or level on 2, 3, 2 of 11 objects at 100).
  double budget_share = 0.3;
  /// COBYLA from planner_bench once a search's other grasps were ranked too (MergeRefinements):
  /// against the better naive sampler at 100 / 300 / 1 000 simulations, x1.03 / 1.06 / 1.08
  /// against SBPLX's x1.00 / 1.02 / 1.07 (BOBYQA was below COBYLA when measured before the
  /// small-budget rule of RefineTasks). Its first steps along each variable in turn give
  /// distinct neighbours of the grasp.
  RefineAlgorithm algorithm = RefineAlgorithm::kCobyla;
  /// The search's first steps (one unit of each normalised variable), and its bounds
  /// (`bound` units either way): position across and along the approach (m), roll and
  /// tilt (degrees), spread (degrees; only for a hand with a spread range).
  double step_position = 0.005;
  double step_standoff = 0.01;
  double step_roll_deg = 10.0;
  double step_tilt_deg = 8.0;
  double step_spread_deg = 10.0;
  double bound = 3.0;

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// The variables of the search, normalised (x = 0: the start pose itself).
inline constexpr int kRefineVariables = 7;  // du, dv, dstandoff, roll, tilt_u, tilt_v, spread

/// The candidate that refinement variables `x` (size kRefineVariables; in units of the
/// config's steps) make of `from`: the hand turned about the approach (roll) and the
/// approach tilted about the approach point A (tilt_u, tilt_v about the hand's x and y
/// axes), then moved across the approach (du, dv along x_H, y_H) and along it (the start
/// backed off by dstandoff), the spread changed (clamped to the hand's range). The id is
/// `from`'s and `refined` is set. Exact for x = 0 (the same pose, bit for bit).
Candidate RefinedCandidate(const Candidate& from, const double* x, const RefineConfig& config,
                           const hand::HandModel& hand);

/// A start pose a search simulated, and its simulation.
struct SearchGrasp {
  Candidate candidate;  ///< refined set, the id of the candidate searched from
  sim::EvalResult result;
};

/// One grasp's refinement.
struct Refinement {
  bool improved = false;       ///< a start pose with a higher ε (force closure) was found
  Candidate candidate;         ///< the best found (`from` when not improved)
  sim::EvalResult result;      ///< its simulation
  std::size_t simulations = 0;  ///< simulations spent (<= the budget given)
  /// Force-closure grasps the search simulated, best first (ε descending, ties in the
  /// order simulated; the best, when improved, is the first): RefineGrasp returns all of
  /// them, RunRefineTask (planner.h) the distinct ones. They are real simulations of the
  /// budget, and the planner ranks them with the rest: a search's second-best grasp, if
  /// distinct, is a grasp too.
  std::vector<SearchGrasp> found;
};

/// Refines one force-closure grasp: `from` and its simulation `start` (request: the
/// planner's simulation request; its X_OH and spread are replaced). At most `budget`
/// simulations (0: none). `evaluate` simulates a candidate (the planner's
/// EvaluateCandidate with its config). Deterministic.
Refinement RefineGrasp(const Candidate& from, const sim::EvalResult& start, std::size_t budget,
                       const RefineConfig& config, const hand::HandModel& hand,
                       const std::function<sim::EvalResult(const Candidate&)>& evaluate);

}  // namespace dtgrasp::planner
