#include "planner/candidates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "fixture/fixture.h"
#include "hand/hand_model.h"
#include "planner/planner.h"

namespace dtgrasp::planner {
namespace {

constexpr double kInch = 0.0254;

hand::GraspSettings Barrett() {
  static const hand::HandModel hand = hand::HandModel::Load(hand::HandConfigPath("barrett"));
  return hand.settings();
}

// An elongated, rounded-box superquadric, turned and moved off the origin so that S and O differ.
superquadric::Superquadric TestSuperquadric(double e1 = 0.5, double e2 = 0.8) {
  superquadric::Superquadric sq;
  sq.a = Eigen::Vector3d(0.04, 0.03, 0.07);
  sq.e1 = e1;
  sq.e2 = e2;
  sq.X_OS = Eigen::Translation3d(0.01, -0.02, 0.05) *
            Eigen::AngleAxisd(0.4, Eigen::Vector3d(1.0, 2.0, 3.0).normalized());
  return sq;
}

// The distinct approach points of the candidates (one per point index).
std::map<int, Eigen::Vector3d> Points(const std::vector<Candidate>& candidates) {
  std::map<int, Eigen::Vector3d> points;
  for (const Candidate& c : candidates) points.emplace(c.id.point, c.p_OA);
  return points;
}

TEST(CandidatesTest, ApproachPointsAreAboutTheSpacingApartOnTheSurface) {
  const superquadric::Superquadric sq = TestSuperquadric();
  const std::vector<Candidate> candidates = GenerateCandidates(sq, 0, 1, Barrett());
  const std::map<int, Eigen::Vector3d> points = Points(candidates);
  ASSERT_GT(points.size(), 20u);
  double min_nn = std::numeric_limits<double>::infinity(), sum_nn = 0.0;
  for (const auto& [i, p] : points) {
    EXPECT_NEAR(sq.InsideOutside(p), 1.0, 1e-6) << "point " << i << " is not on the surface";
    double nn = std::numeric_limits<double>::infinity();
    for (const auto& [j, q] : points)
      if (j != i) nn = std::min(nn, (p - q).norm());
    min_nn = std::min(min_nn, nn);
    sum_nn += nn;
  }
  const double mean_nn = sum_nn / static_cast<double>(points.size());
  // Poisson-disk: no two closer than the spacing (to the sampler's projection error), and
  // a near-maximal packing puts the nearest neighbour not much farther.
  EXPECT_GT(min_nn, 0.97 * kInch);
  EXPECT_GT(mean_nn, 1.0 * kInch);
  EXPECT_LT(mean_nn, 1.35 * kInch);
  // Point indices are 0..N-1 without gaps.
  EXPECT_EQ(points.begin()->first, 0);
  EXPECT_EQ(points.rbegin()->first, static_cast<int>(points.size()) - 1);
}

TEST(CandidatesTest, ThreeOrientationsPerPointWithThumbsOrthogonalToTheApproach) {
  const superquadric::Superquadric sq = TestSuperquadric();
  const hand::GraspSettings settings = Barrett();
  CandidateConfig config;
  const std::vector<Candidate> candidates = GenerateCandidates(sq, 4, 3, settings, config);
  const Eigen::Matrix3d R_OS = sq.X_OS.linear();
  const double same_thumb = std::cos(config.duplicate_thumb_deg * std::numbers::pi / 180);
  std::map<int, std::vector<const Candidate*>> by_point;
  for (const Candidate& c : candidates) by_point[c.id.point].push_back(&c);
  int points_with_three = 0;
  for (const auto& [i, group] : by_point) {
    SCOPED_TRACE("point " + std::to_string(i));
    const Eigen::Vector3d approach = -sq.Normal(group.front()->p_OA);
    ASSERT_LE(group.size(), 3u);
    points_with_three += group.size() == 3;
    for (const Candidate* c : group) {
      EXPECT_EQ(c->id.node, 4);
      EXPECT_EQ(c->level, 3);
      EXPECT_LT((c->approach_O - approach).norm(), 1e-9);
      EXPECT_NEAR(c->thumb_O.norm(), 1.0, 1e-12);
      EXPECT_NEAR(c->thumb_O.dot(c->approach_O), 0.0, 1e-12);
      // The thumb is the direction of the approach × its principal axis (paper §III).
      const Eigen::Vector3d cross = approach.cross(R_OS.col(c->id.orientation));
      EXPECT_GT(c->thumb_O.dot(cross), 0.0);
      EXPECT_LT(c->thumb_O.cross(cross).norm(), 1e-9 * cross.norm());
      // The start pose: the hand's axes land on the approach and the thumb, right-handed,
      // its origin `standoff` out along the normal.
      const Eigen::Matrix3d R_OH = c->X_OH.linear();
      EXPECT_NEAR(R_OH.determinant(), 1.0, 1e-12);
      EXPECT_LT((R_OH.transpose() * R_OH - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_LT((R_OH * settings.approach_axis_H - c->approach_O).norm(), 1e-12);
      EXPECT_LT((R_OH * settings.thumb_axis_H - c->thumb_O).norm(), 1e-12);
      EXPECT_LT((c->X_OH.translation() - (c->p_OA + config.standoff * c->nhat_OA)).norm(), 1e-12);
      EXPECT_DOUBLE_EQ(c->spread, settings.spread_preset);
    }
    // The orientations at one point are different thumbs (opposite ones are different
    // grasps: the hand turned half a turn).
    for (std::size_t a = 0; a < group.size(); ++a)
      for (std::size_t b = a + 1; b < group.size(); ++b) {
        EXPECT_LT(group[a]->thumb_O.dot(group[b]->thumb_O), same_thumb);
      }
  }
  // A generic approach is parallel to no axis and in no plane of two: three orientations.
  EXPECT_GT(points_with_three, static_cast<int>(by_point.size()) / 2);
}

// The skip rules against hand-worked cases. A can-shaped superquadric (round in x–y,
// e2 = 1; flat caps, e1 = 0.1), turned and moved so that S and O differ. With the normal
// n in S and the approach a = −n, the three thumbs are a × x̂, a × ŷ, a × ẑ normalised:
//   on a cap, n = (0, 0, σ):         a × x̂ = (0, −σ, 0), a × ŷ = (σ, 0, 0), a × ẑ = 0:
//                                    orientations {0, 1}, thumbs −σŷ and σx̂;
//   on the side, n = (c, s, 0):      a × x̂ = (0, 0, s), a × ŷ = (0, 0, −c), a × ẑ = (−s, c, 0):
//     |s| < 0.1 (min_cross):         x̂ skipped: {1, 2};
//     |c| < 0.1:                     ŷ skipped: {0, 2};
//     else s c > 0:                  thumbs +ẑ and −ẑ (or −ẑ and +ẑ), different grasps: {0, 1, 2};
//     else s c < 0:                  the same thumb twice, the second dropped: {0, 2};
//   the side's ẑ thumb is (−s, c, 0), its x̂ thumb sign(s) ẑ, its ŷ thumb −sign(c) ẑ.
TEST(CandidatesTest, SkipRulesMatchHandWorkedCasesOnACan) {
  superquadric::Superquadric sq;
  sq.a = Eigen::Vector3d(0.04, 0.04, 0.07);
  sq.e1 = 0.1;
  sq.e2 = 1.0;
  sq.X_OS = Eigen::Translation3d(-0.03, 0.02, 0.01) *
            Eigen::AngleAxisd(0.7, Eigen::Vector3d(2.0, -1.0, 1.0).normalized());
  const Eigen::Matrix3d R_OS = sq.X_OS.linear();
  CandidateConfig config;  // min_cross 0.1, duplicate thumbs within 1°
  config.spacing = 0.01;   // enough points near the axes
  const std::vector<Candidate> candidates = GenerateCandidates(sq, 0, 1, Barrett(), config);
  std::map<int, std::map<int, Eigen::Vector3d>> thumbs_S;  // point -> orientation -> thumb in S
  std::map<int, Eigen::Vector3d> normal_S;
  for (const Candidate& c : candidates) {
    thumbs_S[c.id.point][c.id.orientation] = R_OS.transpose() * c.thumb_O;
    normal_S[c.id.point] = R_OS.transpose() * c.nhat_OA;
  }
  const auto sign = [](double v) { return v > 0.0 ? 1.0 : -1.0; };
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  std::map<std::string, int> seen;
  for (const auto& [i, n] : normal_S) {
    SCOPED_TRACE("point " + std::to_string(i) + ", n_S = " + std::to_string(n.x()) + " " + std::to_string(n.y()) +
                 " " + std::to_string(n.z()));
    std::map<int, Eigen::Vector3d> want;
    std::string kind;
    if (std::hypot(n.x(), n.y()) < 1e-4) {  // a cap, away from its rounded rim
      const double sigma = sign(n.z());
      want = {{0, -sigma * y}, {1, sigma * x}};
      kind = "cap";
    } else if (std::abs(n.z()) < 1e-4) {  // the side, away from the rims
      const double c = n.x(), s = n.y();
      const double near = 0.02;  // leave out points within 0.02 of the min_cross boundary
      if (std::abs(std::abs(s) - config.min_cross) < near || std::abs(std::abs(c) - config.min_cross) < near) continue;
      const Eigen::Vector3d side(-s, c, 0.0);
      if (std::abs(s) < config.min_cross) {
        want = {{1, -sign(c) * z}, {2, side}};
        kind = "side along x";
      } else if (std::abs(c) < config.min_cross) {
        want = {{0, sign(s) * z}, {2, side}};
        kind = "side along y";
      } else if (s * c > 0.0) {
        want = {{0, sign(s) * z}, {1, -sign(c) * z}, {2, side}};
        kind = "side, opposite thumbs";
      } else {
        want = {{0, sign(s) * z}, {2, side}};
        kind = "side, same thumb";
      }
    } else {
      continue;  // the rims: not hand-worked
    }
    ++seen[kind];
    const std::map<int, Eigen::Vector3d>& got = thumbs_S[i];
    ASSERT_EQ(got.size(), want.size()) << kind;
    for (const auto& [k, thumb] : want) {
      ASSERT_EQ(got.count(k), 1u) << kind << ": orientation " << k << " missing";
      EXPECT_LT((got.at(k) - thumb).norm(), 1e-3) << kind << ": orientation " << k;
    }
  }
  // Every case occurred, so none of the expectations above was vacuous.
  for (const char* kind : {"cap", "side along x", "side along y", "side, opposite thumbs", "side, same thumb"}) {
    EXPECT_GE(seen[kind], 2) << kind;
  }
}

TEST(CandidatesTest, AnAxisAlongTheApproachIsSkipped) {
  // A nearly box-shaped superquadric: on the middle of a flat face the approach is the
  // face's axis, whose cross product vanishes: two orientations, the other two axes.
  superquadric::Superquadric sq;
  sq.a = Eigen::Vector3d(0.05, 0.06, 0.07);
  sq.e1 = sq.e2 = 0.1;
  const std::vector<Candidate> candidates = GenerateCandidates(sq, 0, 1, Barrett());
  std::map<int, std::set<int>> orientations;
  for (const Candidate& c : candidates) orientations[c.id.point].insert(c.id.orientation);
  int face_points = 0;
  for (const auto& [i, ks] : orientations) {
    const Candidate& c = *std::find_if(candidates.begin(), candidates.end(),
                                       [&](const Candidate& x) { return x.id.point == i; });
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(c.nhat_OA[axis]) > 0.999) {
        ++face_points;
        EXPECT_EQ(ks.size(), 2u) << "point " << i;
        EXPECT_EQ(ks.count(axis), 0u) << "point " << i;
      }
    }
  }
  EXPECT_GT(face_points, 10);
}

TEST(CandidatesTest, IdsAndCandidatesAreStable) {
  const superquadric::Superquadric sq = TestSuperquadric(1.2, 0.4);
  const std::vector<Candidate> a = GenerateCandidates(sq, 7, 4, Barrett());
  const std::vector<Candidate> b = GenerateCandidates(sq, 7, 4, Barrett());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].X_OH.matrix(), b[i].X_OH.matrix());  // bitwise
    EXPECT_EQ(a[i].p_OA, b[i].p_OA);
    if (i > 0) {
      EXPECT_LT(a[i - 1].id, a[i].id);
      EXPECT_LT(a[i - 1].id.Key(), a[i].id.Key());
    }
  }
  // The node id only labels: another node with the same superquadric gets the same points.
  const std::vector<Candidate> c = GenerateCandidates(sq, 2, 2, Barrett());
  ASSERT_EQ(c.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(c[i].id.point, a[i].id.point);
    EXPECT_EQ(c[i].id.orientation, a[i].id.orientation);
    EXPECT_EQ(c[i].X_OH.matrix(), a[i].X_OH.matrix());
  }
  EXPECT_EQ((CandidateId{3, 17, 1}.ToString()), "3/17/1");
  EXPECT_EQ((CandidateId{3, 17, 1}.Key()), (std::uint64_t{3} << 40) | (17u << 8) | 1u);
}

