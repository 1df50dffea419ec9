#include "geometry/orientation.h"

#include <algorithm>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

namespace dtgrasp::geometry {

namespace {

std::uint64_t EdgeKey(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

// Whether triangle t traverses the edge a -> b (in its winding order).
bool Traverses(const Triangle& t, std::uint32_t a, std::uint32_t b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a && t[(k + 1) % 3] == b) return true;
  return false;
}

}  // namespace

std::size_t OrientOutward(TriangleMesh& mesh) {
  const std::size_t n = mesh.triangles.size();
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edges;
  edges.reserve(3 * n);
  for (std::uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) edges[EdgeKey(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3])].push_back(t);

  std::vector<char> flip(n, 0);
  std::vector<int> component(n, -1);
  std::vector<std::vector<std::uint32_t>> members;
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (component[seed] >= 0) continue;
    const int c = static_cast<int>(members.size());
    members.emplace_back();
    std::queue<std::uint32_t> queue;
    queue.push(seed);
    component[seed] = c;
    while (!queue.empty()) {
      const std::uint32_t t = queue.front();
      queue.pop();
      members[c].push_back(t);
      Triangle tri = mesh.triangles[t];
      if (flip[t]) std::swap(tri[1], tri[2]);
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
        const auto& users = edges[EdgeKey(a, b)];
        if (users.size() != 2) continue;  // boundary or non-manifold: no propagation
        const std::uint32_t u = users[0] == t ? users[1] : users[0];
        if (component[u] >= 0) continue;
        component[u] = c;
        // A consistent neighbour runs the shared edge b -> a.
        flip[u] = Traverses(mesh.triangles[u], a, b) ? 1 : 0;
        queue.push(u);
      }
    }
  }

  // Each component outward: signed volume about its own centroid.
  for (const auto& tris : members) {
    Eigen::AlignedBox3d box;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double area = 0.0;
    for (std::uint32_t t : tris) {
      const Triangle& tri = mesh.triangles[t];
      const double a = mesh.TriangleArea(t);
      for (std::uint32_t v : tri) box.extend(mesh.vertices[v]);
      centre += a * (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
      area += a;
    }
    if (!(area > 0.0)) continue;
    centre /= area;
    double volume = 0.0;
    for (std::uint32_t t : tris) {
      Triangle tri = mesh.triangles[t];
      if (flip[t]) std::swap(tri[1], tri[2]);
      const Eigen::Vector3d a = mesh.vertices[tri[0]] - centre, b = mesh.vertices[tri[1]] - centre,
                            c = mesh.vertices[tri[2]] - centre;
      volume += a.dot(b.cross(c)) / 6.0;
    }
    if (volume < -kInsideOutVolumeFraction * box.volume()) {
      for (std::uint32_t t : tris) flip[t] = static_cast<char>(!flip[t]);
    }
  }

  std::size_t flipped = 0;
  for (std::size_t t = 0; t < n; ++t) {
    if (!flip[t]) continue;
    std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
    ++flipped;
  }
  return flipped;
}

}  // namespace dtgrasp::geometry
