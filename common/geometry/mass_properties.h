#pragma once
// Volume, centre of mass and inertia of a triangle mesh by the divergence theorem.

#include <Eigen/Core>

#include "geometry/topology.h"
#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

struct MassProperties {
  enum class Model {
    kSolid,  ///< closed, consistently oriented mesh: a uniform solid
    kShell,  ///< open or inconsistent mesh: a uniform thin shell over the surface
  };
  Model model = Model::kSolid;
  /// Enclosed volume, m^3 (kSolid). For kShell the divergence-theorem volume about the
  /// surface centroid, an estimate only (it depends on where the holes are).
  double volume = 0.0;
  double area = 0.0;              ///< surface area, m^2
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();  ///< centre of mass Cm, in O
  /// Inertia about Cm, axes of O, for a density of 1 (kg/m^3 for kSolid, kg/m^2 for
  /// kShell); multiply by the density (or by mass / volume) to get kg m^2.
  Eigen::Matrix3d I_Cm_unit = Eigen::Matrix3d::Zero();
  /// Largest distance from Cm to a vertex, m: the torque scale of the grasp wrench space
  /// (GraspIt!'s maxRadius).
  double max_radius = 0.0;
  /// True when the triangles face inward: a solid whose signed volume came out negative
  /// (the reported values are those of the solid with the winding flipped), or a
  /// consistently oriented open shell enclosing a negative volume of more than 5% of its
  /// bounding box about its centroid (e.g. a scan with holes, wound inside out).
  bool inverted = false;
};

/// Precondition: mesh has at least one triangle of non-zero area.
/// Throws MeshError for a mesh with zero surface area.
MassProperties ComputeMassProperties(const TriangleMesh& mesh, const Topology& topology);

}  // namespace dtgrasp::geometry
