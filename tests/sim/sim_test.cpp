#include "sim/sim.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <thread>

#include <gtest/gtest.h>

#include "fixture/eval_result.h"
#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/topology.h"
#include "objects/procedural.h"

namespace dtgrasp::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPalmFace = 0.0;  // the Barrett palm's face is the plane z_H = 0
const Eigen::Vector3d kX = Eigen::Vector3d::UnitX(), kY = Eigen::Vector3d::UnitY(), kZ = Eigen::Vector3d::UnitZ();

std::shared_ptr<const hand::HandModel> Barrett() {
  static const auto hand =
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  return hand;
}

// The hand pose with approach z_H and x_H given in O, the palm frame's origin at p.
Eigen::Isometry3d HandPose(const Eigen::Vector3d& z_H, const Eigen::Vector3d& x_H, const Eigen::Vector3d& p_OH) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x_H;
  X.linear().col(1) = z_H.cross(x_H);
  X.linear().col(2) = z_H;
  X.translation() = p_OH;
  return X;
}

// Signed distance functions of the ideal solids (the meshes are inscribed in them, by
// less than 0.02 mm at the default resolutions).
using Sdf = std::function<double(const Eigen::Vector3d&)>;
Sdf SphereSdf(double r) {
  return [r](const Eigen::Vector3d& p) { return p.norm() - r; };
}
Sdf CylinderSdf(double r, double h) {  // axis z, centred
  return [r, h](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q(std::hypot(p.x(), p.y()) - r, std::abs(p.z()) - 0.5 * h);
    return std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm();
  };
}
Sdf BoxSdf(const Eigen::Vector3d& size) {
  return [size](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - 0.5 * size;
    return std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm();
  };
}

// Deepest point of any link box inside the ideal solid, sampled on the boxes' faces at
// 0.5 mm: an independent check of ODE's "no overlap".
double AnalyticPenetration(const hand::HandModel& hand, const Eigen::Isometry3d& X_OH,
                           const std::vector<double>& joint_values, const Sdf& sdf) {
  std::vector<Eigen::Isometry3d> X_HL;
  hand.ForwardKinematics(joint_values, X_HL);
  double depth = 0.0;
  for (std::size_t l = 0; l < hand.links().size(); ++l) {
    for (const hand::Shape& s : hand.links()[l].shapes) {
      if (s.type != hand::ShapeType::kBox) continue;
      const Eigen::Isometry3d X_OG = X_OH * X_HL[l] * s.X_LG;
      const Eigen::Vector3d half = 0.5 * s.size;
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int nu = static_cast<int>(std::ceil(s.size[u] / 0.0005)), nv = static_cast<int>(std::ceil(s.size[v] / 0.0005));
        for (double side : {-1.0, 1.0})
          for (int i = 0; i <= nu; ++i)
            for (int j = 0; j <= nv; ++j) {
              Eigen::Vector3d p_G;
              p_G[axis] = side * half[axis];
              p_G[u] = -half[u] + s.size[u] * i / nu;
              p_G[v] = -half[v] + s.size[v] * j / nv;
              depth = std::max(depth, -sdf(X_OG * p_G));
            }
      }
    }
  }
  return depth;
}

// The deepest a link may be inside the object at the end: a link stops when it comes
// within the contact threshold of the surface (the bisection ends at half of it), so
// neither ODE's overlap nor the depth into the ideal solid (the mesh is inscribed in it
// by less than 0.02 mm) may reach the threshold.
double PenetrationTolerance(const hand::HandModel& hand) { return hand.settings().contact_threshold; }

using testing::ExpectBitwiseEqual;

// One procedural object, a start pose, what must hold.
struct Case {
  const char* name;
  std::function<geometry::TriangleMesh()> make;
  Sdf sdf;
  Eigen::Isometry3d X_OH;
  double spread;
};