TEST(CandidatesTest, SpacingAndSpreadAreConfigurable) {
  const superquadric::Superquadric sq = TestSuperquadric();
  CandidateConfig coarse;
  coarse.spacing = 2 * kInch;
  coarse.spread = 0.5;
  const std::vector<Candidate> dense = GenerateCandidates(sq, 0, 1, Barrett());
  const std::vector<Candidate> sparse = GenerateCandidates(sq, 0, 1, Barrett(), coarse);
  const double ratio = static_cast<double>(Points(dense).size()) / static_cast<double>(Points(sparse).size());
  EXPECT_GT(ratio, 2.5);  // about 4 (area / spacing^2)
  EXPECT_LT(ratio, 6.0);
  for (const Candidate& c : sparse) EXPECT_EQ(c.spread, 0.5);
}

TEST(CandidatesTest, HandRotationFollowsTheHandsAxes) {
  hand::GraspSettings settings;
  settings.approach_axis_H = Eigen::Vector3d::UnitX();
  settings.thumb_axis_H = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d approach = Eigen::Vector3d(1, 1, 0).normalized(), thumb = Eigen::Vector3d(0, 0, -1);
  const Eigen::Matrix3d R_OH = HandRotation(settings, approach, thumb);
  EXPECT_NEAR(R_OH.determinant(), 1.0, 1e-12);
  EXPECT_LT((R_OH * settings.approach_axis_H - approach).norm(), 1e-12);
  EXPECT_LT((R_OH * settings.thumb_axis_H - thumb).norm(), 1e-12);
  DTGRASP_EXPECT_THROWS_MESSAGE(HandRotation(settings, approach, approach), std::invalid_argument,
                                "orthogonal");
}

