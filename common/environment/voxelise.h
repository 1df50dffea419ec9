#pragma once
// Occupied space from geometry: meshes voxelised into an octree at its resolution, and
// points of a sensor scan inserted as occupied (or by ray casting from the sensor).

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <octomap/OcTree.h>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::environment {

/// What InsertMesh marked.
struct VoxelCount {
  std::size_t surface = 0;   ///< voxels a triangle passes through
  std::size_t interior = 0;  ///< voxels whose centre is inside the closed mesh (not surface)
};

/// Marks occupied, in `tree` (frame W), every voxel of the tree's resolution that `mesh`
/// (frame M, placed by X_WM) passes through, and — when the mesh is watertight — every
/// voxel whose centre lies inside it (ray parity along z, one ray per voxel column). An
/// open mesh (a sheet) gives its surface voxels only. Updates inner nodes' occupancy.
/// Precondition: mesh.Validate() passes.
VoxelCount InsertMesh(octomap::OcTree& tree, const geometry::TriangleMesh& mesh, const Eigen::Isometry3d& X_WM);

/// Inserts points p_WP (a scan) as occupied voxels; with a sensor origin, by ray casting:
/// the voxels from the origin to each point are marked free first (OctoMap's
/// insertPointCloud), so the scan also carves out what it saw through. Points beyond
/// `max_range` from the origin (> 0; with an origin only) are skipped. Returns the points
/// inserted. Throws EnvironmentError for a non-finite point or origin.
std::size_t InsertPoints(octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& p_WP,
                         const std::optional<Eigen::Vector3d>& p_WS = std::nullopt, double max_range = -1.0);

/// Marks occupied, in `tree`, the space `other`'s occupied leaves cover: every voxel of
/// `tree`'s resolution whose centre lies in one (a pruned leaf is expanded). Returns the
/// voxels marked.
std::size_t InsertOccupied(octomap::OcTree& tree, const octomap::OcTree& other);

/// Clears the occupied voxels inside the target object, `mesh` (frame O) at X_WO, and up
/// to `margin` metres around it (the voxels whose centre is within the mesh's voxels
/// grown by margin), so that a scan that includes the object does not block it. Returns
/// the voxels cleared. Precondition: mesh.Validate() passes.
std::size_t CropObject(octomap::OcTree& tree, const geometry::TriangleMesh& mesh, const Eigen::Isometry3d& X_WO,
                       double margin);

/// The occupied leaves of `tree` within `region_W` as cubes, one mesh in frame O (placed
/// by X_WO), outward-wound: what a scene export shows. A face between two occupied voxels
/// of the finest size is left out. At most `max_leaves` leaves (the rest are left out;
/// `truncated` says so). Deterministic (the octree's leaf order).
geometry::TriangleMesh OccupiedMesh(const octomap::OcTree& tree, const Eigen::AlignedBox3d& region_W,
                                    const Eigen::Isometry3d& X_WO, std::size_t max_leaves = 50000,
                                    bool* truncated = nullptr);

/// Calls f(centre_W, half_side) for each occupied leaf of `tree` that meets the box
/// `box_W` (the octree's leaf order; a pruned leaf is one larger cube) until f returns
/// false. Returns false when f stopped it.
template <typename F>
bool ForEachOccupiedLeaf(const octomap::OcTree& tree, const Eigen::AlignedBox3d& box_W, F&& f) {
  const auto point = [](const Eigen::Vector3d& p) {
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  for (auto it = tree.begin_leafs_bbx(point(box_W.min()), point(box_W.max())), end = tree.end_leafs_bbx(); it != end;
       ++it) {
    if (tree.isNodeOccupied(*it) && !f(Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), 0.5 * it.getSize())) {
      return false;
    }
  }
  return true;
}

/// Occupied leaves of `tree`, counted at the finest resolution (a pruned leaf of size s
/// counts (s / resolution)^3).
std::size_t OccupiedVoxels(const octomap::OcTree& tree);

}  // namespace dtgrasp::environment