// The hand starts with its palm face 30 mm from the object, approaching along -x_O
// (cylinder, sphere) or -z_O (box), the thumb (-y_H) across the cylinder's axis.
Case CylinderCase() {
  return {"cylinder", [] { return objects::MakeObject("cylinder"); }, CylinderSdf(0.035, 0.12),
          HandPose(-kX, kZ, Eigen::Vector3d(0.035 + kPalmFace + 0.03, 0, 0)), 0.0};
}
Case SphereCase() {
  return {"sphere", [] { return objects::MakeObject("sphere"); }, SphereSdf(0.04),
          HandPose(-kX, kZ, Eigen::Vector3d(0.04 + kPalmFace + 0.03, 0, 0)), 60 * kDeg};
}
Case BoxCase() {  // onto the 6 x 9 cm face, the fingers across the 6 cm side
  return {"box", [] { return objects::MakeObject("box"); }, BoxSdf({0.06, 0.09, 0.14}),
          HandPose(-kZ, kY, Eigen::Vector3d(0, 0, 0.07 + kPalmFace + 0.03)), 0.0};
}
// A slab 23 cm long and 1.5 cm thick under the open hand, the fingers along its length:
// the proximal links' inner faces (14 mm above the palm face when open) land on its top
// first, and the distal links, out past its ends, close on over its end edges and hook
// under them. The hook is a narrow window: below 21.5 cm the distal links pass the ends,
// above 23.5 cm they land on the top; between 22.2 and 22.5 cm the grasp is not force
// closure.
Case WideBoxCase() {
  return {"wide box", [] { return objects::MakeBox(0.23, 0.09, 0.015); }, BoxSdf({0.23, 0.09, 0.015}),
          HandPose(-kZ, kY, Eigen::Vector3d(0, 0, 0.0075 + kPalmFace + 0.095)), 0.0};
}

struct Outcome {
  EvalResult result;
  double ode_penetration, analytic_penetration;
};

Outcome Simulate(const Case& c, const SimModel& model, SimData& data) {
  EvalRequest req;
  req.X_OH = c.X_OH;
  req.spread = c.spread;
  Outcome o;
  o.result = Evaluate(model, data, req);
  o.ode_penetration = MaxPenetration(model, data, o.result.X_OH, o.result.joint_values);
  o.analytic_penetration = AnalyticPenetration(model.hand(), o.result.X_OH, o.result.joint_values, c.sdf);
  return o;
}

std::vector<int> ContactsPerFinger(const SimModel& model, const EvalResult& r) {
  std::vector<int> n(model.hand().fingers().size(), 0);
  for (const Contact& c : r.contacts) {
    const int f = model.hand().finger_of_link()[static_cast<std::size_t>(c.link)];
    if (f >= 0) ++n[static_cast<std::size_t>(f)];
  }
  return n;
}

void ExpectLimitsRespected(const hand::HandModel& hand, const EvalResult& r) {
  ASSERT_EQ(r.joint_values.size(), hand.joints().size());
  for (std::size_t j = 0; j < hand.joints().size(); ++j) {
    EXPECT_GE(r.joint_values[j], hand.joints()[j].lower) << hand.joints()[j].name;
    EXPECT_LE(r.joint_values[j], hand.joints()[j].upper) << hand.joints()[j].name;
  }
  for (std::size_t f = 0; f < hand.fingers().size(); ++f) {
    EXPECT_GE(r.fingers[f].value, hand.fingers()[f].lower);
    EXPECT_LE(r.fingers[f].value, hand.fingers()[f].upper);
  }
}

// A grasp: every finger closed on the object, contacts on each, no penetration, the
// contacts on the surface with outward normals, force closure.
void ExpectGrasp(const Case& c, int* total_contacts = nullptr, double* epsilon = nullptr) {
  SCOPED_TRACE(c.name);
  SimModel model(Barrett(), c.make());
  SimData data(model);
  const Outcome o = Simulate(c, model, data);
  const EvalResult& r = o.result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  // The palm face started 30 mm away; the approach stops within 0.1 mm of contact.
  EXPECT_GT(r.approach_distance, 0.0299);
  EXPECT_LE(r.approach_distance, 0.0300 + 1e-12);
  const std::vector<int> per_finger = ContactsPerFinger(model, r);
  for (std::size_t f = 0; f < r.fingers.size(); ++f) {
    EXPECT_TRUE(r.fingers[f].touched_object) << "finger " << f;
    EXPECT_EQ(r.fingers[f].stop, FingerStop::kContact) << "finger " << f;
    EXPECT_GE(per_finger[f], 1) << "finger " << f;
  }
  EXPECT_LT(o.ode_penetration, PenetrationTolerance(model.hand()));
  EXPECT_LT(o.analytic_penetration, PenetrationTolerance(model.hand()));
  ExpectLimitsRespected(model.hand(), r);
  for (const Contact& k : r.contacts) {
    EXPECT_NEAR(c.sdf(k.p_OC), 0.0, 1e-4) << k.link_name;          // on the surface
    EXPECT_NEAR(k.nhat_OC.norm(), 1.0, 1e-12);
    const double h = 1e-4;                                           // outward: sdf grows along it
    EXPECT_GT(c.sdf(k.p_OC + h * k.nhat_OC) - c.sdf(k.p_OC - h * k.nhat_OC), 0.9 * h) << k.link_name;
    EXPECT_EQ(k.link_name, model.hand().links()[static_cast<std::size_t>(k.link)].name);
  }
  // Every contact's link is within the contact threshold: grown by it, the link overlaps.
  ASSERT_TRUE(r.quality_computed);
  EXPECT_TRUE(r.force_closure);
  EXPECT_GT(r.epsilon, 0.0);
  EXPECT_EQ(r.quality_status, quality::QualityStatus::kForceClosure);
  std::printf("[ %s ] contacts %zu (per finger %d %d %d), eps %.4f, penetration ODE %.2g mm, analytic %.2g mm, "
              "steps approach %d+%d close %d+%d, queries %ld\n",
              c.name, r.contacts.size(), per_finger[0], per_finger[1], per_finger[2], r.epsilon,
              1e3 * o.ode_penetration, 1e3 * o.analytic_penetration, r.steps.approach, r.steps.approach_bisection,
              r.steps.close, r.steps.close_bisection, r.steps.collision_queries);
  if (total_contacts) *total_contacts = static_cast<int>(r.contacts.size());
  if (epsilon) *epsilon = r.epsilon;
}