// The approach turns from the inward normal toward the aim point by the aim share: 0 the
// normal (as without an aim point), 1 straight at it, 0.5 the bisector; where the aim point
// is behind the surface the normal stays. The hand starts back along its approach.
TEST(CandidatesTest, ApproachesTurnTowardTheAimPointByTheAimShare) {
  const superquadric::Superquadric sq = TestSuperquadric();
  const hand::GraspSettings settings = Barrett();
  // Inside, off the centre: ahead of most of the surface; and one outside, behind some of it.
  const Eigen::Vector3d inside = sq.X_OS * Eigen::Vector3d(0.01, -0.008, 0.02);
  const Eigen::Vector3d outside = sq.X_OS * Eigen::Vector3d(0.0, 0.0, 0.12);
  const double back = CandidateConfig{}.standoff + settings.tcp_depth;
  for (const Eigen::Vector3d& aim_O : {inside, outside}) {
    int aimed = 0, kept_normal = 0;
    for (double aim : {0.0, 0.5, 1.0}) {
      SCOPED_TRACE("aim " + std::to_string(aim));
      CandidateConfig config;
      config.aim = aim;
      const std::vector<Candidate> candidates = GenerateCandidates(sq, 0, 1, settings, config, aim_O);
      ASSERT_GT(candidates.size(), 20u);
      for (const Candidate& c : candidates) {
        const Eigen::Vector3d inward = -c.nhat_OA;
        const Eigen::Vector3d u = (aim_O - c.p_OA).normalized();
        Eigen::Vector3d expected = inward;
        if (u.dot(inward) > 0.0 && aim > 0.0) {
          expected = ((1.0 - aim) * inward + aim * u).normalized();
          aimed += aim == 1.0;
          if (aim == 1.0) {
            EXPECT_LT(ApproachRayDistance(c, aim_O), 1e-9);  // straight at it
          }
          if (aim == 0.5) {  // the bisector
            EXPECT_NEAR(std::acos(std::min(1.0, c.approach_O.dot(inward))),
                        std::acos(std::min(1.0, c.approach_O.dot(u))), 1e-9);
          }
        } else if (aim == 1.0) {
          ++kept_normal;
        }
        EXPECT_LT((c.approach_O - expected).norm(), 1e-12) << c.id.ToString();
        EXPECT_LT((c.X_OH.linear() * settings.approach_axis_H - c.approach_O).norm(), 1e-12);
        EXPECT_LT((c.X_OH.translation() - (c.p_OA - back * c.approach_O)).norm(), 1e-12);
        EXPECT_LT(std::abs(c.thumb_O.dot(c.approach_O)), 1e-9);
      }
    }
    EXPECT_GT(aimed, 0);
    if (aim_O == outside) {
      EXPECT_GT(kept_normal, 0);  // the far side of the surface keeps the normal
    }
  }
  // Without an aim point every approach is the normal, whatever the share.
  CandidateConfig half;
  half.aim = 0.5;
  for (const Candidate& c : GenerateCandidates(sq, 0, 1, settings, half)) {
    EXPECT_EQ(c.approach_O, -c.nhat_OA);
  }
}

