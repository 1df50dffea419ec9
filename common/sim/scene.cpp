#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <ode/ode.h>

#include "sim/closest.h"
#include "sim/overlap.h"

namespace dtgrasp::sim {

bool MeshQueriesRunInParallel() {
  static const bool parallel = dCheckConfiguration("ODE_EXT_mt_collisions") != 0;
  return parallel;
}

}  // namespace dtgrasp::sim

namespace dtgrasp::sim::internal {

void EnsureOdeForThisThread() {
  static std::once_flag init;
  std::call_once(init, [] {
    if (dInitODE2(0) == 0) throw std::runtime_error("ODE: dInitODE2 failed");
  });
  thread_local bool allocated = false;
  if (!allocated) {
    if (dAllocateODEDataForThread(dAllocateMaskAll) == 0)
      throw std::runtime_error("ODE: dAllocateODEDataForThread failed");
    allocated = true;
  }
}

// ODE keeps its OPCODE colliders (the trimesh queries' working state) in one cache. Built
// with thread-local storage (--enable-ou, as scripts/build-ode builds it) each thread has
// its own, allocated by dAllocateODEDataForThread, and ODE reports ODE_EXT_mt_collisions;
// built without it (Debian's libode8) all threads share one, and the trimesh queries, and
// building and destroying trimesh data, are serialised on this mutex. Everything else
// (box-box tests, the approach and closing logic, contacts, ε) runs in parallel either way.
std::mutex& TrimeshMutex() {
  static std::mutex mutex;
  return mutex;
}

// Holds TrimeshMutex for its scope, but only where ODE shares the collider cache.
class MeshQueryLock {
 public:
  MeshQueryLock() {
    if (!MeshQueriesRunInParallel()) lock_ = std::unique_lock(TrimeshMutex());
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

namespace {

// Room for the contacts of one shape against the mesh. Beyond it ODE drops the rest;
// the merged contacts of a link are then a subset of the patch (still on the surface).
constexpr int kMaxContacts = 4096;

void SetPose(dGeomID g, const Eigen::Isometry3d& X_OG) {
  const Eigen::Vector3d& p = X_OG.translation();
  const Eigen::Matrix3d R = X_OG.rotation();
  dMatrix3 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i * 4 + j] = R(i, j);
    m[i * 4 + 3] = 0.0;
  }
  dGeomSetPosition(g, p.x(), p.y(), p.z());
  dGeomSetRotation(g, m);
}

bool AabbOverlap(dGeomID a, dGeomID b) {
  dReal aa[6], bb[6];
  dGeomGetAABB(a, aa);
  dGeomGetAABB(b, bb);
  return aa[0] <= bb[1] && bb[0] <= aa[1] && aa[2] <= bb[3] && bb[2] <= aa[3] && aa[4] <= bb[5] && bb[4] <= aa[5];
}

dGeomID MakeGeom(const hand::Shape& s, double margin) {
  switch (s.type) {
    case hand::ShapeType::kBox:
      return dCreateBox(nullptr, s.size.x() + 2 * margin, s.size.y() + 2 * margin, s.size.z() + 2 * margin);
    case hand::ShapeType::kCylinder:
      return dCreateCylinder(nullptr, s.radius + margin, s.length + 2 * margin);
    case hand::ShapeType::kSphere:
      return dCreateSphere(nullptr, s.radius + margin);
  }
  return nullptr;
}

void Resize(dGeomID g, const hand::Shape& s, double margin) {
  switch (s.type) {
    case hand::ShapeType::kBox:
      dGeomBoxSetLengths(g, s.size.x() + 2 * margin, s.size.y() + 2 * margin, s.size.z() + 2 * margin);
      break;
    case hand::ShapeType::kCylinder:
      dGeomCylinderSetParams(g, s.radius + margin, s.length + 2 * margin);
      break;
    case hand::ShapeType::kSphere:
      dGeomSphereSetRadius(g, s.radius + margin);
      break;
  }
}

}  // namespace

struct Scene::Ode {
  dTriMeshDataID mesh_data = nullptr;
  dGeomID object = nullptr;
  dGeomID ray = nullptr;
  double ray_length = 1.0;
  std::uint32_t triangles = 0;
  struct ShapeGeoms {
    hand::Shape shape;
    dGeomID geom = nullptr;
    dGeomID inflated = nullptr;
    Obb obb;  // boxes: the same box, for exact box-box tests
  };
  std::vector<ShapeGeoms> shapes;
  std::vector<dContactGeom> buffer = std::vector<dContactGeom>(kMaxContacts);