TEST(SimTest, PreshapesAreFreeOfSelfCollision) {
  SimModel model(Barrett(), objects::MakeObject("sphere"));
  SimData data(model);
  for (int deg = 0; deg <= 180; deg += 10) {
    const hand::HandState s = model.hand().MakeState(deg * kDeg);
    EXPECT_TRUE(SelfCollisions(model, data, s.joint_values).empty()) << "spread " << deg;
  }
}

TEST(SimTest, CylinderFromTheSideClosesAllFingers) { ExpectGrasp(CylinderCase()); }
TEST(SimTest, SphereClosesAllFingers) { ExpectGrasp(SphereCase()); }
TEST(SimTest, BoxAlongAFaceNormalClosesAllFingers) { ExpectGrasp(BoxCase()); }

// How far a contact's normal may lean from the radial on the test sphere (r 4 cm). A contact
// is where a link's shape comes within the contact threshold t of a triangle, its normal
// the direction between their closest points (GraspIt!'s): a flat link face tangent to the
// sphere has such points up to acos(1 - t / r) around it from where it touches (5.7 deg
// at 0.2 mm), each with the face's normal; the facets add their own half degree or so.
double SphereContactLean(const SimModel& model) {
  return std::acos(1.0 - model.hand().settings().contact_threshold / 0.04) + 1.0 * kDeg;
}

TEST(SimTest, APalmFlatOnTheBoxsTopHasItsNormalAlsoAtTheEdges) {
  // The palm lies on the box's 6 x 9 cm top and reaches past its edges. Where it touches an
  // edge, the triangle of the side face gives the same closest points as the top's, with a
  // direction at 90 deg to its own normal; the contact there is the top's, normal +z.
  const Case c = BoxCase();
  SimModel model(Barrett(), c.make());
  SimData data(model);
  const EvalResult r = Simulate(c, model, data).result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  int palm = 0, at_edges = 0;
  for (const Contact& k : r.contacts) {
    if (k.link_name != "palm") continue;
    ++palm;
    at_edges += std::abs(std::abs(k.p_OC.x()) - 0.03) < 1e-6 || std::abs(std::abs(k.p_OC.y()) - 0.045) < 1e-6;
    EXPECT_GT(k.nhat_OC.z(), 1.0 - 1e-9) << k.p_OC.transpose() << " n " << k.nhat_OC.transpose();
  }
  EXPECT_GT(palm, 0);
  EXPECT_GT(at_edges, 0);
}

TEST(SimTest, ContactsOnTheSphereLieOnItWithRadialNormals) {
  const Case c = SphereCase();
  SimModel model(Barrett(), c.make());
  SimData data(model);
  const EvalResult r = Simulate(c, model, data).result;
  ASSERT_FALSE(r.contacts.empty());
  const double lean = SphereContactLean(model);
  for (const Contact& k : r.contacts) {
    EXPECT_LE(k.p_OC.norm(), 0.04 + 1e-9);
    EXPECT_GT(k.p_OC.norm(), 0.04 - 5e-5);
    EXPECT_GT(k.nhat_OC.dot(k.p_OC.normalized()), std::cos(lean));
  }
}

TEST(SimTest, ASphereWithFacesWoundInwardGivesOutwardNormalsAndTheSameGrasp) {
  // Every third triangle flipped in the file: the model re-orients the winding, so the
  // grasp is the same and every contact normal still points out of the sphere.
  const Case c = SphereCase();
  geometry::TriangleMesh mixed = c.make();
  for (std::size_t t = 0; t < mixed.triangles.size(); t += 3) std::swap(mixed.triangles[t][1], mixed.triangles[t][2]);
  SimModel clean_model(Barrett(), c.make()), mixed_model(Barrett(), mixed);
  SimData clean_data(clean_model), mixed_data(mixed_model);
  const EvalResult clean = Simulate(c, clean_model, clean_data).result;
  const EvalResult r = Simulate(c, mixed_model, mixed_data).result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  ASSERT_FALSE(r.contacts.empty());
  for (const Contact& k : r.contacts) EXPECT_GT(k.nhat_OC.dot(k.p_OC.normalized()), std::cos(SphereContactLean(mixed_model)));
  EXPECT_TRUE(r.force_closure);
  EXPECT_NEAR(r.epsilon, clean.epsilon, 1e-9);
}

