#include "environment/culling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dtgrasp::environment {

const char* ToString(Blocked b) {
  switch (b) {
    case Blocked::kNone:
      return "clear";
    case Blocked::kStart:
      return "start_blocked";
    case Blocked::kApproach:
      return "approach_blocked";
  }
  return "?";
}

bool SweptBoxMeetsCube(const OrientedBox& box, const Eigen::Vector3d& sweep, const Eigen::Vector3d& cube,
                       double half_side) {
  // Candidate separating axes of two convex polyhedra: the face normals of each and the
  // cross products of their edge directions. The swept box's edges: the box's three
  // axes and the sweep; its faces: the box's and cross(sweep, axis). The cube's: x, y, z.
  Eigen::Vector3d axes[3 + 3 + 4 * 3 + 3];
  int n = 0;
  const Eigen::Vector3d e[4] = {box.R.col(0), box.R.col(1), box.R.col(2), sweep};
  for (int i = 0; i < 3; ++i) axes[n++] = Eigen::Vector3d::Unit(i);
  for (int i = 0; i < 3; ++i) axes[n++] = e[i];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) axes[n++] = e[i].cross(Eigen::Vector3d::Unit(j));
  }
  for (int i = 0; i < 3; ++i) axes[n++] = sweep.cross(e[i]);
  const Eigen::Vector3d d = cube - box.centre;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& a = axes[k];
    const double norm = a.norm();
    if (norm < 1e-12) continue;  // parallel edges: no axis
    // The box's projection radius, its swept interval [min(0, s), max(0, s)] around the
    // centre, the cube's radius; all on the unnormalised axis (same scale).
    const double r_box = box.half.x() * std::abs(e[0].dot(a)) + box.half.y() * std::abs(e[1].dot(a)) +
                         box.half.z() * std::abs(e[2].dot(a));
    const double r_cube = half_side * (std::abs(a.x()) + std::abs(a.y()) + std::abs(a.z()));
    const double s = sweep.dot(a), c = d.dot(a);
    const double lo = std::min(0.0, s) - r_box, hi = std::max(0.0, s) + r_box;
    // Separated (or only touching) on this axis.
    if (c - r_cube >= hi || c + r_cube <= lo) return false;
  }
  return true;
}

Culler::Culler(std::shared_ptr<const octomap::OcTree> occupied, const Eigen::Isometry3d& X_WO,
               const hand::HandModel& hand, double clearance)
    : occupied_(std::move(occupied)), X_WO_(X_WO), hand_(hand), clearance_(clearance) {
  if (!occupied_) throw std::invalid_argument("Culler: no octree");
  if (!X_WO.matrix().allFinite()) throw std::invalid_argument("Culler: the object's pose X_WO is not finite");
  if (!std::isfinite(clearance) || clearance < 0.0 || clearance > 0.05) {
    throw std::invalid_argument("clearance " + std::to_string(clearance) + " m is out of range [0, 0.05]");
  }
}

std::vector<OrientedBox> Culler::Boxes(const Eigen::Isometry3d& X_OH, const std::vector<double>& joint_values) const {
  std::vector<Eigen::Isometry3d> X_HL;
  hand_.ForwardKinematics(joint_values, X_HL);
  const Eigen::Isometry3d X_WH = X_WO_ * X_OH;
  std::vector<OrientedBox> boxes;
  for (std::size_t l = 0; l < hand_.links().size(); ++l) {
    for (const hand::Shape& shape : hand_.links()[l].shapes) {
      const Eigen::Isometry3d X_WG = X_WH * X_HL[l] * shape.X_LG;
      OrientedBox b;
      b.centre = X_WG.translation();
      b.R = X_WG.linear();
      switch (shape.type) {
        case hand::ShapeType::kBox:
          b.half = 0.5 * shape.size;
          break;
        case hand::ShapeType::kCylinder:
          b.half = Eigen::Vector3d(shape.radius, shape.radius, 0.5 * shape.length);
          break;
        case hand::ShapeType::kSphere:
          b.half = Eigen::Vector3d::Constant(shape.radius);
          break;
      }
      b.half.array() += clearance_;
      boxes.push_back(b);
    }
  }
  return boxes;
}

bool Culler::Meets(const OrientedBox& box, const Eigen::Vector3d& sweep) const {
  // The swept box's bounds in W: the leaves to test.
  const Eigen::Vector3d reach = box.R.cwiseAbs() * box.half;
  const Eigen::Vector3d lo = (box.centre - reach).cwiseMin(box.centre + sweep - reach);
  const Eigen::Vector3d hi = (box.centre + reach).cwiseMax(box.centre + sweep + reach);
  const auto point = [](const Eigen::Vector3d& p) {
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  const octomap::OcTree& tree = *occupied_;
  for (auto it = tree.begin_leafs_bbx(point(lo), point(hi)), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    if (SweptBoxMeetsCube(box, sweep, c, 0.5 * it.getSize())) return true;
  }
  return false;
}

Blocked Culler::Check(const Eigen::Isometry3d& X_OH, const std::vector<double>& joint_values,
                      const Eigen::Vector3d& approach_O, double travel) const {
  const std::vector<OrientedBox> boxes = Boxes(X_OH, joint_values);
  for (const OrientedBox& b : boxes) {
    if (Meets(b, Eigen::Vector3d::Zero())) return Blocked::kStart;
  }
  if (travel > 0.0) {
    const Eigen::Vector3d sweep = X_WO_.linear() * approach_O.normalized() * travel;
    for (const OrientedBox& b : boxes) {
      if (Meets(b, sweep)) return Blocked::kApproach;
    }
  }
  return Blocked::kNone;
}

Blocked Culler::CheckPreshape(const Eigen::Isometry3d& X_OH, double spread, const Eigen::Vector3d& approach_O,
                              double travel) const {
  return Check(X_OH, hand_.MakeState(spread).joint_values, approach_O, travel);
}

}  // namespace dtgrasp::environment
