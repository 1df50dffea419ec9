#pragma once
// Consistent outward winding: what the simulation needs so that every contact normal
// (the triangle's) points out of the object.

#include <cstddef>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

/// A surface counts as wound inside out when its signed volume about its own area
/// centroid is below minus this fraction of its bounding box's volume (a flat or very
/// open surface encloses too little to say).
inline constexpr double kInsideOutVolumeFraction = 0.05;

/// Makes the winding of each connected component consistent (a triangle whose shared
/// manifold edge runs the same way as its neighbour's is flipped, breadth first from the
/// component's first triangle), then flips a component whose signed volume about its
/// centroid is below -kInsideOutVolumeFraction of its bounding box (inside out; a flat or
/// very open component keeps its winding). Non-manifold edges do not propagate. Deterministic.
/// Returns the number of triangles flipped.
std::size_t OrientOutward(TriangleMesh& mesh);

}  // namespace dtgrasp::geometry