  ~Ode() {
    MeshQueryLock lock;
    for (ShapeGeoms& s : shapes) {
      if (s.geom) dGeomDestroy(s.geom);
      if (s.inflated) dGeomDestroy(s.inflated);
    }
    if (ray) dGeomDestroy(ray);
    if (object) dGeomDestroy(object);
    if (mesh_data) dGeomTriMeshDataDestroy(mesh_data);
  }
};

Scene::Scene(const SimModel& model) : ode_(std::make_unique<Ode>()) {
  EnsureOdeForThisThread();
  const auto& v = model.ode_vertices();
  const auto& idx = model.ode_indices();
  ode_->triangles = static_cast<std::uint32_t>(idx.size() / 3);
  MeshQueryLock lock;
  ode_->mesh_data = dGeomTriMeshDataCreate();
  static_assert(sizeof(dTriIndex) == sizeof(std::uint32_t), "ODE built with 16-bit trimesh indices");
  dGeomTriMeshDataBuildDouble(ode_->mesh_data, v.data(), 3 * sizeof(double), static_cast<int>(v.size() / 3),
                              idx.data(), static_cast<int>(idx.size()), 3 * sizeof(std::uint32_t));
  ode_->object = dCreateTriMesh(nullptr, ode_->mesh_data, nullptr, nullptr, nullptr);
  // No temporal coherence: every query is independent of the ones before (determinism).
  for (int cls : {dSphereClass, dBoxClass, dCapsuleClass, dCylinderClass, dRayClass})
    dGeomTriMeshEnableTC(ode_->object, cls, 0);
  dGeomSetPosition(ode_->object, 0, 0, 0);

  const Eigen::AlignedBox3d bounds = model.mesh().Bounds();
  ode_->ray_length = 2.0 * bounds.diagonal().norm() + 1.0;
  ode_->ray = dCreateRay(nullptr, ode_->ray_length);
  dGeomRaySetFirstContact(ode_->ray, 0);  // all hits, front and back faces
  dGeomRaySetBackfaceCull(ode_->ray, 0);
  dGeomRaySetClosestHit(ode_->ray, 0);

  const auto& links = model.hand().links();
  links_.resize(links.size());
  for (std::size_t l = 0; l < links.size(); ++l) {
    for (const hand::Shape& s : links[l].shapes) {
      links_[l].push_back(static_cast<int>(ode_->shapes.size()));
      Ode::ShapeGeoms g;
      g.shape = s;
      g.geom = MakeGeom(s, 0.0);
      g.inflated = MakeGeom(s, 0.0);
      g.obb.half = 0.5 * s.size;
      ode_->shapes.push_back(g);
    }
  }
  SetInflation(model.hand().settings().contact_threshold);
}

Scene::~Scene() = default;

void Scene::SetInflation(double margin) {
  if (margin == margin_) return;
  margin_ = margin;
  for (Ode::ShapeGeoms& g : ode_->shapes) Resize(g.inflated, g.shape, margin);
}

void Scene::PlaceLink(std::size_t link, const Eigen::Isometry3d& X_OL) {
  for (int i : links_[link]) {
    Ode::ShapeGeoms& g = ode_->shapes[static_cast<std::size_t>(i)];
    const Eigen::Isometry3d X_OG = X_OL * g.shape.X_LG;
    SetPose(g.geom, X_OG);
    SetPose(g.inflated, X_OG);
    g.obb.X_OB = X_OG;
  }
}

bool Scene::LinkHitsObject(std::size_t link) {
  for (int i : links_[link]) {
    dGeomID g = ode_->shapes[static_cast<std::size_t>(i)].geom;
    ++queries;
    if (!AabbOverlap(g, ode_->object)) continue;
    MeshQueryLock lock;
    if (dCollide(ode_->object, g, 1 | CONTACTS_UNIMPORTANT, ode_->buffer.data(), sizeof(dContactGeom)) > 0) return true;
  }
  return false;
}

bool Scene::LinksHit(std::size_t a, std::size_t b) {
  for (int i : links_[a]) {
    for (int j : links_[b]) {
      const Ode::ShapeGeoms& sa = ode_->shapes[static_cast<std::size_t>(i)];
      const Ode::ShapeGeoms& sb = ode_->shapes[static_cast<std::size_t>(j)];
      ++queries;
      if (!AabbOverlap(sa.geom, sb.geom)) continue;
      if (sa.shape.type == hand::ShapeType::kBox && sb.shape.type == hand::ShapeType::kBox) {
        if (ObbsOverlap(sa.obb, sb.obb)) return true;
      } else if (dCollide(sa.geom, sb.geom, 1 | CONTACTS_UNIMPORTANT, ode_->buffer.data(), sizeof(dContactGeom)) > 0) {
        return true;
      }
    }
  }
  return false;
}

void Scene::InflatedContacts(std::size_t link, std::vector<RawContact>& out) {
  for (int i : links_[link]) {
    dGeomID g = ode_->shapes[static_cast<std::size_t>(i)].inflated;
    ++queries;
    if (!AabbOverlap(g, ode_->object)) continue;
    int n = 0;
    {
      MeshQueryLock lock;
      n = dCollide(ode_->object, g, kMaxContacts | CONTACTS_UNIMPORTANT, ode_->buffer.data(), sizeof(dContactGeom));
    }
    for (int k = 0; k < n; ++k) {
      const dContactGeom& c = ode_->buffer[static_cast<std::size_t>(k)];
      if (c.side1 < 0 || static_cast<std::uint32_t>(c.side1) >= ode_->triangles) continue;
      out.push_back({Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]), static_cast<std::uint32_t>(c.side1), i});
    }
  }
}

