#pragma once
// Least-squares fit of one superquadric to a point cloud (docs/method.md §3): Levenberg–
// Marquardt on the radial Euclidean distance over the 11 parameters (analytic Jacobian,
// 11 x 11 normal equations, bounds by projection with an active set), three initial
// guesses from the principal axes (each one as z_S), the best fit kept.

#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "superquadric/superquadric.h"

namespace dtgrasp::superquadric {

/// Fit parameters. Defaults suit a few hundred to tens of thousands of surface points.
struct FitConfig {
  /// Levenberg–Marquardt iterations (trial steps, each one pass over the points) per
  /// initial guess; range [1, 10000].
  int max_iterations = 100;
  /// Converged when an accepted step lowers the sum of squared distances by less than
  /// this fraction of it; range [0, 0.1).
  double function_tolerance = 1e-7;
  /// Converged when an accepted step lowers the RMS distance by less than this fraction
  /// of the points' bounding-box diagonal (an absolute floor for noise-free points, where
  /// the relative decrease stays large long after the fit is exact); range [0, 0.1).
  double rms_tolerance = 1e-6;
  /// Converged when a step moves no parameter (in the fit's normalised units: sizes and
  /// positions per bounding-box diagonal, exponents, radians) by more than this;
  /// range [0, 0.1).
  double step_tolerance = 1e-7;
  /// Initial damping, as a fraction of the largest diagonal entry of J^T J; range (0, 1e3].
  double initial_damping = 1e-3;
  /// Try each of the three principal axes as z_S and keep the best fit (true), or only
  /// the axis of largest variance (false: a third of the time).
  bool try_all_axes = true;
  /// With try_all_axes: run each initial guess this many iterations, then continue only
  /// the one with the lowest cost so far (0: run all three to convergence). Screening 3
  /// saves about a quarter of the time on complete clouds, more on partial ones, at a
  /// small risk of dropping the start that would have won (recovery test: 99.0% instead
  /// of 99.75% over 400 shapes); the decomposition's part fits use it. Range
  /// [0, max_iterations].
  int screening_iterations = 0;

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// How the kept Levenberg–Marquardt run ended. Both are normal outcomes; at the iteration
/// limit the result is the best fit found so far.
enum class FitStatus {
  kConverged,       ///< a tolerance was met (or no step could lower the cost any more)
  kIterationLimit,  ///< max_iterations trial steps were used up
  /// No fit at all: the points are coplanar, so the decomposition put a thin box over
  /// their extent in its place (never returned by FitSuperquadric, which throws).
  kFlat,
};

std::string_view ToString(FitStatus status);

struct FitResult {
  Superquadric superquadric;   ///< the fit, in the points' frame O
  double rms_distance = 0.0;   ///< RMS radial Euclidean distance of the points to it, m
  /// rms_distance divided by the diagonal of the points' axis-aligned bounding box
  /// (scale-free).
  double rms_relative = 0.0;
  double bbox_diagonal = 0.0;  ///< of the points, m
  int iterations = 0;          ///< trial steps of the kept run
  int total_iterations = 0;    ///< over all initial guesses
  int z_axis = 0;              ///< principal axis that became z_S (0 = largest variance)
  FitStatus status = FitStatus::kConverged;
};

/// Fits one superquadric to `points_O` (metres, any frame; results in the same frame).
/// Semi-axes are kept within [1e-4, 1] x the points' bounding-box diagonal, exponents
/// within [0.1, 2].
/// Scale-free: the points are normalised by their centroid and bounding-box diagonal, so
/// the same cloud in millimetres gives the same fit in millimetres. Cost per iteration
/// O(points) (11 x 11 normal equations). Deterministic.
/// Throws std::invalid_argument, naming the problem: fewer than 11 points, a non-finite
/// coordinate (with its index), all points coincident, collinear or coplanar points
/// (relative spread below 1e-7 in some direction), or a bad config.
FitResult FitSuperquadric(std::span<const Eigen::Vector3d> points_O, const FitConfig& config = {});

namespace internal {

/// Superquadric parameters in the fit's normalised frame N (p_N = (p_O - c) / s).
struct FitParams {
  Eigen::Vector3d a = Eigen::Vector3d::Ones();
  double e1 = 1.0;
  double e2 = 1.0;
  Eigen::Vector3d p_NS = Eigen::Vector3d::Zero();        ///< centre of S in N
  Eigen::Matrix3d R_NS = Eigen::Matrix3d::Identity();    ///< axes of S in N
};

struct LmRun {
  FitParams params;
  double cost = 0.0;  ///< sum of squared radial distances, normalised units
  int iterations = 0;
  FitStatus status = FitStatus::kConverged;
};

/// The fit problem on one cloud, for FitSuperquadric and for benchmarks that run other
/// optimisers on exactly the same normalised problem and initial guesses.
class FitProblem {
 public:
  /// Validates and normalises the points (throws as FitSuperquadric).
  explicit FitProblem(std::span<const Eigen::Vector3d> points_O);

  /// Bounds on the semi-axes, normalised units (multiples of the points' bounding-box
  /// diagonal). A complete superquadric has every semi-axis below half its diagonal; the
  /// upper bound keeps fits to partial surfaces (a slice of a bar) from running off to
  /// huge superquadrics that pass through the points.
  static constexpr double kMinSize = 1e-4;
  static constexpr double kMaxSize = 1.0;

  const std::vector<Eigen::Vector3d>& points_N() const { return points_N_; }
  /// Initial guess with principal axis `z_axis` (0 = largest variance, axes from the
  /// covariance about the centroid) as z_S: centre and sizes from the points' bounding
  /// box in that frame (the centroid itself is biased on partial clouds), e1 = e2 = 1.
  FitParams InitialGuess(int z_axis) const;
  /// Sum of squared radial distances (normalised units).
  double Cost(const FitParams& params) const;
  /// Levenberg–Marquardt from `start`.
  LmRun RunLevenbergMarquardt(const FitParams& start, const FitConfig& config) const;
  /// Clamps sizes and exponents to their bounds.
  static void Project(FitParams& params);
  /// The superquadric in O and its fit statistics.
  FitResult MakeResult(const LmRun& run) const;

  using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, 11>;
  /// Residuals r (n: signed radial distances) and Jacobian J (n x 11; columns a1 a2 a3,
  /// e1 e2, p_NS xyz, a rotation increment w of S about its own axes, R_NS <- R_NS
  /// exp([w]x)) at `params`; returns the sum of squares.
  double Linearise(const FitParams& params, Eigen::VectorXd& r, Jacobian& J) const;

  double scale() const { return scale_; }
  double bbox_diagonal() const { return bbox_diagonal_; }

 private:
  double Evaluate(const FitParams& params, Eigen::VectorXd* r, Jacobian* J) const;

  std::vector<Eigen::Vector3d> points_N_;
  Eigen::ArrayXd x_N_, y_N_, z_N_;  // the same points, one array per coordinate
  Eigen::Vector3d centroid_O_;
  double scale_ = 1.0;           // metres per normalised unit
  double bbox_diagonal_ = 0.0;   // metres
  Eigen::Matrix3d axes_N_;       // principal axes, columns by decreasing variance
};

}  // namespace internal

}  // namespace dtgrasp::superquadric
