#include "superquadric/fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "superquadric/radial_distance.h"

namespace dtgrasp::superquadric {

namespace {

constexpr int kParams = 11;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, kParams>;
using Vector11 = Eigen::Matrix<double, kParams, 1>;
using Matrix11 = Eigen::Matrix<double, kParams, kParams>;

// Smallest relative spread (standard deviation over the largest one) a cloud may have
// in any direction before it counts as collinear or coplanar.
constexpr double kMinRelativeSpread = 1e-7;

[[noreturn]] void ThrowConfig(const std::string& field, double value, const std::string& range) {
  std::ostringstream msg;
  msg << "FitConfig." << field << " = " << value << " is out of range " << range;
  throw std::invalid_argument(msg.str());
}

// params ⊕ step: sizes, exponents and position add; the rotation turns about S's axes.
internal::FitParams Apply(const internal::FitParams& p, const Vector11& step) {
  internal::FitParams q = p;
  q.a += step.segment<3>(0);
  q.e1 += step(3);
  q.e2 += step(4);
  q.p_NS += step.segment<3>(5);
  const Eigen::Vector3d w = step.segment<3>(8);
  const double angle = w.norm();
  if (angle > 0.0) {
    const Eigen::Quaterniond turned(Eigen::Quaterniond(p.R_NS) * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)));
    q.R_NS = turned.normalized().toRotationMatrix();
  }
  internal::FitProblem::Project(q);
  return q;
}

}  // namespace

void FitConfig::Validate() const {
  if (!(max_iterations >= 1 && max_iterations <= 10000)) ThrowConfig("max_iterations", max_iterations, "[1, 10000]");
  if (!(function_tolerance >= 0.0 && function_tolerance < 0.1)) {
    ThrowConfig("function_tolerance", function_tolerance, "[0, 0.1)");
  }
  if (!(rms_tolerance >= 0.0 && rms_tolerance < 0.1)) ThrowConfig("rms_tolerance", rms_tolerance, "[0, 0.1)");
  if (!(step_tolerance >= 0.0 && step_tolerance < 0.1)) ThrowConfig("step_tolerance", step_tolerance, "[0, 0.1)");
  if (!(initial_damping > 0.0 && initial_damping <= 1e3)) ThrowConfig("initial_damping", initial_damping, "(0, 1e3]");
  if (!(screening_iterations >= 0 && screening_iterations <= max_iterations)) {
    ThrowConfig("screening_iterations", screening_iterations, "[0, max_iterations]");
  }
}

std::string_view ToString(FitStatus status) {
  switch (status) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kIterationLimit: return "iteration limit";
  }
  return "unknown";
}

namespace internal {

FitProblem::FitProblem(std::span<const Eigen::Vector3d> points_O) {
  const std::size_t n = points_O.size();
  if (n < static_cast<std::size_t>(kParams)) {
    throw std::invalid_argument("superquadric fit needs at least 11 points (one per parameter), got " +
                                std::to_string(n));
  }
  Eigen::AlignedBox3d box;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = points_O[i];
    if (!p.allFinite()) {
      std::ostringstream msg;
      msg << "superquadric fit: point " << i << " is not finite (" << p.x() << ", " << p.y() << ", " << p.z() << ")";
      throw std::invalid_argument(msg.str());
    }
    box.extend(p);
    sum += p;
  }
  centroid_O_ = sum / static_cast<double>(n);
  bbox_diagonal_ = box.diagonal().norm();
  if (!(bbox_diagonal_ > 0.0)) {
    throw std::invalid_argument("superquadric fit: all " + std::to_string(n) + " points coincide");
  }
  scale_ = bbox_diagonal_;
  points_N_.resize(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    points_N_[i] = (points_O[i] - centroid_O_) / scale_;
    covariance.noalias() += points_N_[i] * points_N_[i].transpose();
  }
  covariance /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  // Eigen sorts ascending; columns by decreasing variance, right-handed.
  const Eigen::Vector3d variance = eigen.eigenvalues().reverse().cwiseMax(0.0);
  axes_N_ = eigen.eigenvectors().rowwise().reverse();
  axes_N_.col(2) = axes_N_.col(0).cross(axes_N_.col(1));
  const double largest = std::sqrt(variance(0));
  if (std::sqrt(variance(1)) < kMinRelativeSpread * largest) {
    throw std::invalid_argument("superquadric fit: the " + std::to_string(n) +
                                " points are collinear (no spread across their line)");
  }
  if (std::sqrt(variance(2)) < kMinRelativeSpread * largest) {
    throw std::invalid_argument("superquadric fit: the " + std::to_string(n) +
                                " points are coplanar (no spread across their plane)");
  }
}

