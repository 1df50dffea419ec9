#pragma once
// The obstacles options `plan` and `evaluate` share: --env, --object-pose, --table,
// --clearance.

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <octomap/OcTree.h>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::cli {

struct EnvironmentOptions {
  std::string env;                  ///< octree file (.bt, .ot) in W
  std::vector<double> object_pose;  ///< X_WO as the user typed it
  bool table = false;               ///< the object on a table (O is W)
  double clearance = 0.0;           ///< m, [0, 0.05]
};

/// Adds the four options to `cmd`.
void AddEnvironmentOptions(CLI::App* cmd, EnvironmentOptions* options);

/// The environment's occupied space in W and the object's pose there.
struct Environment {
  std::shared_ptr<const octomap::OcTree> occupied;  ///< null without --env and --table
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
};

/// Reads --env and builds --table's table under `mesh` (in O, metres). Throws
/// std::invalid_argument for inconsistent options, environment::OctreeError for a bad file.
Environment LoadEnvironment(const EnvironmentOptions& options, const geometry::TriangleMesh& mesh);

}  // namespace dtgrasp::cli
