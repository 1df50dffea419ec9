#include "geometry/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "geometry/point_grid.h"
#include "math/rng.h"

namespace dtgrasp::geometry {

namespace {

// Cumulative triangle areas, for choosing a triangle with probability area / total.
std::vector<double> CumulativeAreas(const TriangleMesh& mesh) {
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    total += mesh.TriangleArea(t);
    cumulative[t] = total;
  }
  if (!(total > 0.0)) throw MeshError("surface sampling: the mesh has no surface area");
  return cumulative;
}

SurfacePoint SampleOne(const TriangleMesh& mesh, const std::vector<double>& cumulative, math::Rng& rng) {
  const double target = rng.Uniform() * cumulative.back();
  auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
  if (it == cumulative.end()) --it;
  const auto t = static_cast<std::uint32_t>(it - cumulative.begin());
  const Triangle& tri = mesh.triangles[t];
  // Uniform in the triangle: sqrt warp of the first barycentric coordinate.
  const double r1 = std::sqrt(rng.Uniform());
  const double r2 = rng.Uniform();
  const Eigen::Vector3d& a = mesh.vertices[tri[0]];
  const Eigen::Vector3d& b = mesh.vertices[tri[1]];
  const Eigen::Vector3d& c = mesh.vertices[tri[2]];
  SurfacePoint sp;
  sp.p_O = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
  sp.nhat_O = mesh.AreaNormal(t).normalized();
  sp.triangle = t;
  return sp;
}

}  // namespace

std::vector<SurfacePoint> SampleAreaWeighted(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  const std::vector<double> cumulative = CumulativeAreas(mesh);
  math::Rng rng(seed);
  std::vector<SurfacePoint> points;
  points.reserve(count);
  for (std::size_t i = 0; i < count; ++i) points.push_back(SampleOne(mesh, cumulative, rng));
  return points;
}

std::vector<SurfacePoint> SamplePoissonDisk(const TriangleMesh& mesh, const PoissonDiskOptions& options,
                                            std::uint64_t seed) {
  if (!(options.spacing > 0.0) || !std::isfinite(options.spacing)) {
    throw std::invalid_argument("Poisson-disk spacing must be a positive number of metres, got " +
                                std::to_string(options.spacing));
  }
  if (!(options.candidates_per_cell > 0.0)) {
    throw std::invalid_argument("Poisson-disk candidates_per_cell must be positive");
  }
  const std::vector<double> cumulative = CumulativeAreas(mesh);
  const double wanted = options.candidates_per_cell * cumulative.back() / (options.spacing * options.spacing);
  if (wanted > static_cast<double>(options.max_candidates)) {
    std::ostringstream msg;
    msg << "Poisson-disk sampling at spacing " << options.spacing << " m would need " << wanted
        << " candidates (limit " << options.max_candidates << "): use a larger spacing";
    throw MeshError(msg.str());
  }
  const auto candidates = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(wanted)));

  // Dart throwing over area-weighted candidates; the grid answers "is an accepted point
  // closer than spacing" from the cells around the candidate.
  const double h2 = options.spacing * options.spacing;
  internal::PointGrid grid(options.spacing);
  std::vector<SurfacePoint> accepted;
  math::Rng rng(seed);
  for (std::size_t i = 0; i < candidates; ++i) {
    SurfacePoint sp = SampleOne(mesh, cumulative, rng);
    const bool taken =
        grid.AnyNear(sp.p_O, [&](std::uint32_t j) { return (accepted[j].p_O - sp.p_O).squaredNorm() < h2; });
    if (taken) continue;
    grid.Insert(static_cast<std::uint32_t>(accepted.size()), sp.p_O);
    accepted.push_back(sp);
  }
  return accepted;
}

}  // namespace dtgrasp::geometry
