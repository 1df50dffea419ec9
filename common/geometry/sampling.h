#pragma once
// Points on a mesh surface, with normals: the input of the superquadric fit and of
// candidate generation. Deterministic for a seed on every platform.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

struct SurfacePoint {
  Eigen::Vector3d p_O;     ///< point on the surface, in O, metres
  Eigen::Vector3d nhat_O;  ///< unit normal of its triangle (outward for an oriented mesh)
  std::uint32_t triangle;  ///< index of the triangle it lies on
};

/// `count` points, each triangle chosen with probability area / total area, the point
/// uniform within the triangle. Throws MeshError for a mesh of zero area.
std::vector<SurfacePoint> SampleAreaWeighted(const TriangleMesh& mesh, std::size_t count,
                                             std::uint64_t seed);

struct PoissonDiskOptions {
  double spacing = 0.005;  ///< target distance between points, metres (> 0)
  /// Area-weighted candidates drawn per spacing^2 of surface (more = closer to maximal).
  double candidates_per_cell = 20.0;
  /// Refuses (MeshError) when the request would draw more candidates than this.
  std::size_t max_candidates = 20'000'000;
};

/// Near-uniform samples: no two points closer than `spacing` (Euclidean), and
/// dart-throwing over dense candidates leaves (nearly) no surface point farther than
/// about `spacing` from a sample. Throws std::invalid_argument on a non-positive spacing,
/// MeshError on a zero-area mesh or a candidate count over the limit.
std::vector<SurfacePoint> SamplePoissonDisk(const TriangleMesh& mesh,
                                            const PoissonDiskOptions& options,
                                            std::uint64_t seed);

}  // namespace dtgrasp::geometry
