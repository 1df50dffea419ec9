#pragma once
// Seeded generators of contact sets and wrench sets for the quality tests: contacts on
// spheres, ellipsoids, boxes and cylinders (inward normals, centre at the origin),
// deliberately non-force-closure and rank-deficient sets, and raw wrench sets with
// exact degeneracies (hypercube, cross-polytope, lattice points).

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "math/rng.h"
#include "quality/quality.h"

namespace dtgrasp::quality {
// gtest prints statuses by name.
inline void PrintTo(QualityStatus status, std::ostream* os) { *os << ToString(status); }
}  // namespace dtgrasp::quality

namespace dtgrasp::quality::testing {

struct GraspSet {
  std::string kind;
  std::vector<Contact> contacts;
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();
  double max_radius = 1.0;
  double mu = 1.0;

  QualityRequest Request(Method method) const {
    QualityRequest r;
    r.mu = mu;
    r.p_OCm = p_OCm;
    r.max_radius = max_radius;
    r.method = method;
    return r;
  }
};

inline Eigen::Vector3d RandomUnit(math::Rng& rng) {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  } while (v.norm() < 1e-9);
  return v.normalized();
}

inline GraspSet Sphere(math::Rng& rng, int count, double radius = 0.05) {
  GraspSet g{"sphere", {}, Eigen::Vector3d::Zero(), radius};
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d u = RandomUnit(rng);
    g.contacts.push_back({radius * u, -u});
  }
  return g;
}

inline GraspSet Ellipsoid(math::Rng& rng, int count) {
  const Eigen::Vector3d axes(rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.08));
  GraspSet g{"ellipsoid", {}, Eigen::Vector3d::Zero(), axes.maxCoeff()};
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d u = RandomUnit(rng);
    const Eigen::Vector3d p = axes.cwiseProduct(u);
    const Eigen::Vector3d outward = p.cwiseQuotient(axes.cwiseProduct(axes)).normalized();
    g.contacts.push_back({p, -outward});
  }
  return g;
}

inline GraspSet Box(math::Rng& rng, int count) {
  const Eigen::Vector3d half(rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06));
  GraspSet g{"box", {}, Eigen::Vector3d::Zero(), half.norm()};
  for (int i = 0; i < count; ++i) {
    const int face = static_cast<int>(rng.Below(6));
    const int axis = face / 2;
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    Eigen::Vector3d p(rng.Uniform(-1, 1) * half.x(), rng.Uniform(-1, 1) * half.y(), rng.Uniform(-1, 1) * half.z());
    p[axis] = sign * half[axis];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[axis] = -sign;
    g.contacts.push_back({p, n});
  }
  return g;
}

/// A Barrett-like power grasp on a cylinder (radius 3.5 cm, axis z): palm contacts on
/// one side, finger contacts spread over the opposite half.
inline GraspSet Cylinder(math::Rng& rng, int count) {
  const double radius = 0.035;
  const double half_height = 0.06;
  GraspSet g{"cylinder", {}, Eigen::Vector3d::Zero(), std::hypot(radius, half_height)};
  for (int i = 0; i < count; ++i) {
    const double pi = 3.14159265358979323846;
    const double angle = i == 0 ? rng.Uniform(-0.2, 0.2) : rng.Uniform(0.55 * pi, 1.45 * pi);
    const Eigen::Vector3d radial(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d p = radius * radial + Eigen::Vector3d(0, 0, rng.Uniform(-0.6, 0.6) * half_height);
    g.contacts.push_back({p, -radial});
  }
  return g;
}

/// Contacts in a 30° cap around +z with μ ≤ 0.5: every force has f_z < 0, so the grasp
/// is never force closure.
inline GraspSet Cap(math::Rng& rng, int count) {
  GraspSet g{"cap", {}, Eigen::Vector3d::Zero(), 0.05};
  g.mu = rng.Uniform(0.05, 0.5);
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d u;
    do {
      u = RandomUnit(rng);
    } while (u.z() < std::cos(3.14159265358979323846 / 6));
    g.contacts.push_back({0.05 * u, -u});
  }
  return g;
}

/// Points on a line: the wrenches lie in a 5-D subspace (no torque about that line).
inline GraspSet Collinear(math::Rng& rng, int count) {
  GraspSet g{"collinear", {}, Eigen::Vector3d::Zero(), 0.05};
  const Eigen::Vector3d axis = RandomUnit(rng);
  for (int i = 0; i < count; ++i) {
    g.contacts.push_back({rng.Uniform(-0.05, 0.05) * axis, RandomUnit(rng)});
  }
  return g;
}

/// The N vertices of a random selection: random wrench points (Gaussian, shifted so
/// that the origin may or may not be inside).
inline WrenchMatrix GaussianWrenches(math::Rng& rng, int n, double shift) {
  WrenchMatrix w(6, n);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 6; ++r) w(r, i) = rng.Normal();
  }
  Eigen::Matrix<double, 6, 1> offset;
  for (int r = 0; r < 6; ++r) offset[r] = rng.Normal();
  w.colwise() += shift * offset.normalized();
  return w;
}

/// The 64 vertices of [-1, 1]^6 (ε = 1, volume 64): every facet is a 5-cube with 32
/// vertices, a worst case of ties and coplanarity.
inline WrenchMatrix Hypercube() {
  WrenchMatrix w(6, 64);
  for (int i = 0; i < 64; ++i) {
    for (int r = 0; r < 6; ++r) w(r, i) = (i >> r) & 1 ? 1.0 : -1.0;
  }
  return w;
}

/// ±e_i (ε = 1/√6, volume 2^6/6! = 4/45).
inline WrenchMatrix CrossPolytope() {
  WrenchMatrix w = WrenchMatrix::Zero(6, 12);
  for (int r = 0; r < 6; ++r) {
    w(r, 2 * r) = 1.0;
    w(r, 2 * r + 1) = -1.0;
  }
  return w;
}

/// Random points of the lattice {-1, 0, 1}^6 (duplicates allowed): many exactly
/// coplanar and cospherical points.
inline WrenchMatrix LatticeWrenches(math::Rng& rng, int n) {
  WrenchMatrix w(6, n);
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 6; ++r) w(r, i) = static_cast<double>(rng.Below(3)) - 1.0;
  }
  return w;
}

}  // namespace dtgrasp::quality::testing