// Unset, the share is the hand's approach_aim (the Barrett's 0.5); set, the config's.
TEST(CandidatesTest, TheAimShareDefaultsToTheHands) {
  const superquadric::Superquadric sq = TestSuperquadric();
  hand::GraspSettings settings = Barrett();
  ASSERT_EQ(settings.approach_aim, 0.5);
  const Eigen::Vector3d aim_O = sq.X_OS * Eigen::Vector3d(0.01, -0.008, 0.02);
  CandidateConfig half, none;
  half.aim = 0.5;
  none.aim = 0.0;
  const auto poses = [](const std::vector<Candidate>& v) {
    std::vector<std::pair<std::string, Eigen::Matrix4d>> out;
    for (const Candidate& c : v) out.emplace_back(c.id.ToString(), c.X_OH.matrix());
    return out;
  };
  EXPECT_EQ(poses(GenerateCandidates(sq, 0, 1, settings, {}, aim_O)),
            poses(GenerateCandidates(sq, 0, 1, settings, half, aim_O)));
  EXPECT_NE(poses(GenerateCandidates(sq, 0, 1, settings, {}, aim_O)),
            poses(GenerateCandidates(sq, 0, 1, settings, none, aim_O)));
  settings.approach_aim = 0.0;
  EXPECT_EQ(poses(GenerateCandidates(sq, 0, 1, settings, {}, aim_O)),
            poses(GenerateCandidates(sq, 0, 1, settings, none, aim_O)));
  settings.approach_aim = 2.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(GenerateCandidates(sq, 0, 1, settings, {}, aim_O), std::invalid_argument,
                                "GraspSettings.approach_aim");
}

