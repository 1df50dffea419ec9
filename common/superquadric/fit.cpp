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
#include "math/errors.h"

namespace dtgrasp::superquadric {

namespace {

constexpr int kParams = 11;
using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, kParams>;
using Vector11 = Eigen::Matrix<double, kParams, 1>;
using Matrix11 = Eigen::Matrix<double, kParams, kParams>;

// Smallest relative spread (standard deviation over the largest one) a cloud may have
// in any direction before it counts as collinear or coplanar.
constexpr double kMinRelativeSpread = 1e-7;

constexpr std::string_view kConfig = "FitConfig";  // the struct Validate() names in its errors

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
  if (!(max_iterations >= 1 && max_iterations <= 10000)) math::ThrowOutOfRange(kConfig, "max_iterations", max_iterations, "[1, 10000]");
  if (!(function_tolerance >= 0.0 && function_tolerance < 0.1)) {
    math::ThrowOutOfRange(kConfig, "function_tolerance", function_tolerance, "[0, 0.1)");
  }
  if (!(rms_tolerance >= 0.0 && rms_tolerance < 0.1)) math::ThrowOutOfRange(kConfig, "rms_tolerance", rms_tolerance, "[0, 0.1)");
  if (!(step_tolerance >= 0.0 && step_tolerance < 0.1)) math::ThrowOutOfRange(kConfig, "step_tolerance", step_tolerance, "[0, 0.1)");
  if (!(initial_damping > 0.0 && initial_damping <= 1e3)) math::ThrowOutOfRange(kConfig, "initial_damping", initial_damping, "(0, 1e3]");
  if (!(screening_iterations >= 0 && screening_iterations <= max_iterations)) {
    math::ThrowOutOfRange(kConfig, "screening_iterations", screening_iterations, "[0, max_iterations]");
  }
}

std::string_view ToString(FitStatus status) {
  switch (status) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kIterationLimit: return "iteration limit";
    case FitStatus::kFlat: return "flat";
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
  x_N_.resize(static_cast<Eigen::Index>(n));
  y_N_.resize(static_cast<Eigen::Index>(n));
  z_N_.resize(static_cast<Eigen::Index>(n));
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    points_N_[i] = (points_O[i] - centroid_O_) / scale_;
    covariance.noalias() += points_N_[i] * points_N_[i].transpose();
    const auto k = static_cast<Eigen::Index>(i);
    x_N_(k) = points_N_[i].x();
    y_N_(k) = points_N_[i].y();
    z_N_(k) = points_N_[i].z();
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

// The radial distance and its Jacobian over blocks of points at once (SoA arrays, so
// Eigen vectorises log/exp); the same formulas as EvaluateRadial in radial_distance.h,
// which stays the reference (tests compare the two and finite differences).
double FitProblem::Evaluate(const FitParams& params, Eigen::VectorXd* r_out, Jacobian* J_out) const {
  using Array = Eigen::ArrayXd;
  const Eigen::Index n = static_cast<Eigen::Index>(points_N_.size());
  if (r_out != nullptr) r_out->resize(n);
  if (J_out != nullptr) J_out->resize(n, kParams);
  constexpr Eigen::Index kBlock = 256;
  const Eigen::Matrix3d& R = params.R_NS;  // q = R^T (p - t)
  const Eigen::Vector3d& t = params.p_NS;
  const Eigen::Vector3d a = params.a;
  const Eigen::Vector3d log_a = a.array().log().matrix();
  const double e1 = params.e1, e2 = params.e2;
  const double k_uv = 2.0 / e2, k_b1 = e2 / e1, k_b2 = 2.0 / e1;
  double cost = 0.0;
  Array qx(kBlock), qy(kBlock), qz(kBlock), n_(kBlock), qx2(kBlock), qy2(kBlock), qz2(kBlock), ns(kBlock);
  Array u(kBlock), v(kBlock), ex(kBlock), inv(kBlock), A(kBlock), wu(kBlock), wv(kBlock);
  Array b1(kBlock), b2(kBlock), L(kBlock), w1(kBlock), w2(kBlock), rho(kBlock), r(kBlock);
  Array gqx(kBlock), gqy(kBlock), gqz(kBlock), tmp(kBlock);
  for (Eigen::Index i0 = 0; i0 < n; i0 += kBlock) {
    const Eigen::Index m = std::min(kBlock, n - i0);
    const auto X = x_N_.segment(i0, m) - t.x(), Y = y_N_.segment(i0, m) - t.y(), Z = z_N_.segment(i0, m) - t.z();
    qx.head(m) = R(0, 0) * X + R(1, 0) * Y + R(2, 0) * Z;
    qy.head(m) = R(0, 1) * X + R(1, 1) * Y + R(2, 1) * Z;
    qz.head(m) = R(0, 2) * X + R(1, 2) * Y + R(2, 2) * Z;
    n_.head(m) = (qx.head(m).square() + qy.head(m).square() + qz.head(m).square()).sqrt().max(1e-100);
    tmp.head(m) = 1e-18 * n_.head(m).square();  // delta^2, delta = 1e-9 |q|
    qx2.head(m) = qx.head(m).square() + tmp.head(m);
    qy2.head(m) = qy.head(m).square() + tmp.head(m);
    qz2.head(m) = qz.head(m).square() + tmp.head(m);
    ns.head(m) = (qx2.head(m) + qy2.head(m) + qz2.head(m)).sqrt();
    u.head(m) = k_uv * (0.5 * qx2.head(m).log() - log_a.x());
    v.head(m) = k_uv * (0.5 * qy2.head(m).log() - log_a.y());
    b2.head(m) = k_b2 * (0.5 * qz2.head(m).log() - log_a.z());
    // A = lse(u, v) with weights wu, wv.
    ex.head(m) = (-(u.head(m) - v.head(m)).abs()).exp();
    inv.head(m) = 1.0 / (1.0 + ex.head(m));
    A.head(m) = u.head(m).max(v.head(m)) + ex.head(m).log1p();
    wu.head(m) = (u.head(m) >= v.head(m)).select(inv.head(m), ex.head(m) * inv.head(m));
    wv.head(m) = (u.head(m) >= v.head(m)).select(ex.head(m) * inv.head(m), inv.head(m));
    // L = lse(b1, b2) = log F with weights w1, w2.
    b1.head(m) = k_b1 * A.head(m);
    ex.head(m) = (-(b1.head(m) - b2.head(m)).abs()).exp();
    inv.head(m) = 1.0 / (1.0 + ex.head(m));
    L.head(m) = b1.head(m).max(b2.head(m)) + ex.head(m).log1p();
    w1.head(m) = (b1.head(m) >= b2.head(m)).select(inv.head(m), ex.head(m) * inv.head(m));
    w2.head(m) = (b1.head(m) >= b2.head(m)).select(ex.head(m) * inv.head(m), inv.head(m));
    // rho = ns / G, log G = (e1/2) L.
    rho.head(m) = (ns.head(m).log() - 0.5 * e1 * L.head(m)).exp();
    r.head(m) = n_.head(m) - rho.head(m);
    cost += r.head(m).square().sum();
    if (r_out != nullptr) r_out->segment(i0, m) = r.head(m).matrix();
    if (J_out == nullptr) continue;
    Jacobian& J = *J_out;
    // d log G / d lx, ly, lz = w1 wu, w1 wv, w2.
    const auto gx = w1.head(m) * wu.head(m);
    const auto gy = w1.head(m) * wv.head(m);
    const auto gz = w2.head(m);
    J.col(0).segment(i0, m) = (-rho.head(m) * gx / a.x()).matrix();
    J.col(1).segment(i0, m) = (-rho.head(m) * gy / a.y()).matrix();
    J.col(2).segment(i0, m) = (-rho.head(m) * gz / a.z()).matrix();
    // Entropies of the softmax weights (w log w = w (b - L)).
    J.col(3).segment(i0, m) =
        (-0.5 * rho.head(m) * (w1.head(m) * (b1.head(m) - L.head(m)) + w2.head(m) * (b2.head(m) - L.head(m)))).matrix();
    J.col(4).segment(i0, m) = (-0.5 * rho.head(m) * w1.head(m) *
                               (wu.head(m) * (u.head(m) - A.head(m)) + wv.head(m) * (v.head(m) - A.head(m))))
                                  .matrix();
    // dr/dq = q (1/n - (rho/ns)/ns) + rho dlogG/dq.
    tmp.head(m) = 1.0 / n_.head(m) - rho.head(m) / ns.head(m).square();
    gqx.head(m) = qx.head(m) * tmp.head(m) + rho.head(m) * gx * qx.head(m) / qx2.head(m);
    gqy.head(m) = qy.head(m) * tmp.head(m) + rho.head(m) * gy * qy.head(m) / qy2.head(m);
    gqz.head(m) = qz.head(m) * tmp.head(m) + rho.head(m) * gz * qz.head(m) / qz2.head(m);
    // Translation: dq/dt = -R^T, so dr/dt = -R dr/dq. Rotation about S's axes: dr/dw = dr/dq x q.
    J.col(5).segment(i0, m) = (-(R(0, 0) * gqx.head(m) + R(0, 1) * gqy.head(m) + R(0, 2) * gqz.head(m))).matrix();
    J.col(6).segment(i0, m) = (-(R(1, 0) * gqx.head(m) + R(1, 1) * gqy.head(m) + R(1, 2) * gqz.head(m))).matrix();
    J.col(7).segment(i0, m) = (-(R(2, 0) * gqx.head(m) + R(2, 1) * gqy.head(m) + R(2, 2) * gqz.head(m))).matrix();
    J.col(8).segment(i0, m) = (gqy.head(m) * qz.head(m) - gqz.head(m) * qy.head(m)).matrix();
    J.col(9).segment(i0, m) = (gqz.head(m) * qx.head(m) - gqx.head(m) * qz.head(m)).matrix();
    J.col(10).segment(i0, m) = (gqx.head(m) * qy.head(m) - gqy.head(m) * qx.head(m)).matrix();
  }
  return cost;
}

double FitProblem::Cost(const FitParams& params) const { return Evaluate(params, nullptr, nullptr); }

double FitProblem::Linearise(const FitParams& params, Eigen::VectorXd& r, Jacobian& J) const {
  return Evaluate(params, &r, &J);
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
