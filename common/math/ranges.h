#pragma once
// The ranges of the planning parameters that are part of dtgrasp's interface: the fields
// of the IDL's PlanParams (idl/job.idl) and their counterparts in the libraries'
// configs. Each range is defined here once: the Validate() functions check it and print
// it in their errors, the IDL comments state it, and tests/docs/ranges_test.cpp checks
// that the IDL states exactly these.

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace dtgrasp::math {

/// An interval of allowed values; `max` may be +inf (then max_open, "[0, inf)").
struct Range {
  double min = 0.0;
  double max = 0.0;
  bool min_open = false;  ///< "(min, ..." : min itself is excluded
  bool max_open = false;  ///< "..., max)" : max itself is excluded

  /// Whether v is in the range; false for NaN.
  constexpr bool Contains(double v) const {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  /// The interval as the docs and errors write it: "[1, 64]", "[0, inf)", "(0, 10]".
  std::string ToString() const {
    std::ostringstream s;
    s.precision(15);  // 1000000, not 1e+06
    s << (min_open ? "(" : "[") << min << ", ";
    if (std::isinf(max)) {
      s << "inf";
    } else {
      s << max;
    }
    s << (max_open ? ")" : "]");
    return s.str();
  }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// n, leaves of the decomposition tree (superquadric::DecompositionConfig::leaves; IDL
/// PlanParams.leaves). The tree has 2n - 1 nodes.
inline constexpr Range kLeavesRange{1, 64};
/// ε at or above which a grasp is stable and greedy planning stops
/// (planner::PlannerConfig::threshold; IDL PlanParams.quality_threshold). ε is not
/// bounded by 1 (it grows with μ), so neither is the threshold.
inline constexpr Range kQualityThresholdRange{0, kInf, false, true};
/// Distinct grasps reported (planner::PlannerConfig::top; IDL PlanParams.top_k); 0 reports
/// none (statistics only).
inline constexpr Range kTopRange{0, kInf, false, true};
/// Coulomb friction coefficient of the simulation's quality (sim::EvalRequest::mu,
/// planner::PlannerConfig::simulation.mu; IDL PlanParams.friction_mu); 0 = frictionless.
inline constexpr Range kFrictionMuRange{0, 10};
/// Edges of each linearised friction cone (quality::QualityRequest::cone_edges). Not a
/// job parameter: the planner's quality always uses the default, 8.
inline constexpr Range kFrictionConeEdgesRange{3, 1000};
/// Distance between neighbouring approach points, m (planner::CandidateConfig::spacing;
/// IDL PlanParams.spacing).
inline constexpr Range kSpacingRange{0, kInf, true, true};
/// Start distance of the hand off the superquadric surface, m
/// (planner::CandidateConfig::standoff; IDL PlanParams.standoff).
inline constexpr Range kStandoffRange{0, 1};
/// How far a candidate's approach turns from the inward normal toward the object's
/// centroid (planner::CandidateConfig::aim; IDL PlanParams.aim): 0 the normal, 1 the
/// centroid.
inline constexpr Range kAimRange{0, 1};
/// Surface points sampled for the decomposition
/// (superquadric::DecompositionConfig::sample_points; IDL PlanParams.sample_points).
inline constexpr Range kSamplePointsRange{100, 1e6};
/// Counts whose 0 means "no limit" (planner::PlannerConfig::max_simulations and
/// max_candidates; IDL PlanParams.max_simulations and max_candidates).
inline constexpr Range kLimitRange{0, kInf, false, true};
/// Distinct-grasp tolerances (planner::DistinctConfig; IDL PlanParams.position_tolerance,
/// angle_tolerance_deg, joint_tolerance_deg): m, degrees, degrees.
inline constexpr Range kPositionToleranceRange{0, 1};
inline constexpr Range kAngleToleranceDegRange{0, 180};
inline constexpr Range kJointToleranceDegRange{0, 360};
/// Refinement (planner::RefineConfig; IDL PlanParams.refine_top, refine_per_grasp,
/// refine_budget_share): grasps refined (0 = off), simulations per grasp, the share of a
/// total budget kept for it.
inline constexpr Range kRefineTopRange{0, 100};
inline constexpr Range kRefinePerGraspRange{1, 10000};
inline constexpr Range kRefineBudgetShareRange{0, 1};

}  // namespace dtgrasp::math
