#pragma once
// Scenes built from parts — a table, an open bin, clutter meshes at poses — voxelised
// into an octree (`dtgrasp make-scene`, the tests and the demo), and the table that
// `dtgrasp plan --table` puts under an object.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <octomap/OcTree.h>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::environment {

/// A table: a slab whose top face is the plane z = top_z of W, centred at (x, y).
struct Table {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m, in W
  double size_x = 1.0, size_y = 1.0;                 ///< m, > 0
  double top_z = 0.0;                                ///< m
  double thickness = 0.03;                           ///< m, > 0
};

/// An open box: a floor whose top face is z = floor_z and four walls around an inner
/// size_x × size_y, wall_height above the floor's top, centred at (x, y).
struct Bin {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m, in W
  double size_x = 0.3, size_y = 0.3;                 ///< inner size, m, > 0
  double wall_height = 0.15;                         ///< m, > 0
  double wall_thickness = 0.01;                      ///< m, > 0 (also the floor's)
  double floor_z = 0.0;                              ///< m
};

/// A mesh placed in W.
struct PlacedMesh {
  std::string name;  ///< for messages (the file it came from)
  geometry::TriangleMesh mesh;  ///< in its own frame M
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
};

struct Scene {
  std::optional<Table> table;
  std::optional<Bin> bin;
  std::vector<PlacedMesh> clutter;
};

/// Throws EnvironmentError naming the first part out of range (sizes not > 0 or over
/// 10 m, non-finite values).
void Validate(const Scene& scene);

/// The scene voxelised at `resolution` (m, [kMinResolution, kMaxResolution]): every part
/// solid (InsertMesh). A slab's top face (table, bin floor) is moved down to the nearest
/// voxel boundary at or below it, so no occupied voxel rises above it: the occupied
/// space is under-approximated there by less than one voxel, over-approximated by less
/// than one voxel elsewhere. Throws EnvironmentError (Validate, resolution).
std::unique_ptr<octomap::OcTree> MakeScene(const Scene& scene, double resolution);

/// `plan --table`: the object (frame O = W, z up) resting on a table whose top is the
/// plane z = the mesh's lowest z, reaching `margin` (m) beyond the object's footprint on
/// every side, `thickness` deep. Precondition: the mesh has vertices.
Table TableUnder(const geometry::TriangleMesh& object, double margin = 0.3, double thickness = 0.03);

}  // namespace dtgrasp::environment