double Scene::Penetration(std::size_t link) {
  double depth = 0.0;
  for (int i : links_[link]) {
    dGeomID g = ode_->shapes[static_cast<std::size_t>(i)].geom;
    ++queries;
    if (!AabbOverlap(g, ode_->object)) continue;
    int n = 0;
    {
      MeshQueryLock lock;
      n = dCollide(ode_->object, g, kMaxContacts, ode_->buffer.data(), sizeof(dContactGeom));
    }
    for (int k = 0; k < n; ++k) depth = std::max(depth, static_cast<double>(ode_->buffer[static_cast<std::size_t>(k)].depth));
  }
  return depth;
}

bool Scene::Inside(const Eigen::Vector3d& p_O) {
  // A direction no procedural or scanned mesh lines up with, so edges and vertices are
  // (almost) never hit; hits at the same distance (a shared edge) count once.
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5773079, 0.5214363, 0.6283281).normalized();
  dGeomRaySet(ode_->ray, p_O.x(), p_O.y(), p_O.z(), dir.x(), dir.y(), dir.z());
  ++queries;
  int n = 0;
  {
    MeshQueryLock lock;
    n = dCollide(ode_->object, ode_->ray, kMaxContacts, ode_->buffer.data(), sizeof(dContactGeom));
  }
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = ode_->buffer[static_cast<std::size_t>(k)].depth;
  std::sort(t.begin(), t.end());
  int distinct = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (k == 0 || t[k] - t[k - 1] > 1e-9) ++distinct;
  return distinct % 2 == 1;
}

void Scene::ClosestPair(const RawContact& contact, const Eigen::Vector3d& a_O, const Eigen::Vector3d& b_O,
                        const Eigen::Vector3d& c_O, Eigen::Vector3d& p_O, Eigen::Vector3d& q_O) const {
  const Ode::ShapeGeoms& g = ode_->shapes[static_cast<std::size_t>(contact.shape)];
  const Eigen::Isometry3d& X_OG = g.obb.X_OB;
  const Eigen::Isometry3d X_GO = X_OG.inverse();
  const Eigen::Vector3d a = X_GO * a_O, b = X_GO * b_O, c = X_GO * c_O;
  Eigen::Vector3d p = a, q = a;
  switch (g.shape.type) {
    case hand::ShapeType::kBox:
      ClosestTriangleBox(a, b, c, g.obb.half, p, q);
      break;
    case hand::ShapeType::kSphere: {
      p = ClosestOnTriangle(Eigen::Vector3d::Zero(), a, b, c);
      const double d = p.norm();
      q = d > g.shape.radius ? Eigen::Vector3d(p * (g.shape.radius / d)) : p;
      break;
    }
    case hand::ShapeType::kCylinder: {
      // Alternating projections from ODE's point converge to the closest points of two
      // convex sets; nearly parallel ones creep, but are within the threshold all along.
      const double half = 0.5 * g.shape.length, r = g.shape.radius;
      const auto on_cylinder = [&](Eigen::Vector3d x) {
        x.z() = std::clamp(x.z(), -half, half);
        const double rho = x.head<2>().norm();
        if (rho > r) x.head<2>() *= r / rho;
        return x;
      };
      p = ClosestOnTriangle(X_GO * contact.p_O, a, b, c);
      q = on_cylinder(p);
      for (int it = 0; it < 64; ++it) {
        const Eigen::Vector3d p2 = ClosestOnTriangle(q, a, b, c), q2 = on_cylinder(p2);
        const bool settled = (p2 - p).squaredNorm() <= 1e-20 && (q2 - q).squaredNorm() <= 1e-20;
        p = p2;
        q = q2;
        if (settled) break;
      }
      break;
    }
  }
  p_O = X_OG * p;
  q_O = X_OG * q;
}

void Scene::ShapeBoxes(std::size_t link, std::vector<OrientedBox>& out) const {
  for (int i : links_[link]) {
    const Ode::ShapeGeoms& g = ode_->shapes[static_cast<std::size_t>(i)];
    out.push_back({g.obb.X_OB.translation(), g.obb.X_OB.linear(), g.shape.BoundingHalfExtents()});
  }
}

void Scene::ShapeCentres(std::size_t link, std::vector<Eigen::Vector3d>& out) const {
  for (int i : links_[link]) {
    const dReal* p = dGeomGetPosition(ode_->shapes[static_cast<std::size_t>(i)].geom);
    out.emplace_back(p[0], p[1], p[2]);
  }
}

}  // namespace dtgrasp::sim::internal
