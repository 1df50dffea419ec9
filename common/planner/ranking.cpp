#include "planner/ranking.h"
#include "math/errors.h"
#include "math/ranges.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dtgrasp::planner {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr std::string_view kConfig = "DistinctConfig";  // the struct Validate() names in its errors

}  // namespace

void DistinctConfig::Validate() const {
  if (!math::kPositionToleranceRange.Contains(position_tolerance)) {
    math::ThrowOutOfRange(kConfig, "position_tolerance", position_tolerance,
                          math::kPositionToleranceRange.ToString() + " m");
  }
  if (!math::kAngleToleranceDegRange.Contains(angle_tolerance_deg)) {
    math::ThrowOutOfRange(kConfig, "angle_tolerance_deg", angle_tolerance_deg,
                          math::kAngleToleranceDegRange.ToString() + " deg");
  }
  if (!math::kJointToleranceDegRange.Contains(joint_tolerance_deg)) {
    math::ThrowOutOfRange(kConfig, "joint_tolerance_deg", joint_tolerance_deg,
                          math::kJointToleranceDegRange.ToString() + " deg");
  }
}

double RotationAngle(const Eigen::Matrix3d& R_OA, const Eigen::Matrix3d& R_OB) {
  // 2 atan2(|v|, |w|) of the relative quaternion: accurate near 0 and near π, unlike acos.
  const Eigen::Quaterniond q(R_OA.transpose() * R_OB);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

bool SameGrasp(const GraspPose& a, const GraspPose& b, const DistinctConfig& config) {
  if ((a.X_OH.translation() - b.X_OH.translation()).norm() > config.position_tolerance) return false;
  if (a.joint_values.size() != b.joint_values.size()) return false;
  const double joint_tolerance = config.joint_tolerance_deg * kDeg;
  for (std::size_t j = 0; j < a.joint_values.size(); ++j) {
    if (std::abs(a.joint_values[j] - b.joint_values[j]) > joint_tolerance) return false;
  }
  return RotationAngle(a.X_OH.linear(), b.X_OH.linear()) <= config.angle_tolerance_deg * kDeg;
}

std::vector<std::size_t> ClusterDistinct(const std::vector<GraspPose>& ranked, const DistinctConfig& config) {
  config.Validate();
  std::vector<std::size_t> leader_of(ranked.size());
  std::vector<std::size_t> leaders;
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    const auto it = std::find_if(leaders.begin(), leaders.end(),
                                 [&](std::size_t l) { return SameGrasp(ranked[l], ranked[i], config); });
    if (it != leaders.end()) {
      leader_of[i] = *it;
    } else {
      leader_of[i] = i;
      leaders.push_back(i);
    }
  }
  return leader_of;
}

}  // namespace dtgrasp::planner
