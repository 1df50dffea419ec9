#include "environment/voxelise.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "environment/octree_io.h"
#include "geometry/topology.h"

namespace dtgrasp::environment {

namespace {

octomap::OcTreeKey KeyOf(const octomap::OcTree& tree, const Eigen::Vector3d& p) {
  octomap::OcTreeKey key;
  if (!tree.coordToKeyChecked(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                              static_cast<float>(p.z())),
                              key)) {
    throw EnvironmentError("a point at (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                           std::to_string(p.z()) + ") m is outside the octree's range");
  }
  return key;
}

// Key of coordinate c on one axis, as OcTree::coordToKey computes it.
long AxisKey(const octomap::OcTree& tree, double c) {
  return static_cast<long>(std::floor(c / tree.getResolution())) + 32768;
}
double AxisCentre(const octomap::OcTree& tree, long key) { return (static_cast<double>(key - 32768) + 0.5) * tree.getResolution(); }

// 2-D edge function of p against a->b (twice the signed area of a, b, p).
double Edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// Whether p is inside the counter-clockwise triangle (a, b, c), a point on an edge
// counting for exactly one of two triangles that share the edge (top-left rule).
bool InsideCcw(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& p) {
  const auto owns = [&](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    const double e = Edge(u, v, p);
    if (e != 0.0) return e > 0.0;
    const Eigen::Vector2d d = v - u;
    return d.y() < 0.0 || (d.y() == 0.0 && d.x() < 0.0);  // a left or a top edge
  };
  return owns(a, b) && owns(b, c) && owns(c, a);
}

void Occupy(octomap::OcTree& tree, const octomap::OcTreeKey& key) {
  tree.setNodeValue(key, tree.getClampingThresMaxLog(), true);
}

// The voxels `mesh` at X_WM passes through, and the keys of those whose centre is inside.
std::pair<octomap::KeySet, octomap::KeySet> MeshVoxels(const octomap::OcTree& tree, const geometry::TriangleMesh& mesh,
                                                     const Eigen::Isometry3d& X_WM) {
  const double res = tree.getResolution();
  std::vector<Eigen::Vector3d> p(mesh.vertices.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = X_WM * mesh.vertices[i];
  octomap::KeySet surface, interior;
  // Surface: each triangle sampled on a barycentric grid at most res/2 apart.
  for (const geometry::Triangle& t : mesh.triangles) {
    const Eigen::Vector3d &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / (0.5 * res))));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        surface.insert(KeyOf(tree, a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n)));
      }
    }
  }
  if (!geometry::AnalyzeTopology(mesh).Watertight()) return {surface, interior};
  // Interior: a ray up (+z) through each voxel column's centre; the z of every crossing,
  // then inside between the first and second, third and fourth, ...
  std::map<std::pair<long, long>, std::vector<double>> crossings;
  for (const geometry::Triangle& t : mesh.triangles) {
    Eigen::Vector3d a = p[t[0]], b = p[t[1]], c = p[t[2]];
    const double area = Edge(a.head<2>(), b.head<2>(), c.head<2>());
    if (area == 0.0) continue;  // edge-on to the rays: its neighbours decide
    if (area < 0.0) std::swap(b, c);
    const long x0 = AxisKey(tree, std::min({a.x(), b.x(), c.x()})), x1 = AxisKey(tree, std::max({a.x(), b.x(), c.x()}));
    const long y0 = AxisKey(tree, std::min({a.y(), b.y(), c.y()})), y1 = AxisKey(tree, std::max({a.y(), b.y(), c.y()}));
    const double total = std::abs(area);
    for (long kx = x0; kx <= x1; ++kx) {
      for (long ky = y0; ky <= y1; ++ky) {
        const Eigen::Vector2d q(AxisCentre(tree, kx), AxisCentre(tree, ky));
        if (!InsideCcw(a.head<2>(), b.head<2>(), c.head<2>(), q)) continue;
        // Barycentric weights of q in (a, b, c).
        const double wa = Edge(b.head<2>(), c.head<2>(), q) / total;
        const double wb = Edge(c.head<2>(), a.head<2>(), q) / total;
        const double z = wa * a.z() + wb * b.z() + (1.0 - wa - wb) * c.z();
        crossings[{kx, ky}].push_back(z);
      }
    }
  }
  for (auto& [column, zs] : crossings) {
    if (zs.size() % 2 != 0) continue;  // a column the parity cannot decide (a numerical tie)
    std::sort(zs.begin(), zs.end());
    for (std::size_t i = 0; i + 1 < zs.size(); i += 2) {
      for (long kz = AxisKey(tree, zs[i]); kz <= AxisKey(tree, zs[i + 1]); ++kz) {
        const double cz = AxisCentre(tree, kz);
        if (cz < zs[i] || cz > zs[i + 1]) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(column.first),
                                     static_cast<octomap::key_type>(column.second), static_cast<octomap::key_type>(kz));
        if (surface.count(key) == 0) interior.insert(key);
      }
    }
  }
  return {surface, interior};
}

}  // namespace

