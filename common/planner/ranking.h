#pragma once
// Ranking and distinct grasps (docs/method.md §8). Many candidates end in visually
// indistinguishable grasps (neighbouring approach points, a node and its nearly equal
// parent); two simulated grasps are "the same" when their final hand poses are close in
// position and orientation and their finger configurations are close. Distinct grasps are
// found by leader clustering over the ranked list: each grasp joins the first (best)
// distinct grasp it is the same as, or becomes a new one. So a distinct grasp is the best
// of its cluster, and the result depends only on the ranked order.

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace dtgrasp::planner {

/// When two final grasps count as the same. Units: metres, degrees (as named).
struct DistinctConfig {
  /// Hand frame origins closer than this, m, [0, 1].
  double position_tolerance = 0.01;
  /// Hand orientations closer than this angle (of R_OH_a^T R_OH_b), degrees, [0, 180].
  double angle_tolerance_deg = 10.0;
  /// Every joint value closer than this (the finger configuration), degrees, [0, 360].
  double joint_tolerance_deg = 10.0;

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// A final hand configuration: what is compared.
struct GraspPose {
  Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();  ///< final hand pose, in O
  std::vector<double> joint_values;                        ///< per hand joint, rad
};

/// Angle of the rotation between two orientations, rad in [0, π].
double RotationAngle(const Eigen::Matrix3d& R_OA, const Eigen::Matrix3d& R_OB);

/// Whether a and b are within every tolerance (positions, orientations, and each joint;
/// joint vectors of different lengths are never the same).
bool SameGrasp(const GraspPose& a, const GraspPose& b, const DistinctConfig& config);

/// Leader clustering of `ranked` (best first). Returns, for each entry, the index (into
/// `ranked`) of its cluster's leader: the first earlier leader it is the SameGrasp as, or
/// itself. Leaders (entries mapping to themselves) are the distinct grasps, in ranked
/// order. Cost O(entries × leaders). Throws std::invalid_argument for a bad config.
std::vector<std::size_t> ClusterDistinct(const std::vector<GraspPose>& ranked, const DistinctConfig& config);

}  // namespace dtgrasp::planner
