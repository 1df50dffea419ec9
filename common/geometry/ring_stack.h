#pragma once
// A mesh builder shared by surfaces of revolution and superquadrics: rings of vertices
// stacked along an axis, triangulated strip by strip.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

/// A stack of rings triangulated strip by strip. Ring i is a pole (count 1) or a closed
/// loop of count[i] vertices at angles 2πk/count[i], k = 0..count-1, counter-clockwise
/// about the stack's axis. Neighbouring counts are equal or differ by a factor 2 (the
/// smaller ring's vertices sit at every second angle of the larger); poles only at the
/// ends. Normals come out along (direction of increasing k) x (direction from ring i to
/// ring i+1): for a surface of revolution about +z, k counter-clockwise seen from +z,
/// they point outward when the profile has the solid on its left in the (r, z)
/// half-plane (r to the right, z up).
struct RingStack {
  TriangleMesh mesh;
  std::vector<std::uint32_t> first;  ///< index of ring i's vertex 0
  std::vector<int> count;            ///< vertices of ring i
  std::uint32_t Vertex(int ring, int k) const;  ///< k taken modulo count[ring]
};

/// position(ring, k) gives ring `ring`'s vertex k. skip(strip, k), when given, omits cell
/// k (between vertices k and k+1) of the strip between rings `strip` and `strip + 1`;
/// only allowed where both rings have the same count (the caller fills the hole).
/// Throws std::invalid_argument for counts that break the rules above.
RingStack BuildRingStack(const std::vector<int>& count,
                         const std::function<Eigen::Vector3d(int ring, int k)>& position,
                         const std::function<bool(int strip, int k)>& skip = {});

/// Vertex counts for rings of relative size `scale` (1 = the largest ring, 0 = a pole):
/// `segments` halved as long as the circumferential spacing stays below 1.4 times that
/// of the largest ring (down to 6 or 8), neighbours differing at most by a factor 2.
std::vector<int> RingCounts(const std::vector<double>& scale, int segments);

}  // namespace dtgrasp::geometry
