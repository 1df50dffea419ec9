// quality_bench [--sets 30] [--reps 3] [--seed 1]
//
// Time per ε evaluation, fast (inner-polytope growth) vs the qhull reference, on the
// same grasp-like contact sets in one run, one core. Each set is timed `reps` times per
// method and the fastest run kept; the table gives the median and the worst over the
// sets, and the speed-up qhull/fast per set (median and smallest). "qhull QJ" is qhull
// with joggled input, GraspIt!'s option, for scale. Wrenches are built beforehand (they
// cost the same for every method).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "math/rng.h"
#include "math/statistics.h"
#include "quality/internal.h"
#include "quality/quality.h"

namespace {

using dtgrasp::math::Median;
using dtgrasp::math::Rng;
using dtgrasp::quality::Contact;
using dtgrasp::quality::Method;
using dtgrasp::quality::QualityRequest;
using dtgrasp::quality::QualityResult;
using dtgrasp::quality::WrenchMatrix;
namespace internal = dtgrasp::quality::internal;

constexpr double kPi = 3.14159265358979323846;

struct Grasp {
  std::vector<Contact> contacts;
  double max_radius = 1.0;
};

Eigen::Vector3d Unit(Rng& rng) {
  return Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
}

// Contacts on procedural objects centred at the origin, normals pointing inward.
Grasp Sphere(Rng& rng, int n) {
  Grasp g{{}, 0.05};
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = Unit(rng);
    g.contacts.push_back({0.05 * u, -u});
  }
  return g;
}

Grasp Ellipsoid(Rng& rng, int n) {
  const Eigen::Vector3d axes(rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.08), rng.Uniform(0.02, 0.08));
  Grasp g{{}, axes.maxCoeff()};
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = axes.cwiseProduct(Unit(rng));
    g.contacts.push_back({p, -p.cwiseQuotient(axes.cwiseProduct(axes)).normalized()});
  }
  return g;
}

Grasp Box(Rng& rng, int n) {
  const Eigen::Vector3d half(rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06));
  Grasp g{{}, half.norm()};
  for (int i = 0; i < n; ++i) {
    const int face = static_cast<int>(rng.Below(6));
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    Eigen::Vector3d p(rng.Uniform(-1, 1) * half.x(), rng.Uniform(-1, 1) * half.y(), rng.Uniform(-1, 1) * half.z());
    p[face / 2] = sign * half[face / 2];
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    normal[face / 2] = -sign;
    g.contacts.push_back({p, normal});
  }
  return g;
}

// A Barrett-like power grasp on a 3.5 cm cylinder: palm on one side, fingers opposite.
Grasp Cylinder(Rng& rng, int n) {
  Grasp g{{}, std::hypot(0.035, 0.06)};
  for (int i = 0; i < n; ++i) {
    const double a = i == 0 ? rng.Uniform(-0.2, 0.2) : rng.Uniform(0.55 * kPi, 1.45 * kPi);
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
    g.contacts.push_back({0.035 * radial + Eigen::Vector3d(0, 0, rng.Uniform(-0.036, 0.036)), -radial});
  }
  return g;
}

// Not force closure: a 60° cap of a sphere, all forces have f_z < 0 when mu ≤ 0.5.
Grasp Cap(Rng& rng, int n) {
  Grasp g{{}, 0.05};
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d u;
    do {
      u = Unit(rng);
    } while (u.z() < std::cos(kPi / 6));
    g.contacts.push_back({0.05 * u, -u});
  }
  return g;
}

struct Case {
  const char* name;
  std::function<Grasp(Rng&, int)> make;
  int contacts;
  double mu;
};

