#pragma once
// A pose typed on the command line (evaluate --pose, make-scene --add, plan --object-pose).

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace dtgrasp::cli {

/// 7 numbers x,y,z,qw,qx,qy,qz (a unit quaternion, to 1e-3) or 12 numbers x,y,z and a
/// rotation matrix row-major (exact, as grasps.json's R_OH_start: a quaternion rounds);
/// metres. Throws std::invalid_argument naming `option` for another count, a non-finite
/// number, a quaternion that is not unit or a matrix that is not a rotation.
Eigen::Isometry3d PoseFromList(const std::vector<double>& v, const std::string& option);

}  // namespace dtgrasp::cli
