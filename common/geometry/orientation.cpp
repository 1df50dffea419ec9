#include "geometry/orientation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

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

struct Component {
  std::vector<std::uint32_t> triangles;
  bool closed = true;  // every edge shared by exactly two triangles, wound consistently
  Eigen::AlignedBox3d box;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // area centroid
  double area = 0.0;
  double volume = 0.0;  // signed, about `centre`, with the consistent winding
  bool solid = false;   // closed with a volume: nesting applies
};

// Triangle t as the consistent winding has it.
Triangle Wound(const TriangleMesh& mesh, const std::vector<char>& flip, std::uint32_t t) {
  Triangle tri = mesh.triangles[t];
  if (flip[t]) std::swap(tri[1], tri[2]);
  return tri;
}

// Generalised winding number of the closed component c at q (Van Oosterom–Strackee
// solid angles): about ±1 inside, 0 outside, whatever c's winding.
double WindingNumber(const TriangleMesh& mesh, const std::vector<char>& flip, const Component& c,
                     const Eigen::Vector3d& q) {
  double sum = 0.0;
  for (std::uint32_t t : c.triangles) {
    const Triangle tri = Wound(mesh, flip, t);
    const Eigen::Vector3d a = mesh.vertices[tri[0]] - q, b = mesh.vertices[tri[1]] - q, d = mesh.vertices[tri[2]] - q;
    const double la = a.norm(), lb = b.norm(), ld = d.norm();
    const double num = a.dot(b.cross(d));
    const double den = la * lb * ld + a.dot(b) * ld + a.dot(d) * lb + b.dot(d) * la;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * std::numbers::pi);
}

// Whether closed component `outer` wholly encloses component `inner`.
bool Encloses(const TriangleMesh& mesh, const std::vector<char>& flip, const Component& outer,
              const Component& inner) {
  if (!outer.box.contains(inner.box) || std::abs(outer.volume) <= std::abs(inner.volume)) return false;
  const std::size_t n = inner.triangles.size();
  const std::size_t samples = std::min(n, kNestingSamples);
  for (std::size_t s = 0; s < samples; ++s) {
    const Triangle& tri = mesh.triangles[inner.triangles[s * n / samples]];
    const Eigen::Vector3d q = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
    if (std::abs(WindingNumber(mesh, flip, outer, q)) < 0.5) return false;
  }
  return true;
}

}  // namespace

std::size_t OrientOutward(TriangleMesh& mesh) {
  const std::size_t n = mesh.triangles.size();
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edges;
  edges.reserve(3 * n);
  for (std::uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) edges[EdgeKey(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3])].push_back(t);

  // Consistent winding per component, breadth first.
  std::vector<char> flip(n, 0);
  std::vector<int> component(n, -1);
  std::vector<Component> parts;
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (component[seed] >= 0) continue;
    const int c = static_cast<int>(parts.size());
    parts.emplace_back();
    std::queue<std::uint32_t> queue;
    queue.push(seed);
    component[seed] = c;
    while (!queue.empty()) {
      const std::uint32_t t = queue.front();
      queue.pop();
      parts[c].triangles.push_back(t);
      const Triangle tri = Wound(mesh, flip, t);
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
        const auto& users = edges[EdgeKey(a, b)];
        if (users.size() != 2) {  // boundary or non-manifold: no propagation, not closed
          parts[c].closed = false;
          continue;
        }
        const std::uint32_t u = users[0] == t ? users[1] : users[0];
        if (component[u] >= 0) {
          // Already wound: a consistent neighbour runs the shared edge b -> a.
          if (!Traverses(Wound(mesh, flip, u), b, a)) parts[c].closed = false;  // not orientable
          continue;
        }
        component[u] = c;
        flip[u] = Traverses(mesh.triangles[u], a, b) ? 1 : 0;
        queue.push(u);
      }
    }
  }

  // Extent, centroid and signed volume of each component.
  for (Component& part : parts) {
    for (std::uint32_t t : part.triangles) {
      const Triangle& tri = mesh.triangles[t];
      const double a = mesh.TriangleArea(t);
      for (std::uint32_t v : tri) part.box.extend(mesh.vertices[v]);
      part.centre += a * (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0;
      part.area += a;
    }
    if (!(part.area > 0.0)) continue;
    part.centre /= part.area;
    for (std::uint32_t t : part.triangles) {
      const Triangle tri = Wound(mesh, flip, t);
      const Eigen::Vector3d a = mesh.vertices[tri[0]] - part.centre, b = mesh.vertices[tri[1]] - part.centre,
                            c = mesh.vertices[tri[2]] - part.centre;
      part.volume += a.dot(b.cross(c)) / 6.0;
    }
    part.solid = part.closed &&
                 std::abs(part.volume) > kFlatVolumeFraction * part.area * part.box.diagonal().norm();
  }

  // Orient each component.
  for (const Component& part : parts) {
    bool turn = false;
    if (part.solid) {
      int depth = 0;
      for (const Component& other : parts) {
        if (&other != &part && other.solid && Encloses(mesh, flip, other, part)) ++depth;
      }
      const bool want_positive = depth % 2 == 0;
      turn = (part.volume > 0.0) != want_positive;
    } else if (!part.closed && part.area > 0.0) {
      turn = part.volume < -kInsideOutVolumeFraction * part.box.volume();
    }
    if (turn) {
      for (std::uint32_t t : part.triangles) flip[t] = static_cast<char>(!flip[t]);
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