FitParams FitProblem::InitialGuess(int z_axis) const {
  // z_S = principal axis z_axis; x_S, y_S the other two in cyclic order (right-handed).
  FitParams p;
  p.R_NS.col(2) = axes_N_.col(z_axis);
  p.R_NS.col(0) = axes_N_.col((z_axis + 1) % 3);
  p.R_NS.col(1) = axes_N_.col((z_axis + 2) % 3);
  Eigen::AlignedBox3d box_S;
  for (const Eigen::Vector3d& p_N : points_N_) box_S.extend(p.R_NS.transpose() * p_N);
  p.p_NS = p.R_NS * box_S.center();
  p.a = 0.5 * box_S.sizes();
  p.e1 = 1.0;
  p.e2 = 1.0;
  Project(p);
  return p;
}

void FitProblem::Project(FitParams& p) {
  p.a = p.a.cwiseMax(kMinSize).cwiseMin(kMaxSize);
  p.e1 = std::clamp(p.e1, kMinExponent, kMaxExponent);
  p.e2 = std::clamp(p.e2, kMinExponent, kMaxExponent);
}

double FitProblem::Cost(const FitParams& params) const {
  double cost = 0.0;
  const Eigen::Matrix3d R_SN = params.R_NS.transpose();
  const Eigen::Vector3d log_a = params.a.array().log().matrix();
  for (const Eigen::Vector3d& p_N : points_N_) {
    const double r = EvaluateRadial(R_SN * (p_N - params.p_NS), params.a, log_a, params.e1, params.e2).r;
    cost += r * r;
  }
  return cost;
}

double FitProblem::Linearise(const FitParams& params, Eigen::VectorXd& r, Jacobian& J) const {
  const std::size_t n = points_N_.size();
  r.resize(static_cast<Eigen::Index>(n));
  J.resize(static_cast<Eigen::Index>(n), kParams);
  const Eigen::Matrix3d R_SN = params.R_NS.transpose();
  double cost = 0.0;
  const Eigen::Vector3d log_a = params.a.array().log().matrix();
  RadialDerivatives d;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = R_SN * (points_N_[i] - params.p_NS);
    const RadialValue v = EvaluateRadial(q, params.a, log_a, params.e1, params.e2, &d);
    const auto row = static_cast<Eigen::Index>(i);
    r(row) = v.r;
    cost += v.r * v.r;
    J.block<1, 3>(row, 0) = d.dr_da.transpose();
    J(row, 3) = d.dr_de1;
    J(row, 4) = d.dr_de2;
    // q = R_SN (p - p_NS): dq/dp_NS = -R_SN; a turn w of S about its axes: dq = q x w.
    J.block<1, 3>(row, 5) = -(params.R_NS * d.dr_dq).transpose();
    J.block<1, 3>(row, 8) = d.dr_dq.cross(q).transpose();
  }
  return cost;
}

