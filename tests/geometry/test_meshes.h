#pragma once
// Small hand-built meshes for geometry tests (the procedural objects cover the rest).

#include "geometry/triangle_mesh.h"

namespace dtgrasp::testing {

/// Axis-aligned box [lo, hi], 12 outward-facing triangles, 8 shared vertices.
inline geometry::TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  geometry::TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  }
  // Faces as quads (a, b, c, d) counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]),
                           static_cast<std::uint32_t>(q[2])});
    m.triangles.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[2]),
                           static_cast<std::uint32_t>(q[3])});
  }
  return m;
}

}  // namespace dtgrasp::testing
