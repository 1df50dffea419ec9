#pragma once
// Edge topology of a triangle mesh: is it closed, manifold, consistently oriented?

#include <cstddef>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

struct Topology {
  std::size_t edges = 0;               ///< undirected edges
  std::size_t boundary_edges = 0;      ///< edges used by exactly one triangle
  std::size_t non_manifold_edges = 0;  ///< edges used by three or more triangles
  std::size_t misoriented_edges = 0;   ///< manifold edges both triangles traverse the same way
  std::size_t components = 0;          ///< connected components (through shared edges)

  /// Closed two-manifold: every edge shared by exactly two triangles.
  bool Watertight() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  bool ConsistentlyOriented() const { return misoriented_edges == 0; }
};

Topology AnalyzeTopology(const TriangleMesh& mesh);

}  // namespace dtgrasp::geometry
