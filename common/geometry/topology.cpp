#include "geometry/topology.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace dtgrasp::geometry {

namespace {

struct HalfEdge {
  std::uint32_t lo, hi;     // undirected key
  bool forward;             // traversed lo -> hi
  std::uint32_t triangle;
};

std::uint32_t Find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Topology AnalyzeTopology(const TriangleMesh& mesh) {
  Topology topo;
  std::vector<HalfEdge> half;
  half.reserve(mesh.triangles.size() * 3);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
      half.push_back({std::min(a, b), std::max(a, b), a < b, t});
    }
  }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.triangle < y.triangle;
  });

  std::vector<std::uint32_t> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto same_edge = [&](std::size_t a, std::size_t b) {
    return half[a].lo == half[b].lo && half[a].hi == half[b].hi;
  };
  std::size_t i = 0;
  while (i < half.size()) {
    std::size_t uses = 1;
    while (i + uses < half.size() && same_edge(i, i + uses)) {
      const std::uint32_t a = Find(parent, half[i].triangle);
      const std::uint32_t b = Find(parent, half[i + uses].triangle);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
      ++uses;
    }
    ++topo.edges;
    if (uses == 1) ++topo.boundary_edges;
    if (uses >= 3) ++topo.non_manifold_edges;
    if (uses == 2 && half[i].forward == half[i + 1].forward) ++topo.misoriented_edges;
    i += uses;
  }
  for (std::uint32_t t = 0; t < parent.size(); ++t)
    if (Find(parent, t) == t) ++topo.components;
  return topo;
}

}  // namespace dtgrasp::geometry
