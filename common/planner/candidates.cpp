#include "planner/candidates.h"
#include "math/errors.h"
#include "math/ranges.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace dtgrasp::planner {

namespace {

constexpr std::string_view kConfig = "CandidateConfig";  // the struct Validate() names in its errors

bool UnitAndOrthogonal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::abs(a.norm() - 1.0) <= 1e-6 && std::abs(b.norm() - 1.0) <= 1e-6 && std::abs(a.dot(b)) <= 1e-6;
}

// The approach at point p: the inward normal turned toward the aim point by `aim`
// (CandidateConfig::aim), or the normal where the aim point is not ahead of p.
Eigen::Vector3d Aimed(const Eigen::Vector3d& inward, const Eigen::Vector3d& p_O,
                      const std::optional<Eigen::Vector3d>& aim_O, double aim) {
  if (!aim_O || aim == 0.0) return inward;
  const Eigen::Vector3d to = *aim_O - p_O;
  const double distance = to.norm();
  if (!(distance > 1e-9) || to.dot(inward) <= 0.0) return inward;
  const Eigen::Vector3d a = (1.0 - aim) * inward + aim * (to / distance);
  // Ahead of the surface, so u · -n > 0 and the blend cannot vanish.
  return a.normalized();
}

}  // namespace

std::string CandidateId::ToString() const {
  return std::to_string(node) + "/" + std::to_string(point) + "/" + std::to_string(orientation);
}

std::uint64_t CandidateId::Key() const {
  return (static_cast<std::uint64_t>(node) << 40) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(point)) << 8) |
         static_cast<std::uint64_t>(orientation & 0xff);
}

void CandidateConfig::Validate() const {
  if (!math::kSpacingRange.Contains(spacing)) {
    math::ThrowOutOfRange(kConfig, "spacing", spacing, math::kSpacingRange.ToString() + " m");
  }
  if (!math::kStandoffRange.Contains(standoff)) {
    math::ThrowOutOfRange(kConfig, "standoff", standoff, math::kStandoffRange.ToString() + " m");
  }
  if (!(min_cross >= 0.0 && min_cross < 1.0)) math::ThrowOutOfRange(kConfig, "min_cross", min_cross, "[0, 1)");
  if (!(duplicate_thumb_deg >= 0.0 && duplicate_thumb_deg < 90.0)) {
    math::ThrowOutOfRange(kConfig, "duplicate_thumb_deg", duplicate_thumb_deg, "[0, 90) deg");
  }
  if (aim && !math::kAimRange.Contains(*aim)) math::ThrowOutOfRange(kConfig, "aim", *aim, math::kAimRange.ToString());
  if (spread && !std::isfinite(*spread)) math::ThrowOutOfRange(kConfig, "spread", *spread, "finite rad");
  if (!(std::isfinite(candidates_per_cell) && candidates_per_cell > 0.0)) {
    math::ThrowOutOfRange(kConfig, "candidates_per_cell", candidates_per_cell, "(0, inf)");
  }
}

Eigen::Matrix3d HandRotation(const hand::GraspSettings& settings, const Eigen::Vector3d& approach_O,
                             const Eigen::Vector3d& thumb_O) {
  if (!UnitAndOrthogonal(settings.approach_axis_H, settings.thumb_axis_H)) {
    throw std::invalid_argument("hand approach_axis_H and thumb_axis_H must be unit and orthogonal");
  }
  if (!UnitAndOrthogonal(approach_O, thumb_O)) {
    throw std::invalid_argument("approach_O and thumb_O must be unit and orthogonal");
  }
  // R_OH maps the orthonormal basis (approach, thumb, approach × thumb) given in H onto the
  // same basis given in O; both are right-handed, so R_OH is a proper rotation.
  Eigen::Matrix3d B_H, B_O;
  B_H << settings.approach_axis_H, settings.thumb_axis_H,
      settings.approach_axis_H.cross(settings.thumb_axis_H);
  B_O << approach_O, thumb_O, approach_O.cross(thumb_O);
  return B_O * B_H.transpose();
}

std::vector<Candidate> GenerateCandidates(const superquadric::Superquadric& sq, int node, int level,
                                          const hand::GraspSettings& settings,
                                          const CandidateConfig& config,
                                          const std::optional<Eigen::Vector3d>& aim_O) {
  config.Validate();
  if (aim_O && !aim_O->allFinite()) throw std::invalid_argument("GenerateCandidates: the aim point is not finite");
  superquadric::SurfaceSamplingOptions sampling;
  sampling.spacing = config.spacing;
  sampling.candidates_per_cell = config.candidates_per_cell;
  sampling.seed = config.seed;
  const std::vector<superquadric::SurfaceSample> samples = superquadric::SampleSurface(sq, sampling);
  const Eigen::Matrix3d R_OS = sq.X_OS.linear();
  const double spread = config.spread.value_or(settings.spread_preset);
  const double aim = config.aim.value_or(settings.approach_aim);
  if (!math::kAimRange.Contains(aim)) math::ThrowOutOfRange("GraspSettings", "approach_aim", aim, math::kAimRange.ToString());
  const double same_thumb_cos = std::cos(config.duplicate_thumb_deg * std::numbers::pi / 180.0);

  std::vector<Candidate> out;
  out.reserve(3 * samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d nhat_OA = samples[i].nhat_O.normalized();
    const Eigen::Vector3d approach_O = Aimed(-nhat_OA, samples[i].p_O, aim_O, aim);
    const std::size_t first = out.size();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d cross = approach_O.cross(R_OS.col(k));
      const double sine = cross.norm();
      if (!(sine >= config.min_cross) || sine == 0.0) continue;
      Candidate c;
      c.id = CandidateId{node, static_cast<int>(i), k};
      c.level = level;
      c.p_OA = samples[i].p_O;
      c.nhat_OA = nhat_OA;
      c.approach_O = approach_O;
      // Orthogonal to the approach by construction; re-orthogonalise against rounding.
      Eigen::Vector3d thumb_O = cross / sine;
      thumb_O = (thumb_O - thumb_O.dot(approach_O) * approach_O).normalized();
      bool duplicate = false;
      for (std::size_t j = first; j < out.size(); ++j) {
        duplicate = duplicate || out[j].thumb_O.dot(thumb_O) >= same_thumb_cos;
      }
      if (duplicate) continue;
      c.thumb_O = thumb_O;
      c.X_OH = Eigen::Isometry3d::Identity();
      c.X_OH.linear() = HandRotation(settings, approach_O, thumb_O);
      c.X_OH.translation() = samples[i].p_O - (config.standoff + settings.tcp_depth) * approach_O;
      c.spread = spread;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace dtgrasp::planner
