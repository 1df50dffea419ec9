#pragma once
// Private to dtgrasp_sim: closest points between a triangle of the mesh and a hand
// shape, for GraspIt!'s contacts (evaluate.cpp). Ericson, Real-Time Collision
// Detection, 5.1.5 (point–triangle) and 5.1.9 (segment–segment).

#include <algorithm>
#include <limits>

#include <Eigen/Core>

namespace dtgrasp::sim::internal {

/// Closest point to p on triangle abc.
inline Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Closest points c1 on segment p1q1 and c2 on segment p2q2; returns |c1 - c2|^2.
inline double ClosestOnSegments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                                const Eigen::Vector3d& q2, Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kDegenerate = 1e-30;  // m^2: a segment this short is a point
  double s = 0.0, t = 0.0;
  if (a <= kDegenerate && e <= kDegenerate) {
    // both points
  } else if (a <= kDegenerate) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kDegenerate) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;  // parallel: any s
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + s * d1;
  c2 = p2 + t * d2;
  return (c1 - c2).squaredNorm();
}

/// Closest points p on triangle abc and q on the box |x_i| <= half_i, both in the box's
/// frame, for a triangle that does not cut the box. Between disjoint convex polytopes the
/// distance is attained at a vertex of one against the other or at an edge of each, so
/// this tries the triangle's 3 vertices, the box's 8 and the 3 x 12 edge pairs; of equal
/// distances the first found wins (a face lying parallel to a face: one of its vertices).
inline void ClosestTriangleBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                               const Eigen::Vector3d& half, Eigen::Vector3d& p, Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  p = a;
  q = a.cwiseMax(-half).cwiseMin(half);
  const auto consider = [&](const Eigen::Vector3d& on_triangle, const Eigen::Vector3d& on_box) {
    const double d = (on_triangle - on_box).squaredNorm();
    if (d < best) {
      best = d;
      p = on_triangle;
      q = on_box;
    }
  };
  const Eigen::Vector3d* const tri[3] = {&a, &b, &c};
  for (const Eigen::Vector3d* v : tri) consider(*v, v->cwiseMax(-half).cwiseMin(half));
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? half.x() : -half.x(), (k & 2) ? half.y() : -half.y(),
                                 (k & 4) ? half.z() : -half.z());
    consider(ClosestOnTriangle(corner, a, b, c), corner);
  }
  Eigen::Vector3d c1, c2;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d e0, e1;
      e0[axis] = -half[axis];
      e1[axis] = half[axis];
      e0[u] = e1[u] = (k & 1) ? half[u] : -half[u];
      e0[v] = e1[v] = (k & 2) ? half[v] : -half[v];
      for (int i = 0; i < 3; ++i) {
        ClosestOnSegments(*tri[i], *tri[(i + 1) % 3], e0, e1, c1, c2);
        consider(c1, c2);
      }
    }
  }
}

}  // namespace dtgrasp::sim::internal
