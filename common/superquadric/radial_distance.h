#pragma once
// The radial Euclidean distance of a point in the superquadric frame and its analytic
// derivatives, shared by the model, the fit and the benchmarks. Internal: the public
// entry points are Superquadric::SignedRadialDistance and FitSuperquadric.
//
// With G = F^(e1/2) (homogeneous of degree 1 in p: the superquadric's gauge function),
// the surface point on the ray through q is q / G, so
//   r = |q| - rho,  rho = |q| / G  (the surface radius in q's direction).
// Everything runs in logarithms: log G = (e1/2) lse((e2/e1) lse(u, v), (2/e1) lz) with
// lx = log|x/a1|, u = (2/e2) lx, ... and lse the log-sum-exp. The softmax weights of
// the two log-sum-exps give bounded derivatives; d(log G)/d e1 and d e2 are entropies of
// those weights. No power of a small exponent is ever formed, so e -> 0.1 cannot
// overflow, and |x| is smoothed as sqrt(x^2 + delta^2) with delta = 1e-9 |q|, so points
// on the axes and at the centre stay finite (at the centre, r is minus the surface radius
// along the diagonal (1, 1, 1) of S).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace dtgrasp::superquadric::internal {

struct RadialDerivatives {
  Eigen::Vector3d dr_dq;  ///< d r / d q (q in S)
  Eigen::Vector3d dr_da;  ///< d r / d (a1, a2, a3)
  double dr_de1 = 0.0;
  double dr_de2 = 0.0;
};

struct RadialValue {
  double r = 0.0;         ///< signed radial distance, positive outside
  double rho = 0.0;       ///< surface radius along q's direction
  double norm = 0.0;      ///< |q| (floored at 1e-100)
  double log_g = 0.0;     ///< log G = (e1/2) log F
  Eigen::Vector3d dlogG_dq = Eigen::Vector3d::Zero();  ///< gradient of log G (normal direction)
};

namespace detail {
// log(exp(a) + exp(b)) and the softmax weights, with one exp and one log1p.
inline double LogSumExp(double a, double b, double* wa, double* wb) {
  const double e = std::exp(-std::abs(a - b));  // in (0, 1]
  const double inv = 1.0 / (1.0 + e);
  if (a >= b) {
    *wa = inv;
    *wb = e * inv;
    return a + std::log1p(e);
  }
  *wa = e * inv;
  *wb = inv;
  return b + std::log1p(e);
}
// w log w with 0 log 0 = 0, given log w directly (never log of an underflowed weight).
inline double WLogW(double w, double log_w) { return w > 0.0 ? w * log_w : 0.0; }
}  // namespace detail

/// Signed radial distance of q (in S) to the superquadric (a, e1, e2) centred at S's
/// origin; derivatives when `d` is not null. Preconditions: a > 0, e in [0.1, 2], q finite.
inline RadialValue EvaluateRadial(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& log_a,
                                  double e1, double e2, RadialDerivatives* d = nullptr) {
  RadialValue out;
  const double n = std::max(q.norm(), 1e-100);
  const double delta = 1e-9 * n;
  const double d2 = delta * delta;
  const double qx2 = q.x() * q.x() + d2, qy2 = q.y() * q.y() + d2, qz2 = q.z() * q.z() + d2;
  // Norm of the smoothed point (|x| -> sqrt(x^2 + delta^2)): G is homogeneous in it, so
  // rho stays the surface radius even when q is (numerically) the centre.
  const double ns = std::sqrt(qx2 + qy2 + qz2);
  const double lx = 0.5 * std::log(qx2) - log_a.x();
  const double ly = 0.5 * std::log(qy2) - log_a.y();
  const double lz = 0.5 * std::log(qz2) - log_a.z();
  const double u = (2.0 / e2) * lx, v = (2.0 / e2) * ly;
  double wu, wv;
  const double A = detail::LogSumExp(u, v, &wu, &wv);
  const double b1 = (e2 / e1) * A, b2 = (2.0 / e1) * lz;
  double w1, w2;
  const double L = detail::LogSumExp(b1, b2, &w1, &w2);
  const double log_g = 0.5 * e1 * L;
  const double rho = std::exp(std::log(ns) - log_g);
  out.norm = n;
  out.log_g = log_g;
  out.rho = rho;
  out.r = n - rho;
  // d log G / d lx, d ly, d lz: softmax weights (they sum to 1: degree-1 homogeneity).
  const double gx = w1 * wu, gy = w1 * wv, gz = w2;
  out.dlogG_dq = Eigen::Vector3d(gx * q.x() / qx2, gy * q.y() / qy2, gz * q.z() / qz2);
  if (d != nullptr) {
    // r = n - ns / G:  dr/dq = q/n - (q/ns)/G + rho dlogG/dq,  dr/dθ = rho dlogG/dθ.
    const double inv_g = rho / ns;
    d->dr_dq = q / n - (q / ns) * inv_g + rho * out.dlogG_dq;
    d->dr_da = Eigen::Vector3d(-rho * gx / a.x(), -rho * gy / a.y(), -rho * gz / a.z());
    const double h1 = -(detail::WLogW(w1, b1 - L) + detail::WLogW(w2, b2 - L));
    const double h2 = -(detail::WLogW(wu, u - A) + detail::WLogW(wv, v - A));
    d->dr_de1 = rho * 0.5 * h1;
    d->dr_de2 = rho * 0.5 * w1 * h2;
  }
  return out;
}

/// As above, computing log(a) itself (for single evaluations; loops hoist it).
inline RadialValue EvaluateRadial(const Eigen::Vector3d& q, const Eigen::Vector3d& a, double e1, double e2,
                                  RadialDerivatives* d = nullptr) {
  return EvaluateRadial(q, a, a.array().log().matrix(), e1, e2, d);
}

}  // namespace dtgrasp::superquadric::internal
