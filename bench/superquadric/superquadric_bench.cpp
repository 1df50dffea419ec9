// Superquadric fit benchmarks, measured side by side in one run (not a test):
//   1. LM fit time at 1k, 4k, 16k, 64k points and the ratios (linear growth expected).
//   2. Our Levenberg–Marquardt against bounded NLopt algorithms on the same normalised
//      problems, from the same three initial guesses: time and accuracy.
//   3. Decomposition (n = 6) of every procedural object, of assimp's Wuson and spider,
//      and of a 100k-triangle mesh (the mug, subdivided): time, fits, errors.
//
// Times are this thread's CPU time (clock_gettime(CLOCK_THREAD_CPUTIME_ID)), so a busy
// machine inflates them less than wall time would; everything runs on one thread.
// Usage: superquadric_bench [--quick]

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "geometry/mesh_io.h"
#include "math/rng.h"
#include "objects/procedural.h"
#include "superquadric/decomposition.h"
#include "superquadric/fit.h"
#include "superquadric/radial_distance.h"
#include "superquadric/superquadric.h"

namespace {

using namespace dtgrasp;
using namespace dtgrasp::superquadric;
// This thread's CPU time.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
};

double Seconds(Clock::time_point since) { return Clock::now() - since; }

Superquadric RandomSuperquadric(math::Rng& rng) {
  Superquadric sq;
  sq.a = Eigen::Vector3d(rng.Uniform(0.01, 0.15), rng.Uniform(0.01, 0.15), rng.Uniform(0.01, 0.15));
  sq.e1 = rng.Uniform(0.1, 2.0);
  sq.e2 = rng.Uniform(0.1, 2.0);
  const Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  sq.X_OS.setIdentity();
  sq.X_OS.linear() = q.normalized().toRotationMatrix();
  sq.X_OS.translation() = Eigen::Vector3d(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3));
  return sq;
}

std::vector<Eigen::Vector3d> NoisyPoints(const Superquadric& sq, std::size_t count, double sigma, std::uint64_t seed) {
  math::Rng rng(seed ^ 0x9E3779B97F4A7C15ULL);
  std::vector<Eigen::Vector3d> points;
  points.reserve(count);
  for (const SurfaceSample& s : SampleSurfaceRandom(sq, count, seed)) {
    points.push_back(s.p_O + sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
  }
  return points;
}

// ---- 1. scaling with the number of points -----------------------------------------------

void BenchScaling(bool quick) {
  std::printf("== LM fit time vs points (3 initial guesses, sigma 1%% of the largest semi-axis)\n");
  std::printf("%8s %10s %8s %7s %10s %12s %14s %11s\n", "points", "ms/fit", "ratio", "iters", "ms/iter",
              "iter ratio", "iter ratio/n", "ns/pt/iter");
  Superquadric sq;
  sq.a = Eigen::Vector3d(0.03, 0.05, 0.08);
  sq.e1 = 0.6;
  sq.e2 = 1.3;
  sq.X_OS.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  sq.X_OS.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  double base_fit = 0.0, base_iter = 0.0;
  for (std::size_t n : {1000, 4000, 16000, 64000}) {
    const std::vector<Eigen::Vector3d> points = NoisyPoints(sq, n, 0.01 * sq.MaxSemiAxis(), 42);
    const int repeats = std::max(1, static_cast<int>((quick ? 16000 : 128000) / n));
    FitResult fit;
    const Clock::time_point t0 = Clock::now();
    for (int k = 0; k < repeats; ++k) fit = FitSuperquadric(points);
    const double per_fit = Seconds(t0) / repeats;
    const double per_iter = per_fit / fit.total_iterations;
    if (base_fit == 0.0) base_fit = per_fit, base_iter = per_iter;
    const double size = static_cast<double>(n) / 1000.0;
    std::printf("%8zu %10.2f %8.2f %7d %10.3f %12.2f %14.2f %11.0f\n", n, 1e3 * per_fit, per_fit / base_fit,
                fit.total_iterations, 1e3 * per_iter, per_iter / base_iter, per_iter / base_iter / size,
                1e9 * per_iter / static_cast<double>(n));
  }
  std::printf("(ratios against 1000 points; linear growth = 'iter ratio/n' near 1. The iteration count\n"
              " itself varies a little with the cloud: the tolerance is on the relative cost decrease.)\n");
}

// ---- 2. LM against NLopt -------------------------------------------------------------------

// NLopt's parameter vector: a1 a2 a3 e1 e2, p_NS, and a rotation vector w with
// R_NS = R0 exp([w]) about the initial guess's axes.
struct NloptProblem {
  const internal::FitProblem* problem;
  Eigen::Matrix3d R0;
  long evaluations = 0;
};

internal::FitParams FromVector(const std::vector<double>& x, const Eigen::Matrix3d& R0) {
  internal::FitParams p;
  p.a = Eigen::Vector3d(x[0], x[1], x[2]);
  p.e1 = x[3];
  p.e2 = x[4];
  p.p_NS = Eigen::Vector3d(x[5], x[6], x[7]);
  const Eigen::Vector3d w(x[8], x[9], x[10]);
  const double angle = w.norm();
  p.R_NS = angle > 0.0 ? Eigen::Matrix3d(R0 * Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()) : R0;
  return p;
}

Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

// Right Jacobian of SO(3): R0 exp(w + dw) ~ R0 exp(w) exp(Jr(w) dw).
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d W = Hat(w);
  if (t < 1e-8) return Eigen::Matrix3d::Identity() - 0.5 * W;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / (t * t) * W + (t - std::sin(t)) / (t * t * t) * W * W;
}

