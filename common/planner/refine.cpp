#include "planner/refine.h"

#include "math/ranges.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <nlopt.hpp>

namespace dtgrasp::planner {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A grasp that is not force closure scores this (NLopt minimises; force closure: -ε < 0).
constexpr double kNotForceClosure = 1.0;
// What a call past the budget returns (NLopt may ask once more than maxeval allows).
constexpr double kPastBudget = 2.0;

bool HasSpread(const hand::HandModel& hand) { return hand.spread().upper > hand.spread().lower; }

void CheckIn(const char* field, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << "RefineConfig." << field << " = " << v << " is out of range [" << lo << ", " << hi << "]";
    throw std::invalid_argument(s.str());
  }
}

double Score(const sim::EvalResult& r) {
  return r.status == sim::EvalStatus::kGrasped && r.force_closure ? -r.epsilon : kNotForceClosure;
}

}  // namespace

std::string_view ToString(RefineAlgorithm a) {
  switch (a) {
    case RefineAlgorithm::kSbplx:
      return "sbplx";
    case RefineAlgorithm::kBobyqa:
      return "bobyqa";
    case RefineAlgorithm::kCobyla:
      return "cobyla";
    case RefineAlgorithm::kNelderMead:
      return "neldermead";
  }
  return "?";
}

RefineAlgorithm ParseRefineAlgorithm(std::string_view text) {
  for (RefineAlgorithm a : {RefineAlgorithm::kSbplx, RefineAlgorithm::kBobyqa, RefineAlgorithm::kCobyla,
                            RefineAlgorithm::kNelderMead}) {
    if (text == ToString(a)) return a;
  }
  throw std::invalid_argument("refinement algorithm '" + std::string(text) +
                              "' is not one of sbplx, bobyqa, cobyla, neldermead");
}

void RefineConfig::Validate() const {
  CheckIn("top", top, math::kRefineTopRange.min, math::kRefineTopRange.max);
  CheckIn("per_grasp", static_cast<double>(per_grasp), math::kRefinePerGraspRange.min, math::kRefinePerGraspRange.max);
  CheckIn("budget_share", budget_share, math::kRefineBudgetShareRange.min, math::kRefineBudgetShareRange.max);
  CheckIn("step_position", step_position, 1e-5, 0.05);
  CheckIn("step_standoff", step_standoff, 0.0, 0.05);
  CheckIn("step_roll_deg", step_roll_deg, 0.0, 90.0);
  CheckIn("step_tilt_deg", step_tilt_deg, 0.0, 45.0);
  CheckIn("step_spread_deg", step_spread_deg, 0.0, 90.0);
  CheckIn("bound", bound, 0.1, 10.0);
}

