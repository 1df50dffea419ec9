#include "geometry/mass_properties.h"

#include "geometry/orientation.h"

#include <cmath>
#include <sstream>

namespace dtgrasp::geometry {

namespace {

// First and second moments of a region, about a reference point r.
struct Moments {
  double zeroth = 0.0;                                     // volume or area
  Eigen::Vector3d first = Eigen::Vector3d::Zero();         // ∫ (p - r)
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();        // ∫ (p - r)(p - r)^T
};

// Solid: sum of signed tetrahedra (r, a, b, c). For a tetrahedron with one vertex at the
// origin and signed volume v: ∫x = v (a+b+c)/4, ∫xx^T = v/20 (aa^T+bb^T+cc^T+ss^T), s=a+b+c.
Moments SolidMoments(const TriangleMesh& mesh, const Eigen::Vector3d& r) {
  Moments m;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - r, b = mesh.vertices[t[1]] - r,
                          c = mesh.vertices[t[2]] - r;
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    m.zeroth += v;
    m.first += v * s / 4.0;
    m.second += (v / 20.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return m;
}

// Thin shell of unit areal density: for a triangle of area A,
// ∫x = A s/3, ∫xx^T = A/12 (aa^T+bb^T+cc^T+ss^T).
Moments ShellMoments(const TriangleMesh& mesh, const Eigen::Vector3d& r) {
  Moments m;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Triangle& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]] - r, b = mesh.vertices[t[1]] - r,
                          c = mesh.vertices[t[2]] - r;
    const double area = mesh.TriangleArea(i);
    const Eigen::Vector3d s = a + b + c;
    m.zeroth += area;
    m.first += area * s / 3.0;
    m.second += (area / 12.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return m;
}

// Centre and inertia (about the centre) from moments about r.
void CentreAndInertia(const Moments& m, const Eigen::Vector3d& r, MassProperties& out) {
  const Eigen::Vector3d c = m.first / m.zeroth;  // relative to r
  const Eigen::Matrix3d cov = m.second - m.zeroth * c * c.transpose();
  out.p_OCm = r + c;
  out.I_Cm_unit = cov.trace() * Eigen::Matrix3d::Identity() - cov;
}

}  // namespace

MassProperties ComputeMassProperties(const TriangleMesh& mesh, const Topology& topology) {
  MassProperties out;
  out.area = mesh.SurfaceArea();
  if (!(out.area > 0.0)) throw MeshError("mass properties: the mesh has no surface area");

  // Moments about the bounding-box centre keep round-off small for meshes far from O.
  const Eigen::Vector3d r = mesh.Bounds().center();
  const double size = mesh.Bounds().diagonal().norm();
  Moments solid = SolidMoments(mesh, r);
  // A closed mesh whose volume is a vanishing fraction of area x size is flat: a shell.
  const bool has_volume = std::abs(solid.zeroth) > kFlatVolumeFraction * out.area * size;
  if (topology.Watertight() && topology.ConsistentlyOriented() && has_volume) {
    out.model = MassProperties::Model::kSolid;
    if (solid.zeroth < 0.0) {
      out.inverted = true;
      solid.zeroth = -solid.zeroth;
      solid.first = -solid.first;
      solid.second = -solid.second;
    }
    out.volume = solid.zeroth;
    CentreAndInertia(solid, r, out);
  } else {
    out.model = MassProperties::Model::kShell;
    const Moments shell = ShellMoments(mesh, r);
    CentreAndInertia(shell, r, out);
    const double signed_volume = SolidMoments(mesh, out.p_OCm).zeroth;
    out.volume = std::abs(signed_volume);
    // An open but consistently oriented surface that encloses a clearly negative volume
    // about its centroid (a scan with a few holes, wound inside out) faces inward too.
    const double box_volume = mesh.Bounds().volume();
    out.inverted = topology.ConsistentlyOriented() && signed_volume < -kInsideOutVolumeFraction * box_volume;
  }
  for (const auto& v : mesh.vertices) out.max_radius = std::max(out.max_radius, (v - out.p_OCm).norm());
  return out;
}

}  // namespace dtgrasp::geometry