double NloptCost(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* np = static_cast<NloptProblem*>(data);
  ++np->evaluations;
  const internal::FitParams p = FromVector(x, np->R0);
  const Eigen::Matrix3d R_SN = p.R_NS.transpose();
  double cost = 0.0;
  Eigen::Matrix<double, 11, 1> g = Eigen::Matrix<double, 11, 1>::Zero();
  internal::RadialDerivatives d;
  const bool want = !grad.empty();
  for (const Eigen::Vector3d& p_N : np->problem->points_N()) {
    const Eigen::Vector3d q = R_SN * (p_N - p.p_NS);
    const internal::RadialValue v = internal::EvaluateRadial(q, p.a, p.e1, p.e2, want ? &d : nullptr);
    cost += v.r * v.r;
    if (want) {
      const double s = 2.0 * v.r;
      g.segment<3>(0) += s * d.dr_da;
      g(3) += s * d.dr_de1;
      g(4) += s * d.dr_de2;
      g.segment<3>(5) += -s * (p.R_NS * d.dr_dq);
      g.segment<3>(8) += s * d.dr_dq.cross(q);
    }
  }
  if (want) {
    const Eigen::Vector3d w(x[8], x[9], x[10]);
    const Eigen::Vector3d g_w = RightJacobian(w).transpose() * Eigen::Vector3d(g.segment<3>(8));
    for (int i = 0; i < 8; ++i) grad[static_cast<std::size_t>(i)] = g(i);
    for (int i = 0; i < 3; ++i) grad[static_cast<std::size_t>(8 + i)] = g_w(i);
  }
  return cost;
}

struct Outcome {
  double seconds = 0.0;
  double rms_relative = 0.0;  // RMS radial distance / bbox diagonal
  double cost = 0.0;
  long evaluations = 0;       // passes over the points
};

Outcome RunLm(const internal::FitProblem& problem) {
  Outcome o;
  const Clock::time_point t0 = Clock::now();
  double best = 1e300;
  FitConfig config;
  for (int axis = 0; axis < 3; ++axis) {
    const internal::LmRun run = problem.RunLevenbergMarquardt(problem.InitialGuess(axis), config);
    best = std::min(best, run.cost);
    o.evaluations += run.iterations + 1;
  }
  o.seconds = Seconds(t0);
  o.cost = best;
  return o;
}

