#include "superquadric/superquadric.h"

#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "geometry/sampling.h"
#include "geometry/ring_stack.h"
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

namespace {

constexpr double kPi = 3.141592653589793238462643383280;

double SignedPow(double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); }

// Parameters t_0 = 0 < ... < t_n = π/2 of a quarter curve c(t) (convex, from the +x axis
// to the +y axis), spaced so that arc length weighted by 1 + sqrt(curvature x length) is
// equal between them: even spacing on flat stretches, denser where the curve bends (the
// polygon's area error goes with curvature x spacing^3). Compared with uniform t this
// avoids long thin triangles along the flat sides of boxy superquadrics, at the same or
// better volume accuracy.
std::vector<double> QuarterCurveSamples(const std::function<Eigen::Vector2d(double)>& c, int n) {
  constexpr int kFine = 4096;
  std::vector<Eigen::Vector2d> p(kFine + 1);
  for (int i = 0; i <= kFine; ++i) p[i] = c(0.5 * kPi * i / kFine);
  double length = 0.0;
  for (int i = 1; i <= kFine; ++i) length += (p[i] - p[i - 1]).norm();
  std::vector<double> cum(kFine + 1, 0.0);
  for (int i = 1; i <= kFine; ++i) {
    double kappa = 0.0;  // discrete curvature at the segment's far end
    if (i < kFine) {
      const Eigen::Vector2d a = p[i] - p[i - 1], b = p[i + 1] - p[i];
      const double l = 0.5 * (a.norm() + b.norm());
      if (l > 0.0) kappa = std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))) / l;
    }
    cum[i] = cum[i - 1] + (p[i] - p[i - 1]).norm() * (1.0 + std::sqrt(kappa * length));
  }
  std::vector<double> t(n + 1, 0.0);
  int j = 0;
  for (int k = 1; k < n; ++k) {
    const double target = cum[kFine] * k / n;
    while (j < kFine - 1 && cum[j + 1] < target) ++j;
    const double w = (target - cum[j]) / (cum[j + 1] - cum[j]);
    t[k] = 0.5 * kPi * (j + w) / kFine;
  }
  t[n] = 0.5 * kPi;
  return t;
}

}  // namespace

geometry::TriangleMesh MakeSurfaceMesh(const Eigen::Vector3d& a, double e1, double e2, int resolution) {
  Superquadric shape;
  shape.a = a;
  shape.e1 = e1;
  shape.e2 = e2;
  shape.Validate();
  if (resolution < 16 || resolution % 8 != 0) {
    throw std::invalid_argument("superquadric mesh: resolution = " + std::to_string(resolution) +
                                " must be a multiple of 8, >= 16");
  }
    const double a1 = a.x(), a2 = a.y(), a3 = a.z();
  const int Q = resolution / 4;  // samples per quarter turn of longitude and per half latitude
  const int J = resolution / 2;  // latitude steps, pole to pole
  // Latitude from the equator up, and longitude over the first quadrant, each sampled
  // along its quarter profile curve; the other quadrants are mirror images.
  const std::vector<double> eta = QuarterCurveSamples(
      [&](double t) -> Eigen::Vector2d {
        return {0.5 * (a1 + a2) * std::pow(std::cos(t), e1), a3 * std::pow(std::sin(t), e1)};
      },
      Q);
  const std::vector<double> omega = QuarterCurveSamples(
      [&](double t) -> Eigen::Vector2d { return {a1 * std::pow(std::cos(t), e2), a2 * std::pow(std::sin(t), e2)}; },
      Q);
  // (cos, sin) of latitude j (0 = south pole, J = north pole) and of longitude i of the
  // full equator ring (0..resolution-1); exact on the axes.
  const auto cs = [](const std::vector<double>& q, int i) -> Eigen::Vector2d {
    if (i == 0) return {1.0, 0.0};
    if (i == static_cast<int>(q.size()) - 1) return {0.0, 1.0};
    return {std::cos(q[i]), std::sin(q[i])};
  };
  const auto latitude = [&](int j) -> Eigen::Vector2d {
    const Eigen::Vector2d c = cs(eta, std::abs(j - J / 2));
    return {c.x(), j < J / 2 ? -c.y() : c.y()};
  };
  const auto longitude = [&](int i) -> Eigen::Vector2d {
    const int quadrant = i / Q, r = i % Q;
    switch (quadrant) {
      case 0: return cs(omega, r);
      case 1: { const Eigen::Vector2d c = cs(omega, Q - r); return {-c.x(), c.y()}; }
      case 2: { const Eigen::Vector2d c = cs(omega, r); return {-c.x(), -c.y()}; }
      default: { const Eigen::Vector2d c = cs(omega, Q - r); return {c.x(), -c.y()}; }
    }
  };
  std::vector<double> scale(J + 1, 0.0);
  for (int j = 1; j < J; ++j) scale[j] = std::pow(latitude(j).x(), e1);
  const std::vector<int> count = geometry::RingCounts(scale, resolution);
  return geometry::BuildRingStack(count, [&](int j, int k) -> Eigen::Vector3d {
           if (j == 0) return {0.0, 0.0, -a3};
           if (j == J) return {0.0, 0.0, a3};
           const Eigen::Vector2d h = latitude(j), w = longitude(k * (resolution / count[j]));
           const double ce = SignedPow(h.x(), e1);
           return {a1 * ce * SignedPow(w.x(), e2), a2 * ce * SignedPow(w.y(), e2), a3 * SignedPow(h.y(), e1)};
         }).mesh;
}

geometry::TriangleMesh MakeMesh(const Superquadric& sq, int resolution) {
  sq.Validate();
  geometry::TriangleMesh mesh = MakeSurfaceMesh(sq.a, sq.e1, sq.e2, resolution);
  geometry::Transform(mesh, Eigen::Affine3d(sq.X_OS.matrix()));
  return mesh;
}

}  // namespace dtgrasp::superquadric