TEST(SimTest, BreakawayProximalStopsDistalClosesOn) {
  const Case c = WideBoxCase();
  SimModel model(Barrett(), c.make());
  SimData data(model);
  const Outcome o = Simulate(c, model, data);
  const EvalResult& r = o.result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  const hand::HandModel& hand = model.hand();
  for (std::size_t f = 0; f < 3; ++f) {
    SCOPED_TRACE("finger " + std::to_string(f));
    EXPECT_TRUE(r.fingers[f].broke_away);
    EXPECT_EQ(r.fingers[f].stop, FingerStop::kContact);
    const hand::Dof& dof = hand.fingers()[f];
    const int prox = dof.joints[0].joint, dist = dof.joints[1].joint;
    const int prox_link = hand.joints()[static_cast<std::size_t>(prox)].child_link;
    const int dist_link = hand.joints()[static_cast<std::size_t>(dist)].child_link;
    int on_prox = 0, on_dist = 0;
    for (const Contact& k : r.contacts) {
      on_prox += k.link == prox_link;
      on_dist += k.link == dist_link;
    }
    EXPECT_GE(on_prox, 1);
    EXPECT_GE(on_dist, 1);
    // The distal kept closing after the proximal stopped: it is past its coupled value.
    EXPECT_GT(r.joint_values[static_cast<std::size_t>(dist)],
              dof.joints[1].ratio * r.joint_values[static_cast<std::size_t>(prox)] + 0.01);
    EXPECT_NEAR(r.joint_values[static_cast<std::size_t>(dist)], dof.joints[1].ratio * r.fingers[f].value, 1e-12);
  }
  EXPECT_LT(o.ode_penetration, PenetrationTolerance(hand));
  EXPECT_LT(o.analytic_penetration, PenetrationTolerance(hand));
  ExpectLimitsRespected(hand, r);
  EXPECT_TRUE(r.force_closure);
}

TEST(SimTest, FingersClosingPastAThinRodStopOnTheHandItself) {
  // The palm lands on the end of a 1 cm rod; the fingers close past it and stop on each
  // other or the palm, never overlapping, within their limits.
  SimModel model(Barrett(), objects::MakeCylinder(0.005, 0.1, 32));
  SimData data(model);
  for (double spread : {0.0, 60 * kDeg, 180 * kDeg}) {
    SCOPED_TRACE("spread " + std::to_string(spread));
    EvalRequest req;
    req.X_OH = HandPose(-kZ, kX, Eigen::Vector3d(0, 0, 0.05 + kPalmFace + 0.01));
    req.spread = spread;
    const EvalResult r = Evaluate(model, data, req);
    ASSERT_EQ(r.status, EvalStatus::kGrasped);
    for (auto [a, b] : SelfCollisions(model, data, r.joint_values))
      ADD_FAILURE() << model.hand().links()[a].name << " overlaps " << model.hand().links()[b].name;
    EXPECT_EQ(MaxPenetration(model, data, r.X_OH, r.joint_values), 0.0);
    ExpectLimitsRespected(model.hand(), r);
    for (const FingerOutcome& f : r.fingers) EXPECT_NE(f.stop, FingerStop::kNotMoved);
    std::printf("[ rod, spread %3.0f deg ] fingers at %.1f %.1f %.1f deg (%s %s %s), %zu contacts\n", spread / kDeg,
                r.fingers[0].value / kDeg, r.fingers[1].value / kDeg, r.fingers[2].value / kDeg,
                std::string(ToString(r.fingers[0].stop)).c_str(), std::string(ToString(r.fingers[1].stop)).c_str(),
                std::string(ToString(r.fingers[2].stop)).c_str(), r.contacts.size());
  }
}

TEST(SimTest, StopsWithinHalfTheThresholdOfContact) {
  const Case c = BoxCase();
  SimModel model(Barrett(), c.make());
  SimData data(model);
  const EvalResult r = Simulate(c, model, data).result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  // The hand 0.1 mm further along the approach, fingers at the preshape: it overlaps.
  const hand::HandState pre = model.hand().MakeState(c.spread);
  Eigen::Isometry3d X = c.X_OH;
  X.translate((r.approach_distance + 0.0001) * kZ);
  EXPECT_GT(MaxPenetration(model, data, X, pre.joint_values), 0.0);
  // Each finger's distal joint 0.2 mm further (at ~65 mm from its axis): it overlaps.
  for (std::size_t f = 0; f < 3; ++f) {
    std::vector<double> q = r.joint_values;
    q[static_cast<std::size_t>(model.hand().fingers()[f].joints[1].joint)] += 0.003;
    EXPECT_GT(MaxPenetration(model, data, r.X_OH, q), 0.0) << "finger " << f;
  }
}

