#include <cmath>

#include "messages/internal.h"

namespace dtgrasp::messages::internal {

void Encode(const Eigen::Isometry3d& X_AB, dtgrasp_msg_Pose* out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out->rotation[3 * i + j] = X_AB.linear()(i, j);
    out->translation[i] = X_AB.translation()[i];
  }
}

Eigen::Isometry3d Decode(const dtgrasp_msg_Pose& pose, const std::string& field) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      X.linear()(i, j) = Finite(pose.rotation[3 * i + j], At(field + ".rotation", 3 * i + j));
    }
    X.translation()[i] = Finite(pose.translation[i], At(field + ".translation", i));
  }
  const Eigen::Matrix3d R = X.linear();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > 1e-6 || R.determinant() < 0.0) {
    Bad(field + ".rotation: |R^T R - I|", error, "is not a proper rotation (<= 1e-6, det +1)");
  }
  return X;
}

}  // namespace dtgrasp::messages::internal
