#pragma once
// The hand as a triangle mesh, posed: for pictures (scene.glb), never for simulation.

#include <vector>

#include <Eigen/Geometry>

#include "geometry/triangle_mesh.h"
#include "hand/hand_model.h"

namespace dtgrasp::hand {

/// The collision shapes of every link at `joint_values` (size hand.joints(), rad), the
/// palm frame H at X_OH, as one mesh in O. Throws std::invalid_argument when
/// joint_values has the wrong size.
geometry::TriangleMesh HandMesh(const HandModel& hand, const std::vector<double>& joint_values,
                                const Eigen::Isometry3d& X_OH);

}  // namespace dtgrasp::hand
