#pragma once
// Conversions between dtgrasp's C++ types and the archive schema (idl/archive.proto).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "archive.pb.h"
#include "geometry/summary.h"
#include "geometry/triangle_mesh.h"

namespace dtgrasp::archive {

void ToProto(const Eigen::Vector3d& v, Vector3* out);
Eigen::Vector3d FromProto(const Vector3& v);

/// `value`; throws std::invalid_argument "<field> = <value> is not finite" unless it is.
double Finite(double value, const std::string& field);
Eigen::Vector3d Finite(const Eigen::Vector3d& v, const std::string& field);

/// A rigid transform as position + unit quaternion.
void ToProto(const Eigen::Isometry3d& X_AB, Pose* out);
/// Throws std::invalid_argument for a non-finite pose or a quaternion whose norm is not
/// within 1e-6 of 1 (it is normalised when within).
Eigen::Isometry3d FromProto(const Pose& pose);
/// The same, its error prefixed with `field` ("grasps[2].result.X_OH: pose: ...").
Eigen::Isometry3d FromProto(const Pose& pose, const std::string& field);

/// The summary `dtgrasp inspect --json` prints.
MeshSummary ToProto(const geometry::MeshSummary& summary);

void ToProto(const geometry::TriangleMesh& mesh, Mesh* out);
/// Throws geometry::MeshError for a malformed message (counts not multiples of 3,
/// indices out of range, non-finite coordinates).
geometry::TriangleMesh FromProto(const Mesh& mesh);

}  // namespace dtgrasp::archive