Candidate RefinedCandidate(const Candidate& from, const double* x, const RefineConfig& config,
                           const hand::HandModel& hand) {
  Candidate c = from;
  c.refined = true;
  bool zero = true;
  for (int i = 0; i < kRefineVariables; ++i) zero = zero && x[i] == 0.0;
  if (zero) return c;
  const Eigen::Matrix3d R0 = from.X_OH.linear();
  // Two axes across the approach: the hand's x (its y when x is the approach) made
  // orthogonal to it, and approach x that (the Barrett: x_H and y_H).
  const Eigen::Vector3d& a = from.approach_O;
  const Eigen::Vector3d& a_H = hand.settings().approach_axis_H;
  const Eigen::Vector3d x_H = std::abs(a_H.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = (R0 * (x_H - x_H.dot(a_H) * a_H)).normalized();
  const Eigen::Vector3d v = a.cross(u);
  const Eigen::Matrix3d roll(Eigen::AngleAxisd(x[3] * config.step_roll_deg * kDeg, a));
  const Eigen::Matrix3d tilt(Eigen::AngleAxisd(x[4] * config.step_tilt_deg * kDeg, u) *
                             Eigen::AngleAxisd(x[5] * config.step_tilt_deg * kDeg, v));
  const Eigen::Matrix3d R = tilt * roll * R0;
  // Tilted about A, so the hand still aims at the approach point; then moved.
  Eigen::Vector3d p = from.p_OA + tilt * (from.X_OH.translation() - from.p_OA);
  c.approach_O = (tilt * a).normalized();
  c.thumb_O = (tilt * roll * from.thumb_O).normalized();
  const Eigen::Vector3d across = x[0] * config.step_position * (tilt * u) + x[1] * config.step_position * (tilt * v);
  p += across;
  p -= x[2] * config.step_standoff * c.approach_O;
  c.X_OH.linear() = R;
  c.X_OH.translation() = p;
  c.p_OA = from.p_OA + across;
  c.nhat_OA = -c.approach_O;
  if (HasSpread(hand)) {
    c.spread = std::clamp(from.spread + x[6] * config.step_spread_deg * kDeg, hand.spread().lower, hand.spread().upper);
  }
  return c;
}

namespace {

struct Search {
  const Candidate& from;
  const RefineConfig& config;
  const hand::HandModel& hand;
  const std::function<sim::EvalResult(const Candidate&)>& evaluate;
  std::size_t budget;
  double start_score;
  std::size_t simulations = 0;
  Refinement best;
  double best_score;
  std::exception_ptr error;

  double operator()(const std::vector<double>& x) {
    bool zero = true;
    for (double xi : x) zero = zero && xi == 0.0;
    if (zero) return start_score;  // the start itself, simulated already
    if (simulations >= budget) return kPastBudget;
    double full[kRefineVariables] = {0, 0, 0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < x.size(); ++i) full[i] = x[i];
    const Candidate c = RefinedCandidate(from, full, config, hand);
    ++simulations;
    sim::EvalResult r;
    try {
      r = evaluate(c);
    } catch (...) {  // NLopt would turn it into its own; it is rethrown after the search
      error = std::current_exception();
      throw nlopt::forced_stop();
    }
    const double s = Score(r);
    if (s < kNotForceClosure) best.found.push_back({c, r});  // in the order simulated; sorted at the end
    if (s < best_score) {  // strictly better: the first of equals stays
      best_score = s;
      best.improved = true;
      best.candidate = c;
      best.result = std::move(r);
    }
    return s;
  }
};

double Objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  return (*static_cast<Search*>(data))(x);
}

nlopt::algorithm NloptAlgorithm(RefineAlgorithm a) {
  switch (a) {
    case RefineAlgorithm::kSbplx:
      return nlopt::LN_SBPLX;
    case RefineAlgorithm::kBobyqa:
      return nlopt::LN_BOBYQA;
    case RefineAlgorithm::kCobyla:
      return nlopt::LN_COBYLA;
    case RefineAlgorithm::kNelderMead:
      return nlopt::LN_NELDERMEAD;
  }
  return nlopt::LN_SBPLX;
}

}  // namespace

Refinement RefineGrasp(const Candidate& from, const sim::EvalResult& start, std::size_t budget,
                       const RefineConfig& config, const hand::HandModel& hand,
                       const std::function<sim::EvalResult(const Candidate&)>& evaluate) {
  config.Validate();
  Search search{from, config, hand, evaluate, budget, Score(start), 0, {}, Score(start), nullptr};
  search.best.candidate = from;
  search.best.result = start;
  if (budget == 0 || search.start_score >= kNotForceClosure) return search.best;  // only force closure is refined
  const unsigned n = HasSpread(hand) ? kRefineVariables : kRefineVariables - 1;
  nlopt::opt opt(NloptAlgorithm(config.algorithm), n);
  opt.set_lower_bounds(std::vector<double>(n, -config.bound));
  opt.set_upper_bounds(std::vector<double>(n, config.bound));
  opt.set_initial_step(1.0);
  opt.set_maxeval(static_cast<int>(std::min<std::size_t>(budget + 1, 1u << 30)));  // +1: the start, not simulated
  opt.set_min_objective(Objective, &search);
  std::vector<double> x(n, 0.0);
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as doubles go: the best so far stands.
  } catch (const nlopt::forced_stop&) {
  }
  if (search.error) std::rethrow_exception(search.error);
  search.best.simulations = search.simulations;
  std::stable_sort(search.best.found.begin(), search.best.found.end(),
                   [](const SearchGrasp& a, const SearchGrasp& b) { return a.result.epsilon > b.result.epsilon; });
  return search.best;
}

}  // namespace dtgrasp::planner
