#pragma once
// Candidate grasps on one superquadric (paper §III, docs/method.md §5): approach points about
// 25.4 mm apart on its surface; at each point the hand approaches palm first along the
// inward normal turned part of the way toward the object's centroid (CandidateConfig::aim;
// 0 is the paper's normal approach), starting `standoff` back along that approach; three
// thumb orientations per point, thumb = normalise(approach × principal axis k) for the
// superquadric's axes k = x_S, y_S, z_S (an axis nearly parallel to the approach is
// skipped, and so is a thumb equal to one already made at that point); the hand's spread
// preset (Barrett: 60°, the tripod).
//
// Frames (common/math/NOTATION.md): O object, S the superquadric's frame, H the hand.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hand/hand_model.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::planner {

/// A candidate's stable identity: the tree node, the index of the approach point in that
/// node's surface samples (superquadric::SampleSurface order, deterministic for the
/// node's superquadric and the config), and the principal axis k = 0, 1, 2 (x_S, y_S,
/// z_S) whose cross product with the approach gave the thumb. A skipped orientation
/// leaves a gap in k, so ids never shift. Ordered lexicographically (node, point,
/// orientation): the tie-break of every ranking.
struct CandidateId {
  int node = 0;
  int point = 0;
  int orientation = 0;

  auto operator<=>(const CandidateId&) const = default;
  /// "node/point/orientation", e.g. "3/17/1".
  std::string ToString() const;
  /// The same packed into 64 bits (node << 40 | point << 8 | orientation), order-preserving
  /// for node < 2^23, point < 2^32, orientation < 2^8: a key for maps and the wire.
  std::uint64_t Key() const;
};

/// How candidates are placed. Units: metres unless the name says otherwise.
struct CandidateConfig {
  /// Distance between neighbouring approach points on the superquadric's surface, m
  /// (> 0; 25.4 mm = 1 inch, the paper's). Smaller is denser and costs more simulations
  /// (about area / spacing^2 points per node).
  double spacing = 0.0254;
  /// Distance from the approach point to the hand frame's origin at the start, back along
  /// the approach, m, [0, 1]. GraspIt!'s primitive planner starts 80 mm off. The
  /// Barrett's open fingers reach about 45 mm ahead of the palm origin, so less than
  /// that starts many candidates in collision.
  double standoff = 0.08;
  /// An orientation whose |approach × axis| (the sine of their angle) is below this is
  /// skipped, [0, 1): its thumb direction would be ill-defined. 0.1 ≈ 5.7°.
  double min_cross = 0.1;
  /// An orientation whose thumb is within this angle of an earlier orientation's thumb at
  /// the same point is skipped, degrees, [0, 90): it would simulate the same grasp again.
  /// (When the approach lies in the plane of two principal axes, their two cross products
  /// are parallel: the same thumb if the approach bisects them one way, opposite thumbs
  /// — two different grasps, both kept — the other way.)
  double duplicate_thumb_deg = 1.0;
  /// How far each approach turns from the inward normal toward the aim point (the
  /// planner's: the object's centroid, CloudCentroid), math::kAimRange ([0, 1]): the
  /// approach is normalise((1 - aim) (-n) + aim u), u the unit direction from the approach
  /// point to the aim point. 0: the paper's approach along the inward normal; 1: straight
  /// at the aim point. The normal stays where the aim point is not ahead of the surface
  /// (u · -n <= 0) or when no aim point is given. Unset: the hand's approach_aim
  /// (hand::GraspSettings; the Barrett's 0.5, from planner_bench, docs/method.md §5).
  std::optional<double> aim;
  /// Spread DOF, rad; unset: the hand's preset (Barrett: 60°).
  std::optional<double> spread;
  /// Dart-throwing density of the surface sampler (superquadric::SurfaceSamplingOptions), > 0.
  double candidates_per_cell = 20.0;
  /// Seed of the surface sampler (the same for every node, so a node's candidates depend
  /// only on its superquadric and this config).
  std::uint64_t seed = 1;

  /// Throws std::invalid_argument naming the first field out of range ("CandidateConfig.spacing = ...").
  void Validate() const;
};

/// One candidate grasp: where the hand starts and how it is turned.
struct Candidate {
  CandidateId id;
  int level = 1;  ///< the level at which the node appears in the tree (1 = root)
  Eigen::Vector3d p_OA = Eigen::Vector3d::Zero();      ///< approach point A on the superquadric, in O
  Eigen::Vector3d nhat_OA = Eigen::Vector3d::UnitZ();  ///< outward unit normal of the superquadric at A, in O
  /// Unit direction the hand moves, in O: -nhat_OA turned toward the aim point by
  /// CandidateConfig::aim (= -nhat_OA with aim 0).
  Eigen::Vector3d approach_O = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d thumb_O = Eigen::Vector3d::UnitX();      ///< unit, orthogonal to approach_O, in O
  /// Start pose of the hand: origin at p_OA - (standoff + the hand's tcp_depth) approach_O;
  /// approach_axis_H maps to approach_O, thumb_axis_H to thumb_O (a proper rotation).
  Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();
  double spread = 0.0;  ///< rad
  /// Made by refinement (planner/refine.h) from the candidate with this id, not generated.
  bool refined = false;
};

/// The rotation R_OH taking the hand's approach axis (in H) to `approach_O` and its thumb
/// axis to `thumb_O`, right-handed. Both pairs must be unit and orthogonal within 1e-6
/// (throws std::invalid_argument otherwise).
Eigen::Matrix3d HandRotation(const hand::GraspSettings& settings, const Eigen::Vector3d& approach_O,
                             const Eigen::Vector3d& thumb_O);

/// The candidates of one node, in id order (point, then orientation). `node` and `level`
/// only label them. Spread: config.spread or settings.spread_preset. The approaches turn
/// toward `aim_O` by config.aim (no aim point: along the inward normal).
/// Throws std::invalid_argument for a bad config, superquadric or aim point.
std::vector<Candidate> GenerateCandidates(const superquadric::Superquadric& sq, int node, int level,
                                          const hand::GraspSettings& settings,
                                          const CandidateConfig& config = {},
                                          const std::optional<Eigen::Vector3d>& aim_O = std::nullopt);

}  // namespace dtgrasp::planner
