// The yes/no collision tests the simulation rests on, against brute force: the exact
// box-box and box-triangle separating-axis tests against each other, and ODE's
// box-trimesh query (what the approach and the closing bisect on) against the exact test
// over every triangle.

#include <random>

#include <gtest/gtest.h>

#include "objects/procedural.h"
#include "sim/overlap.h"
#include "sim/scene.h"

namespace dtgrasp::sim::internal {
namespace {

Eigen::Isometry3d RandomPose(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = spread * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

// The 12 triangles of a box's surface, in O.
std::vector<std::array<Eigen::Vector3d, 3>> BoxTriangles(const Obb& b) {
  std::vector<std::array<Eigen::Vector3d, 3>> tris;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double side : {-1.0, 1.0}) {
      Eigen::Vector3d c[4];
      for (int k = 0; k < 4; ++k) {
        c[k][axis] = side * b.half[axis];
        c[k][u] = (k == 1 || k == 2 ? 1 : -1) * b.half[u];
        c[k][v] = (k >= 2 ? 1 : -1) * b.half[v];
        c[k] = b.X_OB * c[k];
      }
      tris.push_back({c[0], c[1], c[2]});
      tris.push_back({c[0], c[2], c[3]});
    }
  }
  return tris;
}

bool Contains(const Obb& b, const Eigen::Vector3d& p_O) {
  return ((b.X_OB.inverse() * p_O).cwiseAbs() - b.half).maxCoeff() <= 0.0;
}

TEST(OverlapTest, BoxBoxAgreesWithBoxTriangles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> size(0.002, 0.05);
  int overlapping = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Obb a, b;
    a.X_OB = RandomPose(rng, 0.03);
    b.X_OB = RandomPose(rng, 0.03);
    a.half = Eigen::Vector3d(size(rng), size(rng), size(rng));
    b.half = Eigen::Vector3d(size(rng), size(rng), size(rng));
    bool reference = Contains(a, b.X_OB.translation()) || Contains(b, a.X_OB.translation());
    for (const auto& t : BoxTriangles(b)) reference = reference || ObbTriangleOverlap(a, t[0], t[1], t[2]);
    ASSERT_EQ(ObbsOverlap(a, b), reference) << "trial " << trial;
    ASSERT_EQ(ObbsOverlap(b, a), reference) << "trial " << trial;
    overlapping += reference;
  }
  EXPECT_GT(overlapping, 2000);
  EXPECT_LT(overlapping, 18000);
}

TEST(OverlapTest, OdeBoxTrimeshAgreesWithExactTest) {
  // A link of two boxes (a distal link), a modest sphere mesh; random link poses around
  // its surface, from clear to deep. The link meets the mesh where either box does.
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  const SimModel model(hand, objects::MakeGeodesicSphere(0.04, 10));
  Scene scene(model);
  const hand::HandModel& h = model.hand();
  const int link = h.FindLink("f1_distal");
  const std::vector<hand::Shape>& shapes = h.links()[static_cast<std::size_t>(link)].shapes;
  ASSERT_EQ(shapes.size(), 2u);
  for (const hand::Shape& shape : shapes) ASSERT_EQ(shape.type, hand::ShapeType::kBox);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> radius(0.02, 0.07);
  int hits = 0, disagreements = 0;
  const auto& mesh = model.mesh();
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::Isometry3d X_OL = RandomPose(rng, 1.0);
    X_OL.translation() = X_OL.translation().normalized() * radius(rng);
    scene.PlaceLink(static_cast<std::size_t>(link), X_OL);
    bool exact = false;
    for (const hand::Shape& shape : shapes) {
      Obb box;
      box.X_OB = X_OL * shape.X_LG;
      box.half = 0.5 * shape.size;
      for (const auto& t : mesh.triangles)
        if (ObbTriangleOverlap(box, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) {
          exact = true;
          break;
        }
      if (exact) break;
    }
    const bool ode = scene.LinkHitsObject(static_cast<std::size_t>(link));
    hits += exact;
    disagreements += ode != exact;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(hits, 300);
}

}  // namespace
}  // namespace dtgrasp::sim::internal