TEST(SimTest, ApproachAwayFromTheObjectMisses) {
  SimModel model(Barrett(), objects::MakeObject("cylinder"));
  SimData data(model);
  EvalRequest req;
  req.X_OH = HandPose(kX, kZ, Eigen::Vector3d(0.2, 0, 0));  // palm facing away
  const EvalResult r = Evaluate(model, data, req);
  EXPECT_EQ(r.status, EvalStatus::kMissed);
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_FALSE(r.quality_computed);
  EXPECT_FALSE(r.force_closure);
  EXPECT_DOUBLE_EQ(r.approach_distance, model.hand().settings().max_travel);
  EXPECT_TRUE(r.X_OH.translation().isApprox(Eigen::Vector3d(0.2 + 0.15, 0, 0)));
  for (const FingerOutcome& f : r.fingers) EXPECT_EQ(f.stop, FingerStop::kNotMoved);
  // Passing beside it: also missed.
  req.X_OH = HandPose(-kX, kZ, Eigen::Vector3d(0.1, 0.25, 0));
  EXPECT_EQ(Evaluate(model, data, req).status, EvalStatus::kMissed);
  // A shorter max travel that ends before the object: missed. (At the case's spread 0 the
  // fingers lie beside the cylinder; at 60 deg the open proximal links, 14 mm proud of the
  // palm face, would reach it.)
  req.X_OH = CylinderCase().X_OH;
  req.spread = CylinderCase().spread;
  req.max_travel = 0.02;
  EXPECT_EQ(Evaluate(model, data, req).status, EvalStatus::kMissed);
}

TEST(SimTest, StartInsideIsStartInCollision) {
  {
    SimModel model(Barrett(), objects::MakeObject("sphere"));
    SimData data(model);
    EvalRequest req;
    req.X_OH = HandPose(-kX, kZ, Eigen::Vector3d(0.01, 0, 0));  // palm through the sphere
    const EvalResult r = Evaluate(model, data, req);
    EXPECT_EQ(r.status, EvalStatus::kStartInCollision);
    EXPECT_TRUE(r.contacts.empty());
    EXPECT_TRUE(r.X_OH.isApprox(req.X_OH));
  }
  {
    // The whole hand inside a 50 cm box: no triangle overlaps, the ray parity tells.
    SimModel model(Barrett(), objects::MakeBox(0.5, 0.5, 0.5));
    SimData data(model);
    ASSERT_TRUE(model.watertight());
    EvalRequest req;
    EXPECT_EQ(MaxPenetration(model, data, req.X_OH, model.hand().MakeState(60 * kDeg).joint_values), 0.0);
    EXPECT_EQ(Evaluate(model, data, req).status, EvalStatus::kStartInCollision);
  }
}

TEST(SimTest, InsideOutMeshGivesOutwardNormals) {
  geometry::TriangleMesh mesh = objects::MakeObject("sphere");
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  SimModel model(Barrett(), mesh);
  SimData data(model);
  const Case c = SphereCase();
  const EvalResult r = Simulate(c, model, data).result;
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  ASSERT_FALSE(r.contacts.empty());
  for (const Contact& k : r.contacts) EXPECT_GT(k.nhat_OC.dot(k.p_OC), 0.0);
  EXPECT_TRUE(r.force_closure);
}

TEST(SimTest, AClosedRodWoundInsideOutAlongTheDiagonalGivesOutwardNormals) {
  // 1 cm x 1 cm x 20 cm along (1, 1, 1): it fills about 1% of its bounding box, so only
  // the sign of its (closed) volume says it is inside out. The hand comes at its middle.
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(kZ, Eigen::Vector3d(1, 1, 1)).toRotationMatrix();
  geometry::TriangleMesh rod = objects::MakeBox(0.01, 0.01, 0.2, 4);
  for (auto& v : rod.vertices) v = R * v;
  for (auto& t : rod.triangles) std::swap(t[1], t[2]);
  SimModel model(Barrett(), rod);
  SimData data(model);
  EvalRequest req;
  req.X_OH = Eigen::Isometry3d(R) * HandPose(-kX, kZ, Eigen::Vector3d(0.005 + kPalmFace + 0.02, 0, 0));
  req.spread = 0.0;
  const EvalResult r = Evaluate(model, data, req);
  // The palm lands on the rod's edge; the fingers, whose proximal links stand 14 mm proud
  // of the palm, close over the 1 cm rod onto each other. The palm's contacts are reported
  // (the palm alone, on a 90 deg edge with μ = 1, is on the boundary of force closure, so
  // the status is not what this test is about).
  ASSERT_NE(r.status, EvalStatus::kStartInCollision);
  ASSERT_FALSE(r.contacts.empty());
  const Eigen::Vector3d u = R * kZ;
  for (const Contact& k : r.contacts) {  // away from the rod's axis
    const Eigen::Vector3d radial = k.p_OC - k.p_OC.dot(u) * u;
    EXPECT_GT(k.nhat_OC.dot(radial), 0.0) << k.link_name;
  }
}

