// The GraspIt! reference set read correctly, and two independent checks it makes possible:
// dtgrasp's objects and mass properties are the ones GraspIt! was given, and dtgrasp's ε
// on GraspIt!'s own contacts is GraspIt!'s ε.
#include "reference/graspit_reference.h"

#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "hand/hand_model.h"
#include "objects/procedural.h"
#include "quality/quality.h"

namespace dtgrasp::reference {
namespace {

const GraspitReference& Ref() {
  static const GraspitReference ref = ReadGraspitReference(DefaultReferencePath());
  return ref;
}

TEST(GraspitReferenceTest, ReadsEveryBlockAsTheHeaderCountsThem) {
  const GraspitReference& ref = Ref();
  ASSERT_EQ(ref.objects.size(), 8u);
  ASSERT_EQ(ref.grasps.size(), 320u);
  int fc = 0, boundary = 0, qhull_failures = 0, contacts = 0;
  for (const GraspitGrasp& g : ref.grasps) {
    EXPECT_TRUE(g.start_ok) << g.index;
    fc += g.epsilon > 0.0 ? 1 : 0;
    boundary += g.epsilon == 0.0 ? 1 : 0;
    qhull_failures += g.qhull_failure ? 1 : 0;
    contacts += static_cast<int>(g.contacts.size());
    EXPECT_EQ(g.index, static_cast<int>(&g - ref.grasps.data()) + 1);
  }
  // The header's SUMMARY: 276 force closed, 43 not, 1 on the boundary; 4 qhull failures.
  EXPECT_EQ(fc, 276);
  EXPECT_EQ(boundary, 1);
  EXPECT_EQ(qhull_failures, 4);
  EXPECT_EQ(contacts, 2207);
  const GraspitGrasp& first = ref.grasps.front();
  EXPECT_EQ(first.object, "cylinder");
  EXPECT_NEAR(first.X_OH_start.translation().x(), -0.1207455, 1e-12);
  EXPECT_NEAR(first.joints[6], 0.730000, 1e-12);
  EXPECT_EQ(first.contacts.front().link, "BarrettBase");
}

TEST(GraspitReferenceTest, NamesBodiesAsDtgraspDoes) {
  EXPECT_EQ(DtgraspLinkName("BarrettBase"), "palm");
  EXPECT_EQ(DtgraspLinkName("Barrett_chain0_link0"), "f1_knuckle");
  EXPECT_EQ(DtgraspLinkName("Barrett_chain1_link2"), "f2_distal");
  EXPECT_EQ(DtgraspLinkName("Barrett_chain2_link0"), "f3_proximal");
  EXPECT_EQ(DtgraspLinkName("Barrett_chain2_link1"), "f3_distal");
  DTGRASP_EXPECT_THROWS_MESSAGE(DtgraspLinkName("Barrett_chain2_link2"), std::invalid_argument, "chain2_link2");
  const hand::HandModel hand = hand::HandModel::Load(hand::HandConfigPath("barrett"));
  for (const char* joint : DtgraspJointNames()) EXPECT_GE(hand.FindJoint(joint), 0) << joint;
  for (const GraspitGrasp& g : Ref().grasps) {
    for (const GraspitContact& c : g.contacts) EXPECT_GE(hand.FindLink(DtgraspLinkName(c.link)), 0) << c.link;
  }
}

TEST(GraspitReferenceTest, ABrokenFileIsRefusedWithItsLine) {
  testing::TempDir dir;
  const auto path = dir / "broken.txt";
  std::ofstream(path) << "# comment\ngrasp 1\nobject box 1\nncontacts 2\ncontact BarrettBase 0 0 0 0 0 1\nend\n";
  DTGRASP_EXPECT_THROWS_MESSAGE(ReadGraspitReference(path), std::runtime_error, "broken.txt:6: grasp 1: ncontacts 2");
  std::ofstream(path) << "grasp 1\nobject box 1\nepsilon x\n";
  DTGRASP_EXPECT_THROWS_MESSAGE(ReadGraspitReference(path), std::runtime_error, ":3: not a number: 'x'");
  std::ofstream(path) << "grasp 1\nobject box 1\nfriction 1\nend\n";
  DTGRASP_EXPECT_THROWS_MESSAGE(ReadGraspitReference(path), std::runtime_error, "unknown key 'friction'");
}

// The objects GraspIt! was given are the ones dtgrasp makes, and dtgrasp's mass
// properties (the torque origin and scale of ε) are GraspIt!'s.
TEST(GraspitReferenceTest, ObjectsAndMassPropertiesAreGraspItsOwn) {
  auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  for (const GraspitObject& o : Ref().objects) {
    SCOPED_TRACE(o.name);
    geometry::TriangleMesh mesh = objects::MakeObject(o.name);
    EXPECT_EQ(static_cast<int>(mesh.vertices.size()), o.vertices);
    EXPECT_EQ(static_cast<int>(mesh.triangles.size()), o.triangles);
    const sim::SimModel model(hand, std::move(mesh));
    EXPECT_NEAR((model.p_OCm() - o.p_OCm).norm(), 0.0, 1e-8);
    EXPECT_NEAR(model.max_radius(), o.max_radius, 1e-6);
  }
}

// dtgrasp's ε on GraspIt!'s contacts (its points and normals, μ 1, 8 cone edges, its CoG
// and maxRadius) is GraspIt!'s ε: an oracle for common/quality from another code base.
// The header's self-check bounds the printed normals' rounding at 3.9e-5.
TEST(GraspitReferenceTest, EpsilonOfGraspItsContactsIsGraspItsEpsilon) {
  int compared = 0;
  for (const quality::Method method : {quality::Method::kFast, quality::Method::kQhull}) {
    for (const GraspitGrasp& g : Ref().grasps) {
      SCOPED_TRACE("grasp " + std::to_string(g.index) + " " + std::string(quality::ToString(method)));
      const GraspitObject& o = Ref().Object(g.object);
      std::vector<quality::Contact> contacts;
      for (const GraspitContact& c : g.contacts) contacts.push_back({c.p_OC, c.n_in.normalized()});
      quality::QualityRequest request;
      request.mu = 1.0;
      request.cone_edges = 8;
      request.p_OCm = o.p_OCm;
      request.max_radius = o.max_radius;
      request.method = method;
      const quality::QualityResult q = quality::EvaluateQuality(contacts, request);
      if (g.qhull_failure) {
        EXPECT_NEAR(q.epsilon, g.epsilon_recomputed, 1e-4);
      } else if (g.epsilon > 0.0) {
        EXPECT_EQ(q.status, quality::QualityStatus::kForceClosure);
        EXPECT_NEAR(q.epsilon, g.epsilon, 1e-4);
      } else if (g.epsilon == 0.0) {
        EXPECT_LT(q.epsilon, 1e-4);  // on the boundary: either verdict, ε ~ 0
      } else {
        EXPECT_NE(q.status, quality::QualityStatus::kForceClosure) << "ε " << q.epsilon;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 640);
}

// dtgrasp's Barrett from GraspIt!'s 320 start poses meets the hands issue's targets: the
// palm's final position 2 mm, the joints 3 deg, median |Δε| 0.03, force closure agreeing
// on 92% of the poses and ε's rank correlation 0.9. Measured: 0.05 mm, 0.17 deg, 0.016,
// 93.1%, 0.908. The palm box whose face stood at 12.8 mm gave 12.8 mm, 2.15 deg, 0.074;
// contacts with the triangle's normal, nearest their cluster's mean, gave 90.6% and
// 0.866 (GraspIt!'s closest-point contacts made the difference).
TEST(GraspitReferenceTest, DtgraspFollowsGraspItFromItsStartPoses) {
  auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  std::vector<PoseComparison> all;
  for (const GraspitObject& o : Ref().objects) {
    for (PoseComparison& p : CompareObject(Ref(), hand, o.name)) all.push_back(std::move(p));
  }
  const AgreementSummary s = Summarise(all);
  EXPECT_EQ(s.poses, 320);
  EXPECT_EQ(s.both_grasped, 320);
  EXPECT_LE(s.median_palm_distance, 0.002);
  EXPECT_LE(s.median_abs_djoint, 3.0 * std::numbers::pi / 180.0);
  EXPECT_GE(s.force_closure_agreement, 0.92);
  EXPECT_GE(s.spearman_all, 0.9);
  EXPECT_LE(s.median_abs_depsilon, 0.03);
}

TEST(GraspitReferenceTest, SpearmanOfKnownRankings) {
  EXPECT_DOUBLE_EQ(Spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(Spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  // Ties take their average rank: ranks (1.5, 1.5, 3) and (1, 2, 3), deviations from the
  // mean 2 are (-.5, -.5, 1) and (-1, 0, 1): 1.5 / sqrt(1.5 * 2).
  EXPECT_NEAR(Spearman({0, 0, 1}, {1, 2, 3}), 1.5 / std::sqrt(1.5 * 2.0), 1e-15);
  EXPECT_EQ(Spearman({1, 1, 1}, {1, 2, 3}), 0.0);
}

}  // namespace
}  // namespace dtgrasp::reference