Outcome RunNlopt(const internal::FitProblem& problem, nlopt::algorithm algorithm) {
  Outcome o;
  const Clock::time_point t0 = Clock::now();
  double best = 1e300;
  for (int axis = 0; axis < 3; ++axis) {
    const internal::FitParams start = problem.InitialGuess(axis);
    NloptProblem np{&problem, start.R_NS};
    nlopt::opt opt(algorithm, 11);
    std::vector<double> lo = {internal::FitProblem::kMinSize, internal::FitProblem::kMinSize,
                              internal::FitProblem::kMinSize, kMinExponent, kMinExponent, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL,
                              -HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    std::vector<double> hi = {internal::FitProblem::kMaxSize, internal::FitProblem::kMaxSize,
                              internal::FitProblem::kMaxSize, kMaxExponent, kMaxExponent, HUGE_VAL, HUGE_VAL, HUGE_VAL,
                              HUGE_VAL, HUGE_VAL, HUGE_VAL};
    if (algorithm == nlopt::LN_BOBYQA || algorithm == nlopt::LN_SBPLX) {
      for (int i = 5; i < 8; ++i) lo[i] = -2.0, hi[i] = 2.0;
      for (int i = 8; i < 11; ++i) lo[i] = -4.0, hi[i] = 4.0;
    }
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(NloptCost, &np);
    opt.set_ftol_rel(1e-7);
    opt.set_xtol_rel(1e-7);
    opt.set_maxeval(5000);
    std::vector<double> x = {start.a.x(), start.a.y(), start.a.z(), start.e1, start.e2, start.p_NS.x(), start.p_NS.y(),
                             start.p_NS.z(), 0.0, 0.0, 0.0};
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      std::vector<double> no_gradient;
      f = NloptCost(x, no_gradient, &np);  // e.g. roundoff-limited: keep the last point
    }
    best = std::min(best, f);
    o.evaluations += np.evaluations;
  }
  o.seconds = Seconds(t0);
  o.cost = best;
  return o;
}

void BenchNlopt(bool quick) {
  const int cases = quick ? 10 : 40;
  std::printf("\n== LM vs bounded NLopt, %d random superquadrics x 2000 points, sigma 1%%, same 3 initial guesses\n", cases);
  struct Algo {
    const char* name;
    bool lm;
    nlopt::algorithm algorithm;
  };
  const std::vector<Algo> algos = {{"LM (ours)", true, nlopt::LD_LBFGS},
                                   {"NLopt LD_LBFGS", false, nlopt::LD_LBFGS},
                                   {"NLopt LD_SLSQP", false, nlopt::LD_SLSQP},
                                   {"NLopt LD_MMA", false, nlopt::LD_MMA},
                                   {"NLopt LD_TNEWTON_PRECOND_RESTART", false, nlopt::LD_TNEWTON_PRECOND_RESTART},
                                   {"NLopt LN_BOBYQA", false, nlopt::LN_BOBYQA}};
  std::vector<double> seconds(algos.size(), 0.0), rms(algos.size(), 0.0), evals(algos.size(), 0.0);
  std::vector<int> matched(algos.size(), 0);
  math::Rng rng(11);
  for (int c = 0; c < cases; ++c) {
    const Superquadric truth = RandomSuperquadric(rng);
    const std::vector<Eigen::Vector3d> points = NoisyPoints(truth, 2000, 0.01 * truth.MaxSemiAxis(), 500 + c);
    const internal::FitProblem problem(points);
    std::vector<Outcome> out;
    for (const Algo& a : algos) out.push_back(a.lm ? RunLm(problem) : RunNlopt(problem, a.algorithm));
    double best = 1e300;
    for (const Outcome& o : out) best = std::min(best, o.cost);
    const double n = static_cast<double>(points.size());
    for (std::size_t k = 0; k < algos.size(); ++k) {
      seconds[k] += out[k].seconds;
      rms[k] += std::sqrt(out[k].cost / n);
      evals[k] += static_cast<double>(out[k].evaluations);
      // "Equal accuracy": within 0.1% of the best RMS any method found on this cloud.
      if (std::sqrt(out[k].cost) <= 1.001 * std::sqrt(best)) ++matched[k];
    }
  }
  std::printf("%-34s %10s %10s %14s %12s %16s\n", "method", "ms/fit", "vs LM", "mean rms/diag", "passes/fit",
              "reached best");
  for (std::size_t k = 0; k < algos.size(); ++k) {
    std::printf("%-34s %10.2f %10.2f %13.4f%% %12.0f %11d / %d\n", algos[k].name, 1e3 * seconds[k] / cases,
                seconds[k] / seconds[0], 100.0 * rms[k] / cases, evals[k] / cases, matched[k], cases);
  }
}