TEST(SimTest, ACavityKeepsTheCentreOfMassTheFileHas) {
  // A ball with an off-centre hollow, wound correctly (the hollow's normals point into
  // it): the model must not turn the hollow outward, or ε's torque origin moves.
  geometry::TriangleMesh ball = objects::MakeSphere(0.05, 3);
  geometry::TriangleMesh hollow = objects::MakeSphere(0.03, 3);
  for (auto& v : hollow.vertices) v.x() += 0.01;
  for (auto& t : hollow.triangles) std::swap(t[1], t[2]);
  geometry::Append(ball, hollow);
  const geometry::MassProperties file = geometry::ComputeMassProperties(ball, geometry::AnalyzeTopology(ball));
  ASSERT_LT(file.p_OCm.x(), -0.002);
  SimModel model(Barrett(), ball);
  EXPECT_EQ(model.p_OCm(), file.p_OCm);
  EXPECT_EQ(model.max_radius(), file.max_radius);
}

TEST(SimTest, TheLinkedOdeRunsMeshQueriesInParallel) {
#ifdef DTGRASP_SYSTEM_ODE
  GTEST_SKIP() << "built with Debian's libode (DTGRASP_SYSTEM_ODE): mesh queries are serialised";
#else
  // scripts/build-ode's ODE has thread-local collider caches; without them threads
  // would share one cache and the queries must stay behind the mutex.
  EXPECT_TRUE(MeshQueriesRunInParallel());
#endif
}

TEST(SimTest, DeterministicRepeatedAndAcrossThreads) {
  const Case c = CylinderCase();
  const SimModel model(Barrett(), c.make());
  EvalRequest req;
  req.X_OH = c.X_OH;
  req.spread = c.spread;
  SimData data(model);
  const EvalResult first = Evaluate(model, data, req);
  ASSERT_EQ(first.status, EvalStatus::kGrasped);
  // Another request in between must not change the next answer.
  EvalRequest other = req;
  other.X_OH = SphereCase().X_OH;
  Evaluate(model, data, other);
  ExpectBitwiseEqual(first, Evaluate(model, data, req));
  // Fresh data, and two threads at once, each with its own SimData.
  SimData fresh(model);
  ExpectBitwiseEqual(first, Evaluate(model, fresh, req));
  EvalResult results[2];
  std::thread threads[2];
  for (int t = 0; t < 2; ++t)
    threads[t] = std::thread([&, t] {
      SimData d(model);
      for (int k = 0; k < 3; ++k) results[t] = Evaluate(model, d, k == 1 ? other : req);
    });
  for (auto& t : threads) t.join();
  ExpectBitwiseEqual(first, results[0]);
  ExpectBitwiseEqual(first, results[1]);
}

// Poses all around the object, as the planner makes them (the palm 2 cm outside the
// bounding sphere, facing its centre, three thumb directions each).
std::vector<Eigen::Isometry3d> PosesAround(const geometry::TriangleMesh& mesh, int directions) {
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const double radius = 0.5 * box.diagonal().norm();
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < directions; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / directions, phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d d(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d x = (-d).cross(Eigen::Vector3d::Unit(a));
      if (x.norm() < 0.2) continue;
      poses.push_back(HandPose(-d, x.normalized(), box.center() + d * (radius + 0.02 + kPalmFace)));
    }
  }
  return poses;
}

