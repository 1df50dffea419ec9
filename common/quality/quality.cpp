// Contact wrenches (GraspIt!'s friction pyramids) and the dispatch between the fast ε
// and the qhull reference.

#include "quality/quality.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "math/ranges.h"
#include "quality/internal.h"

namespace dtgrasp::quality {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// GraspIt!'s MACHINE_ZERO (matvec3D.h): the normal counts as parallel to x̂ when
/// |n·x̂| > 1 − this, and the tangent frame is then built from ẑ.
constexpr double kParallelToX = 1.0e-9;
constexpr double kUnitNormalTolerance = 1e-6;

std::string Str(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void Validate(const QualityRequest& request) {
  if (!std::isfinite(request.mu) || request.mu < 0.0) {
    throw std::invalid_argument("quality: mu must be finite and >= 0, got " + Str(request.mu));
  }
  if (request.mu > 0.0 && !math::kFrictionConeEdgesRange.Contains(request.cone_edges)) {
    throw std::invalid_argument("quality: cone_edges must be in " + math::kFrictionConeEdgesRange.ToString() +
                                ", got " + std::to_string(request.cone_edges));
  }
  if (!std::isfinite(request.max_radius) || request.max_radius <= 0.0) {
    throw std::invalid_argument(
        "quality: max_radius must be finite and > 0 (the object's largest distance from its centre of mass), got " +
        Str(request.max_radius));
  }
  if (!request.p_OCm.allFinite()) throw std::invalid_argument("quality: p_OCm (centre of mass) is not finite");
}

internal::QhullOutcome QhullWithRetry(const WrenchMatrix& w, bool compute_volume, QualityDiagnostics& diag) {
  internal::QhullOutcome full = internal::QhullHull(w, compute_volume, internal::QhullOptions::kDefault);
  if (full.kind == internal::QhullOutcome::Kind::kError) {
    // qhull's own advice for precision errors: joggle the input ('QJ').
    full = internal::QhullHull(w, compute_volume, internal::QhullOptions::kJoggle);
    diag.joggled = true;
  }
  return full;
}

}  // namespace

std::string_view ToString(QualityStatus status) {
  switch (status) {
    case QualityStatus::kForceClosure: return "force_closure";
    case QualityStatus::kNotForceClosure: return "not_force_closure";
    case QualityStatus::kTooFewWrenches: return "too_few_wrenches";
    case QualityStatus::kFlat: return "flat";
    case QualityStatus::kPrecisionError: return "precision_error";
  }
  return "unknown";
}

std::string_view ToString(Method method) { return method == Method::kFast ? "fast" : "qhull"; }

Method ParseMethod(std::string_view text) {
  if (text == "fast") return Method::kFast;
  if (text == "qhull") return Method::kQhull;
  throw std::invalid_argument("quality: unknown method '" + std::string(text) + "' (expected fast or qhull)");
}

WrenchMatrix ContactWrenches(const std::vector<Contact>& contacts, const QualityRequest& request) {
  Validate(request);
  const int edges = request.mu > 0.0 ? request.cone_edges : 1;
  WrenchMatrix w(6, static_cast<Eigen::Index>(contacts.size()) * edges);
  const Eigen::Vector3d x_hat = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d z_hat = Eigen::Vector3d::UnitZ();
  Eigen::Index col = 0;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& contact = contacts[i];
    if (!contact.p_OC.allFinite()) {
      throw std::invalid_argument("quality: contact " + std::to_string(i) + ": point is not finite");
    }
    const double length = contact.nhat_OC_in.norm();
    if (!std::isfinite(length) || std::abs(length - 1.0) > kUnitNormalTolerance) {
      throw std::invalid_argument("quality: contact " + std::to_string(i) + ": normal is not a unit vector (length " +
                                  Str(length) + ")");
    }
    const Eigen::Vector3d n = contact.nhat_OC_in / length;
    const Eigen::Vector3d tx =
        (std::abs(n.x()) > 1.0 - kParallelToX ? n.cross(z_hat) : n.cross(x_hat)).normalized();
    const Eigen::Vector3d ty = n.cross(tx).normalized();
    const Eigen::Vector3d r_CmC = contact.p_OC - request.p_OCm;
    for (int k = 0; k < edges; ++k) {
      Eigen::Vector3d f = n;
      if (request.mu > 0.0) {
        const double theta = k * 2 * kPi / edges;
        f = n + request.mu * (std::cos(theta) * tx + std::sin(theta) * ty);
      }
      w.col(col).head<3>() = f;
      w.col(col).tail<3>() = r_CmC.cross(f) / request.max_radius;
      ++col;
    }
  }
  return w;
}

QualityResult EvaluateWrenchSpace(const WrenchMatrix& wrenches, const QualityRequest& request) {
  QualityResult result;
  result.wrench_count = static_cast<std::size_t>(wrenches.cols());
  for (Eigen::Index i = 0; i < wrenches.cols(); ++i) {
    if (!wrenches.col(i).allFinite()) {
      throw std::invalid_argument("quality: wrench " + std::to_string(i) + " is not finite");
    }
  }
  auto degenerate = [&](QualityStatus status) {
    result.status = status;
    if (request.compute_volume) result.volume = 0.0;
    return result;
  };
  if (wrenches.cols() < 7) return degenerate(QualityStatus::kTooFewWrenches);
  const double scale = internal::WrenchScale(wrenches);
  if (!(scale > 0.0)) return degenerate(QualityStatus::kFlat);
  const auto simplex = internal::InitialSimplex(wrenches, scale);
  if (!simplex) return degenerate(QualityStatus::kFlat);

  QualityDiagnostics& diag = result.diagnostics;
  std::optional<double> signed_distance;
  std::optional<internal::QhullOutcome> full;
  if (request.method == Method::kFast) {
    const internal::FastOutcome fast = internal::FastEpsilon(wrenches, *simplex, scale);
    diag.iterations = fast.iterations;
    diag.facets_created = fast.facets_created;
    diag.facets_final = fast.facets_final;
    if (fast.ok) {
      signed_distance = fast.signed_distance;
    } else {
      diag.fell_back_to_qhull = true;
    }
  }
  if (!signed_distance) {
    full = QhullWithRetry(wrenches, request.compute_volume, diag);
    diag.facets_final = full->facets;
    switch (full->kind) {
      case internal::QhullOutcome::Kind::kFlat: return degenerate(QualityStatus::kFlat);
      case internal::QhullOutcome::Kind::kError: result.status = QualityStatus::kPrecisionError; return result;
      case internal::QhullOutcome::Kind::kOk: signed_distance = full->signed_distance; break;
    }
  }
  if (request.compute_volume) {
    if (!full) {
      QualityDiagnostics volume_diag;
      full = QhullWithRetry(wrenches, true, volume_diag);
      diag.joggled = volume_diag.joggled;
    }
    if (full->kind == internal::QhullOutcome::Kind::kFlat) {
      result.volume = 0.0;
    } else if (full->kind == internal::QhullOutcome::Kind::kOk) {
      result.volume = full->volume;
    }
  }
  if (*signed_distance > internal::kClosureTolerance * scale) {
    result.status = QualityStatus::kForceClosure;
    result.force_closure = true;
    result.epsilon = *signed_distance;
  } else {
    result.status = QualityStatus::kNotForceClosure;
  }
  return result;
}

QualityResult EvaluateQuality(const std::vector<Contact>& contacts, const QualityRequest& request) {
  return EvaluateWrenchSpace(ContactWrenches(contacts, request), request);
}

}  // namespace dtgrasp::quality
