#pragma once
// Ferrari–Canny grasp quality ε (L1 grasp wrench space) and the hull volume, with
// GraspIt!'s conventions so that dtgrasp's ε equals GraspIt!'s on the same contacts.
//
// Frames: everything is in the object frame O (see common/math/NOTATION.md).
// Units: the wrench space is unit-free — forces are unit normal forces, torques are
// divided by the object's max radius r — so ε is unchanged when every length (contact
// points, centre, r) is scaled together.
//
// Two implementations of ε:
//   * Method::kFast  — an exact inner-polytope growth (Zheng 2013 / EPA, see
//     docs/fast-epsilon.md): support-point queries and a local beneath-beyond
//     update near the facets closest to the origin. It stops with a certificate: the
//     returned ε is the distance to a facet hyperplane of the true hull. 20–100× faster
//     than the full hull at N ≈ 40–120 wrenches.
//   * Method::kQhull — the reference: the full 6-D hull by qhull (reentrant C API).
// The volume always needs the full hull (qhull), so it is computed only when asked.

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace dtgrasp::quality {

/// One contact between the hand and the object, in the object frame O.
struct Contact {
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();  ///< contact point C, in O
  /// Unit contact normal pointing INTO the object: the direction of the force the hand
  /// applies. (The simulation reports the object's outward normal nhat_OC; this is its
  /// negation.) Must be finite with |n| within 1e-6 of 1; it is renormalised.
  Eigen::Vector3d nhat_OC_in = Eigen::Vector3d::UnitZ();
};

enum class Method {
  kFast,   ///< exact inner-polytope growth (default)
  kQhull,  ///< full hull, the reference
};

struct QualityRequest {
  /// Coulomb friction coefficient, ≥ 0 and finite. 1.0 = rubber on plastic (GraspIt!).
  /// μ = 0 gives frictionless contacts: one wrench (the normal) per contact.
  double mu = 1.0;
  /// Edges of each linearised friction cone (GraspIt!: 8); ignored if μ = 0. Range
  /// math::kFrictionConeEdgesRange ([3, 1000], math/ranges.h).
  int cone_edges = 8;
  /// Centre of mass of the object, in O: torques are taken about it.
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();
  /// Torque scale r (> 0, finite, same length unit as the points): the object's largest
  /// distance from p_OCm to a vertex (geometry::MassProperties::max_radius). No default:
  /// 0 is rejected.
  double max_radius = 0.0;
  /// Also compute the hull volume (needs the full qhull hull even for Method::kFast).
  bool compute_volume = false;
  Method method = Method::kFast;
};

enum class QualityStatus {
  kForceClosure,     ///< the origin is strictly inside the hull: ε > 0
  kNotForceClosure,  ///< full-dimensional hull, origin outside or on its boundary: ε = 0
  kTooFewWrenches,   ///< fewer than 7 wrenches (a 6-D hull needs 7 points): ε = 0
  kFlat,             ///< the wrenches span an affine subspace of dimension < 6: ε = 0
  kPrecisionError,   ///< qhull failed even with joggled input: ε reported as 0
};

/// Counters of the run, for benchmarks and diagnosis (not part of the answer).
struct QualityDiagnostics {
  int iterations = 0;        ///< fast: support queries that grew the polytope
  int facets_created = 0;    ///< fast: facets ever created; qhull: 0
  int facets_final = 0;      ///< fast: facets alive at the stop; qhull: hull facets
  bool fell_back_to_qhull = false;  ///< fast hit a numerical inconsistency; qhull answered
  bool joggled = false;      ///< qhull needed 'QJ' (joggled input) after a precision error
};

struct QualityResult {
  /// Ferrari–Canny ε: distance from the origin to the nearest facet of the L1 grasp
  /// wrench space (unit-free); 0 unless status == kForceClosure. Values within
  /// 1e-12·max|w| of 0 count as 0 (not force closure).
  double epsilon = 0.0;
  /// Hull volume (6-D, unit-free), present iff compute_volume was set and it could be
  /// computed; 0 for fewer than 7 wrenches or a flat hull. Not force closure can still
  /// have a volume (the hull need not contain the origin).
  std::optional<double> volume;
  bool force_closure = false;
  std::size_t wrench_count = 0;
  QualityStatus status = QualityStatus::kTooFewWrenches;
  QualityDiagnostics diagnostics;
};

/// Wrenches as columns: (6 x N), column i = (force f_i, torque tau_i / r).
using WrenchMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// The contact wrenches exactly as GraspIt! builds them (src/contact/contact.cpp):
/// n = inward unit normal; tx = normalise(n × x̂), or normalise(n × ẑ) when
/// |n·x̂| > 1 − 1e-9; ty = normalise(n × tx); edge k of K = cone_edges:
/// f_k = n + μ (cos θ_k tx + sin θ_k ty), θ_k = 2πk/K, not normalised (unit normal
/// force); w_k = (f_k, (p_OC − p_OCm) × f_k / r). μ = 0 gives one wrench, (n, ...).
/// Columns are ordered contact by contact, edge by edge.
/// Throws std::invalid_argument naming the bad value (μ, cone_edges, max_radius,
/// a non-finite point or centre, a non-unit normal — with the contact's index).
WrenchMatrix ContactWrenches(const std::vector<Contact>& contacts, const QualityRequest& request);

/// ε (and optionally the volume) of the grasp: ContactWrenches, then
/// EvaluateWrenchSpace. Expected outcomes (not force closure, flat, too few wrenches,
/// qhull precision trouble) are statuses, never exceptions. Throws std::invalid_argument
/// only for bad input (as ContactWrenches). Deterministic (same input → bitwise the same
/// result) and thread-safe (no shared state).
QualityResult EvaluateQuality(const std::vector<Contact>& contacts, const QualityRequest& request);

/// ε of the convex hull of the given wrenches (columns; any scaling already applied).
/// Only request.method and request.compute_volume are used.
/// Throws std::invalid_argument if a coordinate is not finite.
QualityResult EvaluateWrenchSpace(const WrenchMatrix& wrenches, const QualityRequest& request);

/// "force_closure", "not_force_closure", "too_few_wrenches", "flat", "precision_error".
std::string_view ToString(QualityStatus status);
/// "fast", "qhull".
std::string_view ToString(Method method);
/// "fast" | "qhull" -> Method; throws std::invalid_argument naming the value.
Method ParseMethod(std::string_view text);

}  // namespace dtgrasp::quality