TEST(SimTest, DeterministicUnderConcurrentLoad) {
  const SimModel model(Barrett(), objects::MakeObject("mug"));
  const std::vector<Eigen::Isometry3d> poses = PosesAround(model.mesh(), 10);
  std::vector<EvalResult> reference(poses.size());
  {
    SimData data(model);
    EvalRequest req;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      req.X_OH = poses[i];
      reference[i] = Evaluate(model, data, req);
    }
  }
  // Two threads at once over the same poses, in opposite orders.
  std::vector<EvalResult> results[2];
  std::thread threads[2];
  for (int t = 0; t < 2; ++t)
    threads[t] = std::thread([&, t] {
      SimData data(model);
      EvalRequest req;
      results[t].resize(poses.size());
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const std::size_t i = t == 0 ? k : poses.size() - 1 - k;
        req.X_OH = poses[i];
        results[t][i] = Evaluate(model, data, req);
      }
    });
  for (auto& t : threads) t.join();
  int grasped = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    SCOPED_TRACE("pose " + std::to_string(i));
    grasped += reference[i].status == EvalStatus::kGrasped;
    ExpectBitwiseEqual(reference[i], results[0][i]);
    ExpectBitwiseEqual(reference[i], results[1][i]);
  }
  EXPECT_GT(grasped, static_cast<int>(poses.size()) / 2);
}

TEST(SimTest, BadRequestsThrow) {
  SimModel model(Barrett(), objects::MakeObject("sphere"));
  SimData data(model);
  EvalRequest req;
  req.X_OH = SphereCase().X_OH;
  {
    EvalRequest r = req;
    r.X_OH.matrix()(0, 3) = std::nan("");
    DTGRASP_EXPECT_THROWS_MESSAGE(Evaluate(model, data, r), std::invalid_argument, "X_OH: not finite");
  }
  {
    EvalRequest r = req;
    r.X_OH.linear() *= 1.1;
    DTGRASP_EXPECT_THROWS_MESSAGE(Evaluate(model, data, r), std::invalid_argument, "not a rigid transform");
  }
  const auto bad = [&](auto set, const char* what) {
    EvalRequest r = req;
    set(r);
    DTGRASP_EXPECT_THROWS_MESSAGE(Evaluate(model, data, r), std::invalid_argument, what);
  };
  bad([](EvalRequest& r) { r.spread = 4.0; }, "EvalRequest.spread: 4");
  bad([](EvalRequest& r) { r.mu = -1; }, "EvalRequest.mu");
  bad([](EvalRequest& r) { r.contact_threshold = 0.01; }, "EvalRequest.contact_threshold");
  bad([](EvalRequest& r) { r.contact_threshold = 0.0; }, "EvalRequest.contact_threshold");
  bad([](EvalRequest& r) { r.max_travel = -1; }, "EvalRequest.max_travel");
  bad([](EvalRequest& r) { r.approach_step = 0.0095; }, "EvalRequest.approach_step");  // half the thinnest: too big
  bad([](EvalRequest& r) { r.close_step = 0.5; }, "EvalRequest.close_step");
  // Steps that would never end (q + step == q) or take ~1e8 rounds.
  bad([](EvalRequest& r) { r.close_step = 1e-300; }, "EvalRequest.close_step");
  bad([](EvalRequest& r) { r.approach_step = 1e-300; }, "EvalRequest.approach_step");
  // 0.1 rad moves the Barrett's fingertip ~15 mm: more than half its 19 mm thinnest link,
  // so a link could jump wholly inside the mesh unseen.
  bad([](EvalRequest& r) { r.close_step = 0.1; }, "EvalRequest.close_step");
  bad([](EvalRequest& r) { r.merge_distance = -0.001; }, "EvalRequest.merge_distance");
  SimModel other(Barrett(), objects::MakeObject("box"));
  DTGRASP_EXPECT_THROWS_MESSAGE(Evaluate(other, data, req), std::invalid_argument, "another SimModel");
  DTGRASP_EXPECT_THROWS_MESSAGE(SimModel(nullptr, objects::MakeObject("box")), std::invalid_argument, "no hand");
  geometry::TriangleMesh broken = objects::MakeObject("box");
  broken.triangles[0][0] = 1u << 30;
  EXPECT_THROW(SimModel(Barrett(), broken), geometry::MeshError);
}

TEST(SimTest, RequestSettingsChangeTheSimulation) {
  const Case c = SphereCase();
  SimModel model(Barrett(), c.make());
  SimData data(model);
  EvalRequest req;
  req.X_OH = c.X_OH;
  const EvalResult preset = Evaluate(model, data, req);  // spread unset: the 60 deg preset
  req.spread = 60 * kDeg;
  ExpectBitwiseEqual(preset, Evaluate(model, data, req));
  // Spread held while closing.
  const int s1 = model.hand().FindJoint("f1_spread");
  EXPECT_DOUBLE_EQ(preset.joint_values[static_cast<std::size_t>(s1)], 60 * kDeg);
  // No merging: more contacts; no quality: none computed.
  req.merge_distance = 0.0;
  req.compute_quality = false;
  const EvalResult raw = Evaluate(model, data, req);
  EXPECT_GT(raw.contacts.size(), preset.contacts.size());
  EXPECT_FALSE(raw.quality_computed);
  // The volume on request.
  req = EvalRequest();
  req.X_OH = c.X_OH;
  req.compute_volume = true;
  const EvalResult vol = Evaluate(model, data, req);
  ASSERT_TRUE(vol.volume.has_value());
  EXPECT_GT(*vol.volume, 0.0);
  EXPECT_DOUBLE_EQ(vol.epsilon, preset.epsilon);
  // The qhull reference agrees with the fast ε on the simulated contacts.
  req.compute_volume = false;
  req.quality_method = quality::Method::kQhull;
  EXPECT_NEAR(Evaluate(model, data, req).epsilon, preset.epsilon, 1e-9);
}


