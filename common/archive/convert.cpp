#include "archive/convert.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dtgrasp::archive {

void ToProto(const Eigen::Vector3d& v, Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Eigen::Vector3d FromProto(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

double Finite(double value, const std::string& field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(field + " = " + std::to_string(value) + " is not finite");
  }
  return value;
}

Eigen::Vector3d Finite(const Eigen::Vector3d& v, const std::string& field) {
  if (!v.allFinite()) throw std::invalid_argument(field + " has a non-finite coordinate");
  return v;
}

void ToProto(const Eigen::Isometry3d& X_AB, Pose* out) {
  ToProto(Eigen::Vector3d(X_AB.translation()), out->mutable_position());
  const Eigen::Quaterniond q(X_AB.rotation());
  auto* o = out->mutable_orientation();
  o->set_w(q.w());
  o->set_x(q.x());
  o->set_y(q.y());
  o->set_z(q.z());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out->add_rotation(X_AB.linear()(i, j));
}

Eigen::Isometry3d FromProto(const Pose& pose) {
  const Eigen::Vector3d p = FromProto(pose.position());
  if (pose.rotation_size() != 0) {
    if (pose.rotation_size() != 9) {
      throw std::invalid_argument("pose: rotation has " + std::to_string(pose.rotation_size()) + " values, not 9");
    }
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = pose.rotation(3 * i + j);
    if (!p.allFinite() || !R.allFinite()) throw std::invalid_argument("pose: non-finite value");
    if (!(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0) {
      throw std::invalid_argument("pose: rotation is not a rotation (R^T R != I or det < 0)");
    }
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = p;
    return X;
  }
  Eigen::Quaterniond q(pose.orientation().w(), pose.orientation().x(), pose.orientation().y(), pose.orientation().z());
  if (!p.allFinite() || !q.coeffs().allFinite()) throw std::invalid_argument("pose: non-finite value");
  if (std::abs(q.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("pose: the orientation quaternion has norm " + std::to_string(q.norm()) +
                                ", not 1");
  }
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = p;
  return X;
}

Eigen::Isometry3d FromProto(const Pose& pose, const std::string& field) {
  try {
    return FromProto(pose);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
}

MeshSummary ToProto(const geometry::MeshSummary& s) {
  MeshSummary out;
  out.set_source(s.source);
  out.set_file_units(std::string(geometry::ToString(s.unit)));
  out.set_vertex_count(static_cast<std::uint32_t>(s.vertices));
  out.set_triangle_count(static_cast<std::uint32_t>(s.triangles));
  ToProto(s.bounds.min(), out.mutable_bounds_min());
  ToProto(s.bounds.max(), out.mutable_bounds_max());
  ToProto(s.bounds.sizes(), out.mutable_size());
  out.set_volume(s.mass.volume);
  out.set_surface_area(s.mass.area);
  ToProto(s.mass.p_OCm, out.mutable_center_of_mass());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.add_inertia_unit_density(s.mass.I_Cm_unit(r, c));
  out.set_max_radius(s.mass.max_radius);
  out.set_mass_model(s.mass.model == geometry::MassProperties::Model::kSolid ? "solid" : "shell");
  out.set_watertight(s.topology.Watertight());
  out.set_boundary_edges(static_cast<std::uint32_t>(s.topology.boundary_edges));
  out.set_non_manifold_edges(static_cast<std::uint32_t>(s.topology.non_manifold_edges));
  out.set_misoriented_edges(static_cast<std::uint32_t>(s.topology.misoriented_edges));
  out.set_components(static_cast<std::uint32_t>(s.topology.components));
  out.set_welded_vertices(static_cast<std::uint32_t>(s.load.clean.vertices_welded));
  out.set_degenerate_triangles_dropped(static_cast<std::uint32_t>(s.load.clean.degenerate_dropped));
  out.set_skipped_primitives(static_cast<std::uint32_t>(s.load.skipped_primitives));
  for (const auto& w : s.warnings) out.add_warnings(w);
  return out;
}

void ToProto(const geometry::TriangleMesh& mesh, Mesh* out) {
  out->Clear();
  out->mutable_vertices()->Reserve(static_cast<int>(3 * mesh.vertices.size()));
  for (const auto& v : mesh.vertices) {
    out->add_vertices(v.x());
    out->add_vertices(v.y());
    out->add_vertices(v.z());
  }
  out->mutable_triangles()->Reserve(static_cast<int>(3 * mesh.triangles.size()));
  for (const auto& t : mesh.triangles)
    for (std::uint32_t i : t) out->add_triangles(i);
}

geometry::TriangleMesh FromProto(const Mesh& m) {
  if (m.vertices_size() % 3 != 0) {
    throw geometry::MeshError("archive mesh: " + std::to_string(m.vertices_size()) +
                              " vertex coordinates is not a multiple of 3");
  }
  if (m.triangles_size() % 3 != 0) {
    throw geometry::MeshError("archive mesh: " + std::to_string(m.triangles_size()) +
                              " triangle indices is not a multiple of 3");
  }
  geometry::TriangleMesh mesh;
  mesh.vertices.reserve(m.vertices_size() / 3);
  for (int i = 0; i < m.vertices_size(); i += 3)
    mesh.vertices.emplace_back(m.vertices(i), m.vertices(i + 1), m.vertices(i + 2));
  mesh.triangles.reserve(m.triangles_size() / 3);
  for (int i = 0; i < m.triangles_size(); i += 3)
    mesh.triangles.push_back({m.triangles(i), m.triangles(i + 1), m.triangles(i + 2)});
  mesh.Validate("archive mesh");
  return mesh;
}

}  // namespace dtgrasp::archive
