#include <stdexcept>
#include <utility>

#include "geometry/mass_properties.h"
#include "geometry/orientation.h"
#include "geometry/topology.h"
#include "sim/scene.h"
#include "sim/sim.h"

namespace dtgrasp::sim {

SimModel::SimModel(std::shared_ptr<const hand::HandModel> hand, geometry::TriangleMesh mesh)
    : hand_(std::move(hand)), mesh_(std::move(mesh)) {
  if (!hand_) throw std::invalid_argument("SimModel: no hand model");
  mesh_.Validate("object mesh");
  if (mesh_.triangles.empty()) throw geometry::MeshError("object mesh: no triangles");
  // The triangles' normals tell the contacts which side is outside: every component's
  // winding made consistent and outward (a mesh with some faces flipped, or wound inside
  // out, closed or open).
  geometry::OrientOutward(mesh_);
  const geometry::Topology topology = geometry::AnalyzeTopology(mesh_);
  const geometry::MassProperties mass = geometry::ComputeMassProperties(mesh_, topology);
  p_OCm_ = mass.p_OCm;
  max_radius_ = mass.max_radius;
  watertight_ = topology.Watertight() && topology.ConsistentlyOriented();

  normals_.resize(mesh_.triangles.size());
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    const Eigen::Vector3d n = mesh_.AreaNormal(t);
    const double len = n.norm();
    normals_[t] = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  }
  ode_vertices_.reserve(3 * mesh_.vertices.size());
  for (const Eigen::Vector3d& v : mesh_.vertices) ode_vertices_.insert(ode_vertices_.end(), {v.x(), v.y(), v.z()});
  ode_indices_.reserve(3 * mesh_.triangles.size());
  for (const geometry::Triangle& t : mesh_.triangles) ode_indices_.insert(ode_indices_.end(), {t[0], t[1], t[2]});
}

SimData::SimData(const SimModel& model) : model_(&model), scene_(std::make_unique<internal::Scene>(model)) {}
SimData::~SimData() = default;
SimData::SimData(SimData&&) noexcept = default;
SimData& SimData::operator=(SimData&&) noexcept = default;

}  // namespace dtgrasp::sim
