#pragma once
// Private to dtgrasp_sim: exact separating-axis overlap tests for boxes and triangles.
// ODE's box-box collider clips faces to make contacts and can report none for two boxes
// that overlap deeply (seen with a fingertip inside the palm box), so yes/no questions
// between boxes are answered here.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dtgrasp::sim::internal {

/// An oriented box: X_OB places the box frame (centre, axes), half = half edge lengths.
struct Obb {
  Eigen::Isometry3d X_OB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// Whether two boxes overlap (touching counts), by the 15 separating axes (Gottschalk;
/// Ericson, Real-Time Collision Detection 4.4.1).
inline bool ObbsOverlap(const Obb& a, const Obb& b) {
  const Eigen::Matrix3d Ra = a.X_OB.rotation(), Rb = b.X_OB.rotation();
  const Eigen::Matrix3d R = Ra.transpose() * Rb;  // b's axes in a's frame
  const Eigen::Vector3d t = Ra.transpose() * (b.X_OB.translation() - a.X_OB.translation());
  // Parallel edges make the cross axes degenerate; the epsilon keeps them conservative.
  const Eigen::Matrix3d AbsR = R.cwiseAbs().array() + 1e-12;
  const Eigen::Vector3d& ea = a.half;
  const Eigen::Vector3d& eb = b.half;
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > ea[i] + eb.dot(AbsR.row(i))) return false;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > ea.dot(AbsR.col(j)) + eb[j]) return false;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ea[i1] * AbsR(i2, j) + ea[i2] * AbsR(i1, j);
      const double rb = eb[j1] * AbsR(i, j2) + eb[j2] * AbsR(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return false;
    }
  }
  return true;
}

/// Whether a box and the triangle p0 p1 p2 (in O) overlap (touching counts), by the 13
/// separating axes (Akenine-Möller's box-triangle test, in the box's frame).
inline bool ObbTriangleOverlap(const Obb& box, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               const Eigen::Vector3d& p2) {
  const Eigen::Isometry3d X_BO = box.X_OB.inverse();
  const Eigen::Vector3d v[3] = {X_BO * p0, X_BO * p1, X_BO * p2};
  const Eigen::Vector3d& h = box.half;
  for (int i = 0; i < 3; ++i) {
    const double lo = std::min({v[0][i], v[1][i], v[2][i]}), hi = std::max({v[0][i], v[1][i], v[2][i]});
    if (lo > h[i] || hi < -h[i]) return false;
  }
  const Eigen::Vector3d e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  const auto separated = [&](const Eigen::Vector3d& axis) {
    const double p_a = axis.dot(v[0]), p_b = axis.dot(v[1]), p_c = axis.dot(v[2]);
    const double r = h.dot(axis.cwiseAbs());
    return std::min({p_a, p_b, p_c}) > r || std::max({p_a, p_b, p_c}) < -r;
  };
  if (separated(e[0].cross(e[1]))) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (separated(Eigen::Vector3d::Unit(i).cross(e[j]))) return false;
  return true;
}

}  // namespace dtgrasp::sim::internal
