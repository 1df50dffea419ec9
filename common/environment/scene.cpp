#include "environment/scene.h"

#include <cmath>
#include <string>

#include "environment/octree_io.h"
#include "environment/voxelise.h"
#include "objects/procedural.h"

namespace dtgrasp::environment {

namespace {

constexpr double kMaxSize = 10.0;

void CheckLength(double value, const std::string& name) {
  if (!std::isfinite(value) || value <= 0.0 || value > kMaxSize) {
    throw EnvironmentError(name + " = " + std::to_string(value) + " m is out of range (0, 10]");
  }
}
void CheckFinite(double value, const std::string& name) {
  if (!std::isfinite(value) || std::abs(value) > 1e3) {
    throw EnvironmentError(name + " = " + std::to_string(value) + " m is not a finite coordinate within 1 km");
  }
}

// A solid box of size (sx, sy, sz) whose centre is at c.
void InsertBox(octomap::OcTree& tree, const Eigen::Vector3d& c, double sx, double sy, double sz) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = c;
  InsertMesh(tree, objects::MakeBox(sx, sy, sz, 1), X_WB);
}

// The highest voxel boundary at or below z, less a hair, so that points on the face
// fall in the voxel below it.
double FaceBelow(double z, double resolution) { return std::floor(z / resolution) * resolution - 1e-9; }

}  // namespace

void Validate(const Scene& scene) {
  if (scene.table) {
    const Table& t = *scene.table;
    CheckLength(t.size_x, "table size_x");
    CheckLength(t.size_y, "table size_y");
    CheckLength(t.thickness, "table thickness");
    CheckFinite(t.top_z, "table top_z");
    CheckFinite(t.centre.x(), "table centre x");
    CheckFinite(t.centre.y(), "table centre y");
  }
  if (scene.bin) {
    const Bin& b = *scene.bin;
    CheckLength(b.size_x, "bin size_x");
    CheckLength(b.size_y, "bin size_y");
    CheckLength(b.wall_height, "bin wall_height");
    CheckLength(b.wall_thickness, "bin wall_thickness");
    CheckFinite(b.floor_z, "bin floor_z");
    CheckFinite(b.centre.x(), "bin centre x");
    CheckFinite(b.centre.y(), "bin centre y");
  }
  for (const PlacedMesh& m : scene.clutter) {
    try {
      m.mesh.Validate(m.name);
    } catch (const geometry::MeshError& e) {
      throw EnvironmentError(e.what());
    }
    if (m.mesh.triangles.empty()) throw EnvironmentError(m.name + ": no triangles");
    if (!m.X_WM.matrix().allFinite()) throw EnvironmentError(m.name + ": its pose is not finite");
  }
}

std::unique_ptr<octomap::OcTree> MakeScene(const Scene& scene, double resolution) {
  if (!std::isfinite(resolution) || resolution < kMinResolution || resolution > kMaxResolution) {
    throw EnvironmentError("resolution " + std::to_string(resolution) + " m is out of range [" +
                           std::to_string(kMinResolution) + ", " + std::to_string(kMaxResolution) + "]");
  }
  Validate(scene);
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  if (scene.table) {
    const Table& t = *scene.table;
    const double top = FaceBelow(t.top_z, resolution);
    InsertBox(*tree, {t.centre.x(), t.centre.y(), top - 0.5 * t.thickness}, t.size_x, t.size_y, t.thickness);
  }
  if (scene.bin) {
    const Bin& b = *scene.bin;
    const double w = b.wall_thickness;
    const double floor_top = FaceBelow(b.floor_z, resolution);
    const double outer_x = b.size_x + 2 * w, outer_y = b.size_y + 2 * w;
    const double cx = b.centre.x(), cy = b.centre.y();
    InsertBox(*tree, {cx, cy, floor_top - 0.5 * w}, outer_x, outer_y, w);  // floor
    const double wall_z = floor_top + 0.5 * b.wall_height;
    InsertBox(*tree, {cx + 0.5 * (b.size_x + w), cy, wall_z}, w, outer_y, b.wall_height);
    InsertBox(*tree, {cx - 0.5 * (b.size_x + w), cy, wall_z}, w, outer_y, b.wall_height);
    InsertBox(*tree, {cx, cy + 0.5 * (b.size_y + w), wall_z}, b.size_x, w, b.wall_height);
    InsertBox(*tree, {cx, cy - 0.5 * (b.size_y + w), wall_z}, b.size_x, w, b.wall_height);
  }
  for (const PlacedMesh& m : scene.clutter) InsertMesh(*tree, m.mesh, m.X_WM);
  tree->prune();
  return tree;
}

Table TableUnder(const geometry::TriangleMesh& object, double margin, double thickness) {
  const Eigen::AlignedBox3d box = object.Bounds();
  Table t;
  t.centre = box.center().head<2>();
  t.size_x = box.sizes().x() + 2 * margin;
  t.size_y = box.sizes().y() + 2 * margin;
  t.top_z = box.min().z();
  t.thickness = thickness;
  return t;
}

}  // namespace dtgrasp::environment
