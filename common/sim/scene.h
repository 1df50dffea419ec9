#pragma once
// Private to dtgrasp_sim: the ODE side of a SimData. ODE types stay in scene.cpp.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/obstacles.h"
#include "sim/sim.h"

namespace dtgrasp::sim::internal {

/// Allocates ODE's thread-local data for the calling thread (once per thread) after
/// initialising the library (once per process). Every ODE call must come after it.
void EnsureOdeForThisThread();

/// A point where an (inflated) link shape meets the mesh, as ODE reports it.
struct RawContact {
  Eigen::Vector3d p_O;
  std::uint32_t triangle;
  int shape = -1;  ///< the shape that met it (Scene::ClosestPair)
};

class Scene {
 public:
  explicit Scene(const SimModel& model);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Sets how much the contact copies of the shapes are grown (m, on every side).
  void SetInflation(double margin);
  /// Puts link `link`'s shapes (both copies) at X_OL.
  void PlaceLink(std::size_t link, const Eigen::Isometry3d& X_OL);
  /// Whether any shape of the link overlaps the object.
  bool LinkHitsObject(std::size_t link);
  /// Whether any shape of link a overlaps any shape of link b.
  bool LinksHit(std::size_t a, std::size_t b);
  /// Appends where the inflated shapes of the link meet the object.
  void InflatedContacts(std::size_t link, std::vector<RawContact>& out);
  /// Deepest overlap ODE reports between the link's shapes and the object, m (0: none).
  double Penetration(std::size_t link);
  /// Ray parity: whether p_O is inside the (closed) mesh.
  bool Inside(const Eigen::Vector3d& p_O);
  /// Appends the bounding box (hand::Shape::BoundingHalfExtents) of each shape of link
  /// `link` as last placed, in O.
  void ShapeBoxes(std::size_t link, std::vector<OrientedBox>& out) const;
  /// The closest points of triangle abc (in O) and the shape that reported `contact` (the
  /// shape itself, not inflated, as last placed): p_O on the triangle, q_O on the shape.
  /// Exact for boxes and spheres; for a cylinder, alternating projections from
  /// contact.p_O. Meant for a triangle clear of the shape (a link within the contact
  /// threshold, not overlapping); for one that cuts a box the pair is not a common point.
  void ClosestPair(const RawContact& contact, const Eigen::Vector3d& a_O, const Eigen::Vector3d& b_O,
                   const Eigen::Vector3d& c_O, Eigen::Vector3d& p_O, Eigen::Vector3d& q_O) const;
  /// p_O of each shape's centre of link `link` as last placed.
  void ShapeCentres(std::size_t link, std::vector<Eigen::Vector3d>& out) const;

  bool HasShapes(std::size_t link) const { return !links_[link].empty(); }
  long queries = 0;  ///< collision tests since the last reset

 private:
  struct Ode;
  std::unique_ptr<Ode> ode_;
  std::vector<std::vector<int>> links_;  // per link: indices of its shapes in ode_
  double margin_ = -1.0;
};

}  // namespace dtgrasp::sim::internal