LmRun FitProblem::RunLevenbergMarquardt(const FitParams& start, const FitConfig& config) const {
  LmRun run;
  run.params = start;
  Project(run.params);
  Eigen::VectorXd r, r_trial;
  Jacobian J, J_trial;
  run.cost = Linearise(run.params, r, J);
  const double n = static_cast<double>(points_N_.size());
  Matrix11 H = J.transpose() * J;
  Vector11 g = J.transpose() * r;
  double lambda = config.initial_damping * H.diagonal().maxCoeff();
  double nu = 2.0;
  run.status = FitStatus::kIterationLimit;
  // Lower/upper bound of the bounded parameters (sizes, exponents).
  const auto at_bound = [](const FitParams& p, int i, double gi) {
    const double value = i < 3 ? p.a(i) : (i == 3 ? p.e1 : p.e2);
    const double lo = i < 3 ? kMinSize : kMinExponent, hi = i < 3 ? kMaxSize : kMaxExponent;
    return (value <= lo && gi > 0.0) || (value >= hi && gi < 0.0);
  };
  while (run.iterations < config.max_iterations) {
    if (!(run.cost > 0.0)) {
      run.status = FitStatus::kConverged;
      break;
    }
    // Active set: a parameter held at a bound by the gradient does not move this step.
    std::array<bool, kParams> fixed{};
    for (int i = 0; i < 5; ++i) fixed[i] = at_bound(run.params, i, g(i));
    Matrix11 A = H;
    Vector11 b = -g;
    const double diag_floor = 1e-12 * std::max(H.diagonal().maxCoeff(), 1e-300);
    for (int i = 0; i < kParams; ++i) {
      A(i, i) += lambda * std::max(H(i, i), diag_floor);
      if (fixed[i]) {
        A.row(i).setZero();
        A.col(i).setZero();
        A(i, i) = 1.0;
        b(i) = 0.0;
      }
    }
    const Vector11 step = A.ldlt().solve(b);
    ++run.iterations;
    const FitParams trial = Apply(run.params, step);
    const double trial_cost = Linearise(trial, r_trial, J_trial);
    // Gain ratio against the linear model's predicted decrease for the unprojected step.
    const double predicted = -(2.0 * step.dot(g) + step.dot(H * step));
    if (std::isfinite(trial_cost) && trial_cost < run.cost) {
      const double decrease = run.cost - trial_cost;
      const double rho = predicted > 0.0 ? decrease / predicted : 0.0;
      run.params = trial;
      run.cost = trial_cost;
      std::swap(r, r_trial);
      std::swap(J, J_trial);
      H.noalias() = J.transpose() * J;
      g.noalias() = J.transpose() * r;
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      const double rms_decrease = std::sqrt((run.cost + decrease) / n) - std::sqrt(run.cost / n);
      if (decrease <= config.function_tolerance * (run.cost + decrease) || rms_decrease <= config.rms_tolerance ||
          step.cwiseAbs().maxCoeff() <= config.step_tolerance) {
        run.status = FitStatus::kConverged;
        break;
      }
    } else {
      lambda *= nu;
      nu *= 2.0;
      if (!(lambda < 1e16 * std::max(H.diagonal().maxCoeff(), 1.0)) ||
          step.cwiseAbs().maxCoeff() <= config.step_tolerance) {
        run.status = FitStatus::kConverged;  // no step lowers the cost: a minimum
        break;
      }
    }
  }
  return run;
}

FitResult FitProblem::MakeResult(const LmRun& run) const {
  FitResult result;
  Superquadric& sq = result.superquadric;
  sq.a = run.params.a * scale_;
  sq.e1 = run.params.e1;
  sq.e2 = run.params.e2;
  sq.X_OS.setIdentity();
  sq.X_OS.linear() = run.params.R_NS;
  sq.X_OS.translation() = centroid_O_ + scale_ * run.params.p_NS;
  const double n = static_cast<double>(points_N_.size());
  result.rms_distance = scale_ * std::sqrt(run.cost / n);
  result.bbox_diagonal = bbox_diagonal_;
  result.rms_relative = result.rms_distance / bbox_diagonal_;
  result.iterations = run.iterations;
  result.status = run.status;
  return result;
}

}  // namespace internal

FitResult FitSuperquadric(std::span<const Eigen::Vector3d> points_O, const FitConfig& config) {
  config.Validate();
  const internal::FitProblem problem(points_O);
  internal::LmRun best;
  best.cost = std::numeric_limits<double>::infinity();
  int best_axis = 0, total = 0;
  const int guesses = config.try_all_axes ? 3 : 1;
  const bool screen = guesses > 1 && config.screening_iterations > 0;
  FitConfig first_leg = config;
  if (screen) first_leg.max_iterations = config.screening_iterations;
  for (int axis = 0; axis < guesses; ++axis) {
    const internal::LmRun run = problem.RunLevenbergMarquardt(problem.InitialGuess(axis), first_leg);
    total += run.iterations;
    if (run.cost < best.cost) {  // ties keep the lower axis index
      best = run;
      best_axis = axis;
    }
  }
  if (screen && best.status == FitStatus::kIterationLimit) {
    FitConfig rest = config;
    rest.max_iterations = config.max_iterations - config.screening_iterations;
    if (rest.max_iterations > 0) {
      internal::LmRun run = problem.RunLevenbergMarquardt(best.params, rest);
      total += run.iterations;
      run.iterations += best.iterations;
      best = run;
    }
  }
  FitResult result = problem.MakeResult(best);
  result.total_iterations = total;
  result.z_axis = best_axis;
  return result;
}

}  // namespace dtgrasp::superquadric