double Max(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
double Min(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

template <typename F>
double BestMs(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

int ArgInt(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const int sets = ArgInt(argc, argv, "--sets", 30);
  const int reps = ArgInt(argc, argv, "--reps", 3);
  const int seed = ArgInt(argc, argv, "--seed", 1);
  const std::vector<Case> cases = {
      {"ellipsoid", Ellipsoid, 5, 1.0},  {"ellipsoid", Ellipsoid, 11, 1.0}, {"ellipsoid", Ellipsoid, 15, 1.0},
      {"box", Box, 11, 1.0},             {"cylinder", Cylinder, 5, 1.0},    {"cylinder", Cylinder, 11, 1.0},
      {"cylinder", Cylinder, 15, 1.0},   {"sphere", Sphere, 11, 1.0},       {"sphere", Sphere, 15, 1.0},
      {"ellipsoid", Ellipsoid, 11, 0.5}, {"sphere", Sphere, 11, 0.5},       {"cap (not FC)", Cap, 11, 0.5},
  };
  std::printf("quality_bench: time per epsilon evaluation, %d sets per row, best of %d runs each, one core\n", sets,
              reps);
  std::printf("fast = inner-polytope growth; qhull = reference (\"qhull Qx Pp\"); QJ = joggled (GraspIt!'s option)\n");
  std::printf("times in ms: median / worst over the sets; speed-up = qhull/fast per set: median (smallest)\n\n");
  std::printf("%-13s %4s %4s %3s %5s | %7s %7s | %6s %6s | %7s %7s | %5s %6s | %15s %8s | %8s\n", "case", "ctc", "N",
              "mu", "FC", "qhull", "worst", "QJ", "worst", "fast", "worst", "iters", "facets", "speed-up", "vs QJ",
              "max|d|");
  Rng rng(static_cast<std::uint64_t>(seed));
  for (const Case& c : cases) {
    std::vector<double> t_qhull, t_qj, t_fast, speedup, speedup_qj, iters, facets;
    int force_closure = 0;
    double max_diff = 0.0;
    int n_wrenches = 0;
    for (int s = 0; s < sets; ++s) {
      const Grasp g = c.make(rng, c.contacts);
      QualityRequest request;
      request.mu = c.mu;
      request.max_radius = g.max_radius;
      const WrenchMatrix w = dtgrasp::quality::ContactWrenches(g.contacts, request);
      n_wrenches = static_cast<int>(w.cols());
      QualityResult fast, ref;
      request.method = Method::kFast;
      const double tf = BestMs(reps, [&] { fast = dtgrasp::quality::EvaluateWrenchSpace(w, request); });
      request.method = Method::kQhull;
      const double tq = BestMs(reps, [&] { ref = dtgrasp::quality::EvaluateWrenchSpace(w, request); });
      const double tj = BestMs(reps, [&] { internal::QhullHull(w, false, internal::QhullOptions::kJoggle); });
      t_fast.push_back(tf);
      t_qhull.push_back(tq);
      t_qj.push_back(tj);
      speedup.push_back(tq / tf);
      speedup_qj.push_back(tj / tf);
      iters.push_back(fast.diagnostics.iterations);
      facets.push_back(fast.diagnostics.facets_created);
      force_closure += ref.force_closure ? 1 : 0;
      max_diff = std::max(max_diff, std::abs(fast.epsilon - ref.epsilon));
    }
    char speed[32];
    std::snprintf(speed, sizeof speed, "%.0fx (%.0fx)", Median(speedup), Min(speedup));
    char speed_qj[32];
    std::snprintf(speed_qj, sizeof speed_qj, "%.0fx", Median(speedup_qj));
    std::printf("%-13s %4d %4d %3.1f %2d/%-2d | %7.2f %7.2f | %6.2f %6.2f | %7.3f %7.3f | %5.0f %6.0f | %15s %8s | %8.1e\n",
                c.name, c.contacts, n_wrenches, c.mu, force_closure, sets, Median(t_qhull), Max(t_qhull), Median(t_qj),
                Max(t_qj), Median(t_fast), Max(t_fast), Median(iters), Median(facets), speed, speed_qj, max_diff);
    std::fflush(stdout);
  }
  std::printf("\nctc = contacts; N = wrenches; FC = force-closure sets; iters, facets = fast method's rounds and\n"
              "facets created (medians); max|d| = largest |eps_fast - eps_qhull|.\n");
  return 0;
}
