#pragma once
// Culling before simulation: a candidate whose hand, at its start pose or swept along its
// approach, meets occupied space is rejected without simulating it. Cheap by design: the
// hand's collision shapes as oriented boxes, tested exactly (separating axes) against the
// occupied leaves of the octree in their bounding box.
//
// Shapes: their bounding boxes (hand::Shape::BoundingHalfExtents), each grown by the
// clearance on every side. Voxels are the octree's occupied leaves (cubes; a pruned leaf
// is one larger cube). A hand shape that only touches a voxel (zero overlap) is not
// blocked.

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <octomap/OcTree.h>

#include "hand/hand_model.h"
#include "sim/obstacles.h"

namespace dtgrasp::environment {

enum class Blocked {
  kNone,      ///< clear: simulate it
  kStart,     ///< start_blocked: the hand at its start pose meets occupied space
  kApproach,  ///< approach_blocked: it meets occupied space on the way to the object
};

const char* ToString(Blocked b);  ///< "clear", "start_blocked", "approach_blocked"

// The swept-box test is the simulation's (sim/obstacles.h), so that culling and the
// simulation's obstacles agree on what is blocked.
using sim::OrientedBox;
using sim::SweptBoxMeetsCube;

class Culler {
 public:
  /// `occupied` in W (shared: one octree serves every thread); X_WO the object's pose;
  /// `clearance` (m, [0, 0.05]) grows every hand shape. Throws std::invalid_argument for
  /// a null octree or hand, a non-finite pose or a clearance out of range.
  Culler(std::shared_ptr<const octomap::OcTree> occupied, const Eigen::Isometry3d& X_WO,
         std::shared_ptr<const hand::HandModel> hand, double clearance = 0.0);

  /// The hand at start pose X_OH (in O) with `joint_values` (its preshape: size
  /// hand.joints()), then moved `travel` m (>= 0) along the unit direction approach_O.
  /// Thread-safe (const, read only).
  Blocked Check(const Eigen::Isometry3d& X_OH, const std::vector<double>& joint_values,
                const Eigen::Vector3d& approach_O, double travel) const;

  /// Check in the hand's preshape: fingers open (their lower bounds), the spread at
  /// `spread` (rad; throws std::invalid_argument outside the spread range).
  Blocked CheckPreshape(const Eigen::Isometry3d& X_OH, double spread, const Eigen::Vector3d& approach_O,
                        double travel) const;

  /// The hand's grown shapes as boxes in W at X_OH (for tests and the scene export).
  std::vector<OrientedBox> Boxes(const Eigen::Isometry3d& X_OH, const std::vector<double>& joint_values) const;

  const octomap::OcTree& occupied() const { return *occupied_; }
  const Eigen::Isometry3d& X_WO() const { return X_WO_; }

 private:
  bool Meets(const OrientedBox& box, const Eigen::Vector3d& sweep) const;

  std::shared_ptr<const octomap::OcTree> occupied_;
  Eigen::Isometry3d X_WO_;
  std::shared_ptr<const hand::HandModel> hand_;
  double clearance_;
};

/// The simulation's obstacles (sim::EvalRequest::obstacles): the occupied leaves of
/// `occupied` (in W) that meet the box region_O around the object (in O, at pose X_WO),
/// as cubes, the hand grown by `margin` (m, [0, 0.05]; the culler's clearance). Their
/// region is region_O's bounds in W. Throws std::invalid_argument for a non-finite pose,
/// a margin out of range or an empty region.
std::shared_ptr<const sim::Obstacles> SimulationObstacles(const octomap::OcTree& occupied, const Eigen::Isometry3d& X_WO,
                                                          double margin, const Eigen::AlignedBox3d& region_O);

}  // namespace dtgrasp::environment
