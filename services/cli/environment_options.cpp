#include "environment_options.h"

#include <stdexcept>
#include <utility>

#include "environment/octree_io.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "pose_option.h"

namespace dtgrasp::cli {

namespace {

/// Voxels of the --table shorthand without --env (with --env: the octree's).
constexpr double kTableResolution = 0.005;

}  // namespace

void AddEnvironmentOptions(CLI::App* cmd, EnvironmentOptions* o) {
  cmd->add_option("--env", o->env,
                  "Obstacles: an OctoMap octree (.bt, .ot) in the world frame W; a candidate whose hand meets "
                  "occupied space at its start pose or on its approach is culled before simulation, and the simulated "
                  "hand stops at obstacles");
  cmd->add_option("--object-pose", o->object_pose, "The object's pose X_WO in the octree's frame, x,y,z,qw,qx,qy,qz (m)")
      ->delimiter(',')
      ->expected(7, 12);
  cmd->add_flag("--table", o->table,
                "The object on a table: O is W (z up), the table's top the plane through the mesh's lowest point, "
                "the space under it occupied (added to --env's octree, or alone at 5 mm voxels)");
  cmd->add_option("--clearance", o->clearance, "Distance the hand keeps from obstacles, in culling and in the simulation, m")
      ->check(CLI::Range(0.0, 0.05))
      ->default_val(o->clearance);
}

Environment LoadEnvironment(const EnvironmentOptions& o, const geometry::TriangleMesh& mesh) {
  if (o.env.empty() && !o.table) {
    if (!o.object_pose.empty()) throw std::invalid_argument("--object-pose needs --env");
    return {};
  }
  Environment env;
  env.X_WO = o.object_pose.empty() ? Eigen::Isometry3d::Identity() : PoseFromList(o.object_pose, "--object-pose");
  std::shared_ptr<octomap::OcTree> tree =
      o.env.empty() ? std::make_shared<octomap::OcTree>(kTableResolution) : environment::LoadOctree(o.env);
  if (o.table) {
    // The object resting on a table as scanned: O is W, z up, the table's top the plane
    // through the mesh's lowest point.
    if (!o.object_pose.empty()) throw std::invalid_argument("--table puts the object at W's origin: no --object-pose");
    environment::Scene scene;
    scene.table = environment::TableUnder(mesh);
    std::shared_ptr<octomap::OcTree> table = environment::MakeScene(scene, tree->getResolution());
    if (o.env.empty()) {
      tree = std::move(table);
    } else {
      environment::InsertOccupied(*tree, *table);
    }
  }
  env.occupied = std::move(tree);
  return env;
}

}  // namespace dtgrasp::cli
