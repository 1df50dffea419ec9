#pragma once
// Private to dtgrasp_quality (and its tests and benchmark): the two hull back ends and the
// tolerances they share. No qhull types here.

#include <array>
#include <optional>
#include <string>

#include "quality/quality.h"

namespace dtgrasp::quality::internal {

// Tolerances, all relative to the wrench scale s = max_i |w_i| (|f| ≥ 1 for a contact
// wrench, so s ≥ 1 there). One set for both back ends so that they agree on the
// boundary cases.
/// Flat: some height of the greedy initial simplex is below this · s. The affine hull is
/// then thinner than 1e-10·s, so ε ≤ 1e-10·s (an ε that small is no grasp anyway).
inline constexpr double kAffineTolerance = 1e-10;
/// Fast method: a support point is beyond a facet iff its distance above the facet
/// plane is > this · s; the same test stops the loop (so stop and visibility can never
/// disagree). Above plane round-off (~1e-15·s·cond), far below any useful ε.
inline constexpr double kVisibleTolerance = 1e-12;
/// ε ≤ this · s counts as 0: the origin is on the boundary within round-off.
inline constexpr double kClosureTolerance = 1e-12;

/// max_i |w_i| (0 for no columns).
double WrenchScale(const WrenchMatrix& w);

/// Seven affinely independent columns chosen greedily (each the farthest from the affine
/// hull of those before: pivoted Gram–Schmidt), or nothing when a height is
/// ≤ kAffineTolerance·scale (the set is flat). Requires w.cols() ≥ 7.
std::optional<std::array<int, 7>> InitialSimplex(const WrenchMatrix& w, double scale);

struct FastOutcome {
  bool ok = false;             ///< false: numerical inconsistency, use qhull instead
  /// Signed distance of the origin inside the hull, certified to kVisibleTolerance·s; or
  /// some value ≤ kClosureTolerance·s when a support query proved the origin is not
  /// strictly inside (early exit).
  double signed_distance = 0.0;
  int iterations = 0;
  int facets_created = 0;
  int facets_final = 0;
  std::string message;         ///< why !ok
};

/// The inner-polytope growth from `simplex` (InitialSimplex of w).
FastOutcome FastEpsilon(const WrenchMatrix& w, const std::array<int, 7>& simplex, double scale);

struct QhullOutcome {
  enum class Kind { kOk, kFlat, kError };
  Kind kind = Kind::kError;
  double signed_distance = 0.0;   ///< min over facets of −offset (> 0: origin inside)
  std::optional<double> volume;   ///< if asked for and computed
  int facets = 0;
  int exit_code = 0;              ///< qhull's exit code (qh_ERR...) when not kOk
  std::string message;            ///< qhull's first error line when not kOk
};

/// Options for the qhull reference. kDefault: "qhull Qx Pp" (exact pre-merges, no input
/// perturbation; 'Pp' silences precision warnings). kJoggle: "qhull QJ Pp" (GraspIt!
/// runs "Pp n Qx QJ C-0.0001"; QJ perturbs the input by ~1e-11·s with qhull's fixed
/// default seed, so it is deterministic). Both keep qhull's output off stdout.
enum class QhullOptions { kDefault, kJoggle };

/// The full 6-D hull of the columns of w by qhull_r; errors come back as values
/// (qhull's setjmp/longjmp is confined to the .cpp), all qhull memory freed.
QhullOutcome QhullHull(const WrenchMatrix& w, bool compute_volume, QhullOptions options);

}  // namespace dtgrasp::quality::internal
