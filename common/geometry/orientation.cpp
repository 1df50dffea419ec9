#include "geometry/orientation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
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
  std::vector<std::uint32_t> vertices;  // used by its triangles, ascending (solids only)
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

// Point-in-solid for a closed component by ray parity: a ray from p crosses the surface an
// odd number of times iff p is inside. The ray runs along a fixed direction chosen off
// every axis and symmetry plane (meshes that are symmetric or grid-aligned would
// otherwise put query points exactly on projected edges, where rounding counts a
// crossing twice or not at all). The triangles are bucketed on a grid of their
// projections onto the plane across the ray; each query walks one cell. A ray through an edge or
// a vertex is counted once (Owns: the ray is moved by the same infinitesimal offset for
// every triangle), so grid-aligned and symmetric meshes come out right too.
class ParityIndex {
 public:
  ParityIndex(const TriangleMesh& mesh, const std::vector<std::uint32_t>& triangles) : mesh_(mesh) {
    for (std::uint32_t t : triangles)
      for (std::uint32_t v : mesh.triangles[t]) box_.extend(Across(mesh.vertices[v]));
    const double side = std::ceil(std::sqrt(static_cast<double>(triangles.size())));
    n_ = static_cast<int>(std::clamp(side, 1.0, 1024.0));
    cells_.resize(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_));
    for (std::uint32_t t : triangles) {
      Eigen::AlignedBox2d tb;
      for (std::uint32_t v : mesh.triangles[t]) tb.extend(Across(mesh.vertices[v]));
      const auto [i0, j0] = Cell(tb.min());
      const auto [i1, j1] = Cell(tb.max());
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) cells_[static_cast<std::size_t>(i * n_ + j)].push_back(t);
    }
  }

  bool Inside(const Eigen::Vector3d& p) const {
    const Eigen::Vector2d q = Across(p);
    if (!box_.contains(q)) return false;
    const auto [i, j] = Cell(q);
    bool inside = false;
    for (std::uint32_t t : cells_[static_cast<std::size_t>(i * n_ + j)]) {
      const Triangle& tri = mesh_.triangles[t];
      const Eigen::Vector3d* v[3] = {&mesh_.vertices[tri[0]], &mesh_.vertices[tri[1]], &mesh_.vertices[tri[2]]};
      Eigen::Vector2d w[3];
      for (int k = 0; k < 3; ++k) w[k] = Across(*v[k]);
      double area = Cross(w[1] - w[0], w[2] - w[0]);
      if (area == 0.0) continue;  // edge-on to the ray: its neighbours decide
      if (area < 0.0) {           // counter-clockwise in (y, z)
        std::swap(w[1], w[2]);
        std::swap(v[1], v[2]);
        area = -area;
      }
      double weight[3];
      bool covered = true;
      for (int k = 0; k < 3 && covered; ++k) {
        const Eigen::Vector2d& from = w[(k + 1) % 3];
        const Eigen::Vector2d& to = w[(k + 2) % 3];
        weight[k] = Cross(to - from, q - from);  // weight of vertex k: the edge opposite it
        covered = weight[k] > 0.0 || (weight[k] == 0.0 && Owns(from, to));
      }
      if (!covered) continue;
      const double along = (weight[0] * Along(*v[0]) + weight[1] * Along(*v[1]) + weight[2] * Along(*v[2])) / area;
      if (along > Along(p)) inside = !inside;
    }
    return inside;
  }

 private:
  static double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
  // The ray's direction and two unit vectors across it (orthonormal, right-handed).
  static const Eigen::Matrix3d& Frame() {
    static const Eigen::Matrix3d frame = [] {
      const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.3183098861837907, 0.2718281828459045).normalized();
      const Eigen::Vector3d u = d.cross(Eigen::Vector3d::UnitZ()).normalized();
      Eigen::Matrix3d f;
      f.row(0) = d;
      f.row(1) = u;
      f.row(2) = d.cross(u);
      return f;
    }();
    return frame;
  }
  static double Along(const Eigen::Vector3d& p) { return Frame().row(0).dot(p); }
  static Eigen::Vector2d Across(const Eigen::Vector3d& p) { return {Frame().row(1).dot(p), Frame().row(2).dot(p)}; }
  // Whether the point q + (d, d^2), for an infinitesimal d > 0, lies left of the edge,
  // i.e. inside the counter-clockwise triangle, when q lies on the edge's line. The same
  // perturbation for every triangle puts a point on an edge or a vertex inside exactly
  // one triangle of a fan of them.
  static bool Owns(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    return to.y() < from.y() || (to.y() == from.y() && to.x() > from.x());
  }
  std::pair<int, int> Cell(const Eigen::Vector2d& q) const {
    const Eigen::Vector2d extent = box_.sizes().cwiseMax(1e-300);
    const auto index = [&](double u, double lo, double size) {
      return std::clamp(static_cast<int>((u - lo) / size * n_), 0, n_ - 1);
    };
    return {index(q.x(), box_.min().x(), extent.x()), index(q.y(), box_.min().y(), extent.y())};
  }

  const TriangleMesh& mesh_;
  Eigen::AlignedBox2d box_;
  int n_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
};

// Whether closed component `outer` wholly encloses component `inner`: its bounding box
// and volume are larger and every vertex of `inner` is inside it.
bool Encloses(const TriangleMesh& mesh, const Component& outer, std::unique_ptr<ParityIndex>& index,
              const Component& inner) {
  if (!outer.box.contains(inner.box) || std::abs(outer.volume) <= std::abs(inner.volume)) return false;
  if (!index) index = std::make_unique<ParityIndex>(mesh, outer.triangles);
  for (std::uint32_t v : inner.vertices)
    if (!index->Inside(mesh.vertices[v])) return false;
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
    if (part.solid) {
      for (std::uint32_t t : part.triangles) part.vertices.insert(part.vertices.end(), mesh.triangles[t].begin(), mesh.triangles[t].end());
      std::sort(part.vertices.begin(), part.vertices.end());
      part.vertices.erase(std::unique(part.vertices.begin(), part.vertices.end()), part.vertices.end());
    }
  }

  // Orient each component.
  std::vector<std::unique_ptr<ParityIndex>> index(parts.size());  // made when first needed
  for (const Component& part : parts) {
    bool turn = false;
    if (part.solid) {
      int depth = 0;
      for (std::size_t o = 0; o < parts.size(); ++o) {
        const Component& other = parts[o];
        if (&other != &part && other.solid && Encloses(mesh, other, index[o], part)) ++depth;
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