VoxelCount InsertMesh(octomap::OcTree& tree, const geometry::TriangleMesh& mesh, const Eigen::Isometry3d& X_WM) {
  const auto [surface, interior] = MeshVoxels(tree, mesh, X_WM);
  for (const octomap::OcTreeKey& k : surface) Occupy(tree, k);
  for (const octomap::OcTreeKey& k : interior) Occupy(tree, k);
  tree.updateInnerOccupancy();
  return {surface.size(), interior.size()};
}

std::size_t InsertPoints(octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& p_WP,
                         const std::optional<Eigen::Vector3d>& p_WS, double max_range) {
  const auto point = [](const Eigen::Vector3d& p, const char* what) {
    if (!p.allFinite()) throw EnvironmentError(std::string("a scan's ") + what + " is not finite");
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  if (!p_WS) {
    for (const Eigen::Vector3d& p : p_WP) {
      point(p, "point");
      Occupy(tree, KeyOf(tree, p));
    }
    tree.updateInnerOccupancy();
    return p_WP.size();
  }
  octomap::Pointcloud cloud;
  std::size_t inserted = 0;
  for (const Eigen::Vector3d& p : p_WP) {
    const octomap::point3d q = point(p, "point");
    if (max_range > 0.0 && (p - *p_WS).norm() > max_range) continue;
    cloud.push_back(q);
    ++inserted;
  }
  tree.insertPointCloud(cloud, point(*p_WS, "sensor origin"));
  return inserted;
}

std::size_t InsertOccupied(octomap::OcTree& tree, const octomap::OcTree& other) {
  octomap::KeySet marked;
  for (auto it = other.begin_leafs(), end = other.end_leafs(); it != end; ++it) {
    if (!other.isNodeOccupied(*it)) continue;
    // The voxels of `tree` whose centre may lie in this leaf (its bounds and one voxel
    // around: the iterator's coordinates are floats); each is in the leaf when `other`
    // finds an occupied leaf at its centre (the same half-open cells as OctoMap's keys).
    const double h = 0.5 * it.getSize() + tree.getResolution();
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const long x0 = AxisKey(tree, c.x() - h), x1 = AxisKey(tree, c.x() + h);
    const long y0 = AxisKey(tree, c.y() - h), y1 = AxisKey(tree, c.y() + h);
    const long z0 = AxisKey(tree, c.z() - h), z1 = AxisKey(tree, c.z() + h);
    for (long kx = x0; kx <= x1; ++kx) {
      for (long ky = y0; ky <= y1; ++ky) {
        for (long kz = z0; kz <= z1; ++kz) {
          const Eigen::Vector3d p(AxisCentre(tree, kx), AxisCentre(tree, ky), AxisCentre(tree, kz));
          const octomap::OcTreeNode* n = other.search(p.x(), p.y(), p.z());
          if (n != nullptr && other.isNodeOccupied(n)) marked.insert(KeyOf(tree, p));
        }
      }
    }
  }
  for (const octomap::OcTreeKey& k : marked) Occupy(tree, k);
  tree.updateInnerOccupancy();
  return marked.size();
}

std::size_t CropObject(octomap::OcTree& tree, const geometry::TriangleMesh& mesh, const Eigen::Isometry3d& X_WO,
                       double margin) {
  const auto [surface, interior] = MeshVoxels(tree, mesh, X_WO);
  const int grow = std::max(0, static_cast<int>(std::ceil(margin / tree.getResolution())));
  octomap::KeySet object = interior;
  for (const octomap::OcTreeKey& k : surface) {
    for (int dx = -grow; dx <= grow; ++dx) {
      for (int dy = -grow; dy <= grow; ++dy) {
        for (int dz = -grow; dz <= grow; ++dz) {
          object.insert(octomap::OcTreeKey(static_cast<octomap::key_type>(k[0] + dx),
                                           static_cast<octomap::key_type>(k[1] + dy),
                                           static_cast<octomap::key_type>(k[2] + dz)));
        }
      }
    }
  }
  std::size_t cleared = 0;
  for (const octomap::OcTreeKey& k : object) {
    const octomap::OcTreeNode* node = tree.search(k);
    if (node == nullptr || !tree.isNodeOccupied(node)) continue;
    tree.setNodeValue(k, tree.getClampingThresMinLog(), true);
    ++cleared;
  }
  tree.updateInnerOccupancy();
  return cleared;
}

geometry::TriangleMesh OccupiedMesh(const octomap::OcTree& tree, const Eigen::AlignedBox3d& region_W,
                                    const Eigen::Isometry3d& X_WO, std::size_t max_leaves, bool* truncated) {
  geometry::TriangleMesh mesh;
  if (truncated != nullptr) *truncated = false;
  if (region_W.isEmpty()) return mesh;
  const Eigen::Isometry3d X_OW = X_WO.inverse();
  const double res = tree.getResolution();
  const auto occupied = [&](const Eigen::Vector3d& p) {
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    return n != nullptr && tree.isNodeOccupied(n);
  };
  std::size_t leaves = 0;
  ForEachOccupiedLeaf(tree, region_W, [&](const Eigen::Vector3d& c, double h) {
    if (++leaves > max_leaves) {
      if (truncated != nullptr) *truncated = true;
      return false;
    }
    const bool finest = 2.0 * h <= 1.5 * res;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = -1; side <= 1; side += 2) {
        const Eigen::Vector3d n = side * Eigen::Vector3d::Unit(axis);
        if (finest && occupied(c + n * res)) continue;  // hidden by an occupied neighbour
        // The face's corners, counter-clockwise seen from outside (along n).
        const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3), v = Eigen::Vector3d::Unit((axis + 2) % 3);
        const Eigen::Vector3d f = c + n * h;
        const std::uint32_t base = static_cast<std::uint32_t>(mesh.vertices.size());
        const double s = side;
        mesh.vertices.push_back(X_OW * (f - u * h - v * h * s));
        mesh.vertices.push_back(X_OW * (f + u * h - v * h * s));
        mesh.vertices.push_back(X_OW * (f + u * h + v * h * s));
        mesh.vertices.push_back(X_OW * (f - u * h + v * h * s));
        mesh.triangles.push_back({base, base + 1, base + 2});
        mesh.triangles.push_back({base, base + 2, base + 3});
      }
    }
    return true;
  });
  return mesh;
}

std::size_t OccupiedVoxels(const octomap::OcTree& tree) {
  std::size_t n = 0;
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double side = std::round(it.getSize() / res);
    n += static_cast<std::size_t>(side * side * side);
  }
  return n;
}

}  // namespace dtgrasp::environment