// --- the Franka Hand: parallel jaws closing by translation ---------------------------------

std::shared_ptr<const hand::HandModel> Franka() {
  static const auto hand =
      std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("franka")));
  return hand;
}

// The gripper above the object, approaching along -z_O, its jaws closing along `jaws_O`.
Eigen::Isometry3d FromAbove(const Eigen::Vector3d& jaws_O, double height) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z_H = -Eigen::Vector3d::UnitZ(), y_H = jaws_O.normalized();
  X.linear().col(0) = y_H.cross(z_H);
  X.linear().col(1) = y_H;
  X.linear().col(2) = z_H;
  X.translation() = Eigen::Vector3d(0, 0, height);
  return X;
}

struct JawCase {
  std::string object;
  Eigen::Vector3d jaws_O;
  double half_width;  // of the object across the jaws, m
};

class GripperTest : public ::testing::TestWithParam<JawCase> {};

TEST_P(GripperTest, BothJawsCloseOnTheSurfaceInForceClosure) {
  const JawCase& c = GetParam();
  const SimModel model(Franka(), objects::MakeObject(c.object));
  SimData data(model);
  EvalRequest req;
  req.X_OH = FromAbove(c.jaws_O, 0.25);
  req.mu = 1.0;
  const EvalResult r = Evaluate(model, data, req);
  ASSERT_EQ(r.status, EvalStatus::kGrasped);
  ASSERT_EQ(r.fingers.size(), 2u);
  EXPECT_EQ(r.fingers[0].stop, FingerStop::kContact);
  EXPECT_EQ(r.fingers[1].stop, FingerStop::kContact);
  // The palm came down on the top and the jaws stand where the sides are: each jaw's
  // joint at the half width less the tip's inner face offset (7.58 - 7.6 mm = -0.02 mm),
  // within the contact threshold and the bisection's tolerance.
  const hand::HandModel& h = model.hand();
  for (const char* j : {"finger_joint1", "finger_joint2"}) {
    const double q = r.joint_values[static_cast<std::size_t>(h.FindJoint(j))];
    EXPECT_NEAR(q, c.half_width + 0.00002, 0.0004) << j;
  }
  int left = 0, right = 0;
  const int l = h.FindLink("leftfinger"), rl = h.FindLink("rightfinger");
  for (const Contact& k : r.contacts) {
    // On the surface: across the jaws at the half width (the cylinder's side too, where
    // the flat jaw touches it along its line).
    if (k.link == l || k.link == rl) {
      EXPECT_NEAR(std::abs(k.p_OC.dot(c.jaws_O)), c.half_width, 0.001) << k.link_name;
      (k.link == l ? left : right)++;
    }
  }
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  EXPECT_TRUE(r.force_closure);
  EXPECT_GT(r.epsilon, 0.2);
}

INSTANTIATE_TEST_SUITE_P(Objects, GripperTest,
                         ::testing::Values(JawCase{"box", Eigen::Vector3d::UnitX(), 0.03},
                                           JawCase{"cylinder", Eigen::Vector3d::UnitY(), 0.035}),
                         [](const auto& info) { return info.param.object; });

TEST(GripperTest, AnObjectWiderThanTheStrokeIsMissed) {
  // The box is 90 mm across y, the jaws open 80 mm: the tips land on its top and close
  // on nothing between them.
  const SimModel model(Franka(), objects::MakeObject("box"));
  SimData data(model);
  EvalRequest req;
  req.X_OH = FromAbove(Eigen::Vector3d::UnitY(), 0.25);
  const EvalResult r = Evaluate(model, data, req);
  EXPECT_EQ(r.status, EvalStatus::kMissed);
  EXPECT_LT(r.approach_distance, 0.1);  // it stopped on the top, not after max_travel
  EXPECT_FALSE(r.contacts.empty());
  EXPECT_FALSE(r.force_closure);
  EXPECT_EQ(r.epsilon, 0.0);
  for (const Contact& k : r.contacts) EXPECT_NEAR(k.p_OC.z(), 0.07, 1e-6) << "only the top is touched";
}

}  // namespace
}  // namespace dtgrasp::sim