TEST(CandidatesTest, BadConfigNamesTheField) {
  const superquadric::Superquadric sq = TestSuperquadric();
  CandidateConfig c;
  c.spacing = 0.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(GenerateCandidates(sq, 0, 1, Barrett(), c), std::invalid_argument,
                                "CandidateConfig.spacing");
  c = {};
  c.standoff = -0.01;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.standoff");
  c = {};
  c.min_cross = 1.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.min_cross");
  c = {};
  c.duplicate_thumb_deg = 90.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.duplicate_thumb_deg");
  c = {};
  c.aim = 1.5;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.aim = 1.5 is out of range [0, 1]");
  c = {};
  c.aim = -0.1;
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.aim");
  DTGRASP_EXPECT_THROWS_MESSAGE(GenerateCandidates(sq, 0, 1, Barrett(), {}, Eigen::Vector3d(std::nan(""), 0, 0)),
                                std::invalid_argument, "aim point is not finite");
  c = {};
  c.spread = std::nan("");
  DTGRASP_EXPECT_THROWS_MESSAGE(c.Validate(), std::invalid_argument, "CandidateConfig.spread");
  superquadric::Superquadric bad = sq;
  bad.a.x() = -1.0;
  EXPECT_THROW(GenerateCandidates(bad, 0, 1, Barrett()), std::invalid_argument);
}

}  // namespace
}  // namespace dtgrasp::planner
