#include "environment/culling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "environment/voxelise.h"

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

Culler::Culler(std::shared_ptr<const octomap::OcTree> occupied, const Eigen::Isometry3d& X_WO,
               std::shared_ptr<const hand::HandModel> hand, double clearance)
    : occupied_(std::move(occupied)), X_WO_(X_WO), hand_(std::move(hand)), clearance_(clearance) {
  if (!occupied_) throw std::invalid_argument("Culler: no octree");
  if (!hand_) throw std::invalid_argument("Culler: no hand");
  if (!X_WO.matrix().allFinite()) throw std::invalid_argument("Culler: the object's pose X_WO is not finite");
  if (!std::isfinite(clearance) || clearance < 0.0 || clearance > 0.05) {
    throw std::invalid_argument("clearance " + std::to_string(clearance) + " m is out of range [0, 0.05]");
  }
}

std::vector<OrientedBox> Culler::Boxes(const Eigen::Isometry3d& X_OH, const std::vector<double>& joint_values) const {
  std::vector<Eigen::Isometry3d> X_HL;
  hand_->ForwardKinematics(joint_values, X_HL);
  const Eigen::Isometry3d X_WH = X_WO_ * X_OH;
  std::vector<OrientedBox> boxes;
  for (std::size_t l = 0; l < hand_->links().size(); ++l) {
    for (const hand::Shape& shape : hand_->links()[l].shapes) {
      const Eigen::Isometry3d X_WG = X_WH * X_HL[l] * shape.X_LG;
      OrientedBox b;
      b.centre = X_WG.translation();
      b.R = X_WG.linear();
      b.half = shape.BoundingHalfExtents();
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
  return !ForEachOccupiedLeaf(*occupied_, Eigen::AlignedBox3d(lo, hi), [&](const Eigen::Vector3d& c, double half) {
    return !SweptBoxMeetsCube(box, sweep, c, half);  // stop at the first that it meets
  });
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
  return Check(X_OH, hand_->MakeState(spread).joint_values, approach_O, travel);
}

std::shared_ptr<const sim::Obstacles> SimulationObstacles(const octomap::OcTree& occupied, const Eigen::Isometry3d& X_WO,
                                                          double margin, const Eigen::AlignedBox3d& region_O) {
  if (!X_WO.matrix().allFinite()) throw std::invalid_argument("SimulationObstacles: the object's pose X_WO is not finite");
  if (region_O.isEmpty() || !region_O.min().allFinite() || !region_O.max().allFinite()) {
    throw std::invalid_argument("SimulationObstacles: the region is empty or not finite");
  }
  Eigen::AlignedBox3d region_W;
  for (int k = 0; k < 8; ++k) region_W.extend(X_WO * region_O.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  std::vector<sim::Obstacles::Cube> cubes;
  ForEachOccupiedLeaf(occupied, region_W, [&](const Eigen::Vector3d& c, double half) {
    cubes.push_back({c, half});
    return true;
  });
  return std::make_shared<const sim::Obstacles>(std::move(cubes), X_WO, margin, region_W);
}

}  // namespace dtgrasp::environment
