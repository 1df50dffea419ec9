#include "pose_option.h"

#include <cmath>
#include <stdexcept>

namespace dtgrasp::cli {

Eigen::Isometry3d PoseFromList(const std::vector<double>& v, const std::string& option) {
  if (v.size() != 7 && v.size() != 12) {
    throw std::invalid_argument(option + " needs 7 numbers x,y,z,qw,qx,qy,qz or 12 numbers x,y,z,r00,r01,...,r22 "
                                "(metres; unit quaternion or rotation matrix row-major), got " +
                                std::to_string(v.size()));
  }
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument(option + " has a non-finite number");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 12) {
    Eigen::Matrix3d R;
    R << v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11];
    if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0) {
      throw std::invalid_argument(option + " rotation matrix is not a rotation (R^T R != I or det < 0)");
    }
    X.linear() = R;
    return X;
  }
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    throw std::invalid_argument(option + " quaternion (qw,qx,qy,qz) has norm " + std::to_string(q.norm()) +
                                ", not 1");
  }
  q.normalize();
  X.linear() = q.toRotationMatrix();
  return X;
}

}  // namespace dtgrasp::cli
