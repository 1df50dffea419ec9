#include "geometry/triangle_mesh.h"

#include "geometry/point_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace dtgrasp::geometry {

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& v : vertices) box.extend(v);
  return box;
}

Eigen::Vector3d TriangleMesh::AreaNormal(std::size_t t) const {
  const Triangle& tri = triangles[t];
  const Eigen::Vector3d& a = vertices[tri[0]];
  return (vertices[tri[1]] - a).cross(vertices[tri[2]] - a);
}

double TriangleMesh::SurfaceArea() const {
  double area = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) area += TriangleArea(t);
  return area;
}

void TriangleMesh::Validate(const std::string& what) const {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      std::ostringstream msg;
      msg << what << ": vertex " << i << " has a non-finite coordinate (" << vertices[i].x()
          << ", " << vertices[i].y() << ", " << vertices[i].z() << ")";
      throw MeshError(msg.str());
    }
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (std::uint32_t index : triangles[t]) {
      if (index >= vertices.size()) {
        std::ostringstream msg;
        msg << what << ": triangle " << t << " refers to vertex " << index << " but there are only "
            << vertices.size() << " vertices";
        throw MeshError(msg.str());
      }
    }
  }
}

namespace {

// Maps every vertex to a representative: the first earlier vertex within `tolerance`
// (exact equality when tolerance <= 0). Deterministic: representatives are visited in
// input order.
std::vector<std::uint32_t> WeldMap(const std::vector<Eigen::Vector3d>& vertices, double tolerance) {
  std::vector<std::uint32_t> rep(vertices.size());
  if (tolerance <= 0.0) {
    struct VHash {
      std::size_t operator()(const Eigen::Vector3d& v) const {
        std::size_t h = 0;
        for (int i = 0; i < 3; ++i) {
          double c = v[i] == 0.0 ? 0.0 : v[i];  // +0 and -0 weld
          std::uint64_t bits;
          std::memcpy(&bits, &c, sizeof bits);
          h ^= std::hash<std::uint64_t>{}(bits) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
        }
        return h;
      }
    };
    struct VEq {
      bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
    };
    std::unordered_map<Eigen::Vector3d, std::uint32_t, VHash, VEq> seen;
    seen.reserve(vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      rep[i] = seen.try_emplace(vertices[i], static_cast<std::uint32_t>(i)).first->second;
    }
    return rep;
  }
  internal::PointGrid grid(tolerance);
  const double tol2 = tolerance * tolerance;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d& v = vertices[i];
    rep[i] = static_cast<std::uint32_t>(i);
    grid.AnyNear(v, [&](std::uint32_t j) {
      if ((vertices[j] - v).squaredNorm() > tol2) return false;
      rep[i] = j;
      return true;
    });
    if (rep[i] == i) grid.Insert(rep[i], v);
  }
  return rep;
}

}  // namespace

CleanReport CleanMesh(TriangleMesh& mesh, double weld_tolerance) {
  CleanReport report;
  const std::vector<std::uint32_t> rep = WeldMap(mesh.vertices, weld_tolerance);
  for (std::size_t i = 0; i < rep.size(); ++i) {
    if (rep[i] != i) ++report.vertices_welded;
  }

  // Re-index triangles, drop degenerate ones and exact duplicates (same vertex set and
  // winding after rotation to the smallest index first).
  struct TriHash {
    std::size_t operator()(const Triangle& t) const {
      return (static_cast<std::size_t>(t[0]) * 73856093u) ^ (static_cast<std::size_t>(t[1]) * 19349663u) ^
             (static_cast<std::size_t>(t[2]) * 83492791u);
    }
  };
  std::unordered_map<Triangle, bool, TriHash> seen;
  seen.reserve(mesh.triangles.size());
  std::vector<Triangle> kept;
  kept.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    Triangle r{rep[t[0]], rep[t[1]], rep[t[2]]};
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) {
      ++report.degenerate_dropped;
      continue;
    }
    const Eigen::Vector3d n =
        (mesh.vertices[r[1]] - mesh.vertices[r[0]]).cross(mesh.vertices[r[2]] - mesh.vertices[r[0]]);
    if (!(n.squaredNorm() > 0.0)) {
      ++report.degenerate_dropped;
      continue;
    }
    Triangle canonical = r;
    std::rotate(canonical.begin(), std::min_element(canonical.begin(), canonical.end()), canonical.end());
    if (!seen.emplace(canonical, true).second) {
      ++report.duplicate_dropped;
      continue;
    }
    kept.push_back(r);
  }

  // Compact: keep vertices in first-use order of their original index.
  std::vector<std::uint32_t> remap(mesh.vertices.size(), UINT32_MAX);
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Triangle& t : kept)
    for (std::uint32_t i : t) used[i] = 1;
  std::vector<Eigen::Vector3d> vertices;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (used[i]) {
      remap[i] = static_cast<std::uint32_t>(vertices.size());
      vertices.push_back(mesh.vertices[i]);
    } else if (rep[i] == i) {
      ++report.unused_vertices_dropped;
    }
  }
  for (Triangle& t : kept)
    for (std::uint32_t& i : t) i = remap[i];
  mesh.vertices = std::move(vertices);
  mesh.triangles = std::move(kept);
  return report;
}

void Transform(TriangleMesh& mesh, const Eigen::Affine3d& X_AB) {
  for (auto& v : mesh.vertices) v = X_AB * v;
  if (X_AB.linear().determinant() < 0.0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
}

void Append(TriangleMesh& mesh, const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), other.vertices.begin(), other.vertices.end());
  mesh.triangles.reserve(mesh.triangles.size() + other.triangles.size());
  for (const Triangle& t : other.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

}  // namespace dtgrasp::geometry
