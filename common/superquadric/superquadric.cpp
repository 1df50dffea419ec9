#include "superquadric/superquadric.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geometry/sampling.h"
#include "objects/procedural.h"
#include "superquadric/radial_distance.h"

namespace dtgrasp::superquadric {

namespace {

[[noreturn]] void ThrowBad(const std::string& field, double value, const std::string& expected) {
  std::ostringstream msg;
  msg << "superquadric: " << field << " = " << value << " (expected " << expected << ")";
  throw std::invalid_argument(msg.str());
}

double LogBeta(double x, double y) { return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y); }

SurfaceSample ProjectSample(const Superquadric& sq, const Eigen::Vector3d& p_O) {
  SurfaceSample s;
  s.p_O = sq.RadialProjection(p_O);
  s.nhat_O = sq.Normal(s.p_O);
  return s;
}

// Sharp shapes need a finer mesh for the candidates to follow the rounded edges.
int SamplingResolution(const Superquadric& sq) { return std::min(sq.e1, sq.e2) < 0.3 ? 192 : 96; }

}  // namespace

void Superquadric::Validate() const {
  const char* names[3] = {"a1", "a2", "a3"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(a[i]) || !(a[i] > 0.0)) ThrowBad(names[i], a[i], "a finite size > 0 m");
  }
  if (!(e1 >= kMinExponent && e1 <= kMaxExponent)) ThrowBad("e1", e1, "in [0.1, 2]");
  if (!(e2 >= kMinExponent && e2 <= kMaxExponent)) ThrowBad("e2", e2, "in [0.1, 2]");
  if (!X_OS.matrix().allFinite()) throw std::invalid_argument("superquadric: X_OS has non-finite entries");
  const Eigen::Matrix3d R = X_OS.linear();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-6 || R.determinant() < 0.0) {
    ThrowBad("X_OS rotation error |R^T R - I|", orthogonality, "a proper rotation (<= 1e-6, det +1)");
  }
}

double Superquadric::InsideOutside(const Eigen::Vector3d& p_O) const {
  const Eigen::Vector3d q = X_OS.inverse(Eigen::Isometry) * p_O;
  const internal::RadialValue v = internal::EvaluateRadial(q, a, e1, e2);
  return std::exp((2.0 / e1) * v.log_g);  // F = G^(2/e1)
}

double Superquadric::SignedRadialDistance(const Eigen::Vector3d& p_O) const {
  return internal::EvaluateRadial(X_OS.inverse(Eigen::Isometry) * p_O, a, e1, e2).r;
}

double Superquadric::RadialDistance(const Eigen::Vector3d& p_O) const { return std::abs(SignedRadialDistance(p_O)); }

Eigen::Vector3d Superquadric::RadialProjection(const Eigen::Vector3d& p_O) const {
  Eigen::Vector3d q = X_OS.inverse(Eigen::Isometry) * p_O;
  if (!(q.norm() > 1e-12 * MaxSemiAxis())) q = Eigen::Vector3d::UnitX();
  const internal::RadialValue v = internal::EvaluateRadial(q, a, e1, e2);
  return X_OS * (q * std::exp(-v.log_g));  // q / G
}

Eigen::Vector3d Superquadric::Normal(const Eigen::Vector3d& p_O) const {
  const Eigen::Vector3d q = X_OS.inverse(Eigen::Isometry) * p_O;
  const internal::RadialValue v = internal::EvaluateRadial(q, a, e1, e2);
  const double g = v.dlogG_dq.norm();
  Eigen::Vector3d n_S;
  if (std::isfinite(g) && g > 1e-300) {
    n_S = v.dlogG_dq / g;
  } else if (q.norm() > 0.0) {
    n_S = q.normalized();
  } else {
    n_S = Eigen::Vector3d::UnitX();
  }
  return X_OS.linear() * n_S;
}

double Superquadric::Volume() const {
  return 2.0 * a.prod() * e1 * e2 * std::exp(LogBeta(0.5 * e1 + 1.0, e1) + LogBeta(0.5 * e2, 0.5 * e2));
}

std::vector<SurfaceSample> SampleSurface(const Superquadric& sq, const SurfaceSamplingOptions& options) {
  sq.Validate();
  if (!std::isfinite(options.spacing) || !(options.spacing > 0.0)) {
    ThrowBad("sampling spacing", options.spacing, "a finite distance > 0 m");
  }
  if (!std::isfinite(options.candidates_per_cell) || !(options.candidates_per_cell > 0.0)) {
    ThrowBad("sampling candidates_per_cell", options.candidates_per_cell, "> 0");
  }
  const geometry::TriangleMesh mesh = MakeMesh(sq, SamplingResolution(sq));
  geometry::PoissonDiskOptions poisson;
  poisson.spacing = options.spacing;
  poisson.candidates_per_cell = options.candidates_per_cell;
  const std::vector<geometry::SurfacePoint> points = geometry::SamplePoissonDisk(mesh, poisson, options.seed);
  std::vector<SurfaceSample> samples;
  samples.reserve(points.size());
  for (const geometry::SurfacePoint& p : points) samples.push_back(ProjectSample(sq, p.p_O));
  return samples;
}

std::vector<SurfaceSample> SampleSurfaceRandom(const Superquadric& sq, std::size_t count, std::uint64_t seed) {
  sq.Validate();
  const geometry::TriangleMesh mesh = MakeMesh(sq, SamplingResolution(sq));
  const std::vector<geometry::SurfacePoint> points = geometry::SampleAreaWeighted(mesh, count, seed);
  std::vector<SurfaceSample> samples;
  samples.reserve(points.size());
  for (const geometry::SurfacePoint& p : points) samples.push_back(ProjectSample(sq, p.p_O));
  return samples;
}

geometry::TriangleMesh MakeMesh(const Superquadric& sq, int resolution) {
  sq.Validate();
  geometry::TriangleMesh mesh = objects::MakeSuperquadric(sq.a.x(), sq.a.y(), sq.a.z(), sq.e1, sq.e2, resolution);
  geometry::Transform(mesh, Eigen::Affine3d(sq.X_OS.matrix()));
  return mesh;
}

}  // namespace dtgrasp::superquadric