// ---- 3. decomposition ----------------------------------------------------------------------

// Splits every triangle into four at its edge midpoints (shared midpoints, so the mesh
// stays closed).
geometry::TriangleMesh Subdivide(const geometry::TriangleMesh& in) {
  geometry::TriangleMesh out;
  out.vertices = in.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
  const auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    out.vertices.push_back(0.5 * (in.vertices[a] + in.vertices[b]));
    const auto id = static_cast<std::uint32_t>(out.vertices.size() - 1);
    midpoint.emplace(key, id);
    return id;
  };
  for (const geometry::Triangle& t : in.triangles) {
    const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({t[1], bc, ab});
    out.triangles.push_back({t[2], ca, bc});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

void BenchDecomposition(bool quick) {
  std::printf("\n== Decomposition, n = 6, default DecompositionConfig (%zu sampled points)\n",
              DecompositionConfig{}.sample_points);
  std::printf("%-22s %10s %10s %8s %7s %9s %10s %10s\n", "object", "triangles", "ms", "parts", "fits",
              "ms/fit", "root err", "worst leaf");
  std::vector<std::pair<std::string, geometry::TriangleMesh>> meshes;
  for (const std::string& name : objects::ObjectNames()) meshes.emplace_back(name, objects::MakeObject(name));
  for (const char* file : {"/usr/share/assimp/models/OFF/Wuson.off", "/usr/share/assimp/models/OBJ/spider.obj"}) {
    try {
      meshes.emplace_back(std::string(file).substr(std::string(file).rfind('/') + 1), geometry::LoadMesh(file).mesh);
    } catch (const std::exception& e) {
      std::printf("(skipping %s: %s)\n", file, e.what());
    }
  }
  geometry::TriangleMesh big = objects::MakeObject("mug");
  while (big.triangles.size() < 100000) big = Subdivide(big);
  meshes.emplace_back("mug subdivided", std::move(big));
  const int repeats = quick ? 1 : 3;
  for (const auto& [name, mesh] : meshes) {
    DecompositionTree tree;
    const Clock::time_point t0 = Clock::now();
    for (int k = 0; k < repeats; ++k) tree = DecomposeMesh(mesh);
    const double seconds = Seconds(t0) / repeats;
    double worst = 0.0;
    for (int id : tree.Leaves()) worst = std::max(worst, tree.nodes[static_cast<std::size_t>(id)].fit_error);
    std::printf("%-22s %10zu %10.1f %8zu %7zu %9.3f %10.4f %10.4f\n", name.c_str(), mesh.triangles.size(),
                1e3 * seconds, tree.stats.split_parts, tree.stats.fits,
                1e3 * seconds / static_cast<double>(tree.stats.fits), tree.root().fit_error, worst);
  }
  std::printf("(parts: after the split phase; errors: RMS radial distance / object diagonal)\n");
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  BenchScaling(quick);
  BenchNlopt(quick);
  BenchDecomposition(quick);
  return 0;
}
