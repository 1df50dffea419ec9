#pragma once
// Consistent outward winding: what the simulation needs so that every triangle's normal,
// against which it checks each contact's normal, points out of the object's material.

#include <cstddef>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

/// An OPEN surface counts as wound inside out when its signed volume about its own area
/// centroid is below minus this fraction of its bounding box's volume (a flat or very
/// open surface encloses too little to say). Closed surfaces are decided by the sign of
/// their volume alone (see OrientOutward).
inline constexpr double kInsideOutVolumeFraction = 0.05;

/// A closed surface whose |volume| is at most this fraction of area x bounding-box
/// diagonal encloses nothing (e.g. a double-sided sheet): its winding is kept.
inline constexpr double kFlatVolumeFraction = 1e-9;

/// Makes the winding of each connected component consistent (a triangle whose shared
/// manifold edge runs the same way as its neighbour's is flipped, breadth first from the
/// component's first triangle; non-manifold edges do not propagate), then orients each
/// component:
///  - closed (every edge shared by exactly two consistently wound triangles of it) with a
///    volume: by the sign of its volume and its nesting. Its depth is the number of other
///    closed components that wholly enclose it (a larger bounding box and volume, and
///    every vertex inside by ray parity); at even depth it faces outward (positive
///    volume), at odd depth inward (negative volume: a cavity, whose normals point into
///    the cavity, i.e. out of the material). Components that intersect are not nested as
///    long as a vertex of the inner one lies outside (not detected: a shell whose vertices
///    all lie inside another but one of whose edges passes outside it, through a concave
///    notch).
///  - open: flipped when its signed volume about its centroid is below
///    -kInsideOutVolumeFraction of its bounding box (inside out); a flat or very open
///    component keeps its winding.
/// Deterministic. Returns the number of triangles flipped.
std::size_t OrientOutward(TriangleMesh& mesh);

}  // namespace dtgrasp::geometry
