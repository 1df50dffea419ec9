#pragma once
// The one mesh type every dtgrasp library works on.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dtgrasp::geometry {

/// Thrown for bad mesh input (unreadable file, non-finite coordinates, bad indices, ...).
/// The message names the file or value at fault.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Triangle = std::array<std::uint32_t, 3>;

/// An indexed triangle mesh in the object frame O, SI metres.
/// Triangles are wound counter-clockwise seen from outside (outward normals by the right
/// hand rule) when the source was consistently oriented.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  ///< p_OV, metres (num_vertices)
  std::vector<Triangle> triangles;        ///< vertex indices (num_triangles x 3)

  /// Axis-aligned bounds of the vertices; empty box for an empty mesh.
  Eigen::AlignedBox3d Bounds() const;

  /// Non-unit normal (p1 - p0) x (p2 - p0) of triangle t; its norm is twice the area.
  Eigen::Vector3d AreaNormal(std::size_t t) const;

  double TriangleArea(std::size_t t) const { return 0.5 * AreaNormal(t).norm(); }

  /// Sum of triangle areas, m^2.
  double SurfaceArea() const;

  /// Throws MeshError when a vertex is non-finite or a triangle index is out of range.
  /// `what` names the mesh in the message (e.g. the file name).
  void Validate(const std::string& what = "mesh") const;
};

/// Counts of what CleanMesh changed.
struct CleanReport {
  std::size_t vertices_welded = 0;        ///< input vertices merged into another one
  std::size_t degenerate_dropped = 0;     ///< triangles with repeated vertices or zero area
  std::size_t duplicate_dropped = 0;      ///< triangles identical to an earlier one
  std::size_t unused_vertices_dropped = 0;
};

/// Welds vertices closer than `weld_tolerance` (metres; <= 0 means exact duplicates
/// only), drops degenerate and duplicate triangles and unreferenced vertices.
/// Preserves triangle order and winding of what is kept. Deterministic.
/// Precondition: `mesh.Validate()` passes.
CleanReport CleanMesh(TriangleMesh& mesh, double weld_tolerance);

/// Applies X_AB (a rigid transform or, for unit conversion, any affine map) to every
/// vertex. A map with negative determinant flips the winding to keep normals outward.
void Transform(TriangleMesh& mesh, const Eigen::Affine3d& X_AB);

/// Appends `other` to `mesh` (indices shifted).
void Append(TriangleMesh& mesh, const TriangleMesh& other);

}  // namespace dtgrasp::geometry
