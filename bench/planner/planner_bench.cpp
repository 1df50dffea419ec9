// planner_bench: the paper's experiment (issue 5), on the procedural objects, assimp's
// Wuson model (scaled to 20 cm) and four objects where naive sampling should struggle
// (bench_objects.h: a mug with a thin handle, a pan, a spray bottle, a thin plate),
// Barrett hand, spread 60°, μ 1, fast ε, one thread.
//
//   1. Multilevel vs single level (paper Fig. 4): the ε of the 1st…10th distinct grasp of
//      mode full against the best single level k chosen a posteriori (the k = 1..n whose
//      mean top-10 ε is best, missing grasps counted as ε 0), and the cost ratio full / k
//      (simulations and wall time).
//   2. Decomposition tree vs brute force on the same simulator: (a) box rays in the manner
//      of OpenRAVE's grasp set generation (2 cm grid on the faces of the AABB enlarged by
//      1 cm, inward; approach along the inward surface normal at the first hit; 4 rolls
//      every 90°), (b) random directions uniform on the sphere aimed at the centre of
//      mass (approach along the ray, random roll). The hand starts 80 mm off the surface
//      point (as the planner's standoff). At budgets of 100, 300, 1000 simulations (the
//      tree: mode full planned with PlannerConfig::max_simulations = N, which takes the
//      most promising N candidates, and "inorder" the first N of the unbudgeted plan in
//      planning order, as the budget took them before; the baselines: the first N of a
//      seeded shuffle of their candidate list): best ε, ε of the 10th distinct grasp, mean
//      ε of the top 10 distinct grasps (planner::ClusterDistinct, default DistinctConfig;
//      a missing grasp counts as 0); and the simulations and time to the first stable
//      (ε >= 0.1) grasp and to the tenth distinct stable grasp, within 1000 simulations.
//      The tree's time includes candidate generation but not the decomposition (reported
//      separately: it is made once per object and cached by the application).
//   3. Tree + local refinement (planner/refine.h) at the same total budgets (refinement's
//      simulations included; by default the rounds get 70%, refinement of the best 10
//      distinct grasps at most 40 each the rest): best ε and mean ε of the top 10 distinct
//      grasps, and its ratio to the better of the two baselines on each object.
//
// Writes a CSV (long format: part,object,method,level,budget,metric,value) and, when
// gnuplot is installed, a PNG of the two figures next to it (<csv stem>.png).
//
// Usage: planner_bench [--quick] [--refine-top K] [--refine-sims N] [--refine-share S]
//                      [--refine-algorithm cobyla|sbplx|bobyqa|neldermead] [--spacing M]
//                      [--objects NAME,NAME...] [--ceiling N] [--ceiling-refine P] [csv_path]
// (--spacing: the tree's candidate spacing, m; --objects: only these objects.)
//
//   4. With --ceiling N: how far from the best known the methods are. Per object, the mean ε
//      of the top 10 distinct grasps of the pool of every simulation the bench ran on it
//      (the full plan, box rays, random, the refined plans' grasps) and N more random ones
//      (another seed), and with --ceiling-refine P the best 20 distinct of them refined further
//      (P simulations each): a lower bound of what any method could reach. Its ratio to the
//      better baseline at each budget bounds (as far as the pool shows) the gain any
//      method can have over it there.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/mesh_io.h"
#include "geometry/triangle_mesh.h"
#include "hand/hand_model.h"
#include "math/rng.h"
#include "objects/procedural.h"
#include "planner/candidates.h"
#include "planner/planner.h"
#include "planner/ranking.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"
#include "bench_objects.h"

namespace {

using namespace dtgrasp;
using Clock = std::chrono::steady_clock;

constexpr double kThreshold = 0.1;  // ε of a stable grasp (paper)
constexpr double kStandoff = 0.08;  // m, the planner's default standoff
constexpr int kTop = 10;
constexpr std::size_t kMaxBudget = 1000;
// Part 3's refinement (--refine-top, --refine-sims, --refine-share, --refine-algorithm).
int g_refine_top = 10;
std::size_t g_refine_per_grasp = 40;
double g_refine_share = 0.3;
std::string g_refine_algorithm = "cobyla";
// --spacing: the tree's candidate spacing (CandidateConfig::spacing); --objects a,b: only those.
double g_spacing = planner::CandidateConfig{}.spacing;
// --ceiling N: part 4, N more random simulations per object pooled with every other one.
std::size_t g_ceiling = 0;
// --ceiling-refine P: part 4 also refines the pool's best kCeilingRefined distinct grasps, P
// simulations each (with --refine-algorithm's algorithm).
std::size_t g_ceiling_refine = 0;
constexpr std::size_t kCeilingRefined = 20;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Object {
  std::string name;
  geometry::TriangleMesh mesh;
};

// ---- CSV -----------------------------------------------------------------------------------

struct Csv {
  std::ostringstream out;
  Csv() { out << "part,object,method,level,budget,metric,value\n"; }
  void Row(const std::string& part, const std::string& object, const std::string& method, int level, long budget,
           const std::string& metric, double value) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    out << part << ',' << object << ',' << method << ',' << level << ',' << budget << ',' << metric << ',' << buf
        << '\n';
  }
};

// ---- metrics of a sequence of simulations ----------------------------------------------------

// Simulations in the order they were run, with the wall time (from the start of the method,
// candidate generation included) at the end of each.
struct Run {
  std::vector<planner::Evaluation> evals;
  std::vector<double> t;
};

bool Stable(const planner::Evaluation& e) { return e.force_closure() && e.epsilon() >= kThreshold; }

// ε of the distinct grasps of the first n simulations, best first.
// The indices of the distinct grasps among the first n evaluations, best first (ranked and
// clustered as the planner does).
std::vector<std::size_t> DistinctIndices(const std::vector<planner::Evaluation>& evals, std::size_t n) {
  const std::vector<planner::Evaluation> prefix(evals.begin(), evals.begin() + static_cast<long>(std::min(n, evals.size())));
  const std::vector<std::size_t> ranked = planner::Rank(prefix);
  std::vector<planner::GraspPose> poses;
  poses.reserve(ranked.size());
  for (std::size_t i : ranked) poses.push_back({prefix[i].result.X_OH, prefix[i].result.joint_values});
  const std::vector<std::size_t> leader = planner::ClusterDistinct(poses, planner::DistinctConfig{});
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < ranked.size(); ++i)
    if (leader[i] == i) out.push_back(ranked[i]);
  return out;
}

std::vector<double> DistinctEpsilons(const std::vector<planner::Evaluation>& evals, std::size_t n) {
  std::vector<double> eps;
  for (std::size_t i : DistinctIndices(evals, n)) eps.push_back(evals[i].epsilon());
  return eps;
}

double At(const std::vector<double>& v, std::size_t i) { return i < v.size() ? v[i] : 0.0; }
double MeanTop(const std::vector<double>& v) {
  double s = 0.0;
  for (int i = 0; i < kTop; ++i) s += At(v, static_cast<std::size_t>(i));
  return s / kTop;
}

// 1-based simulation count at which the first stable grasp / the tenth distinct stable grasp
// appeared (nullopt: not within the run).
struct Milestones {
  std::optional<std::size_t> first, tenth;
  double t_first = 0.0, t_tenth = 0.0;
};

Milestones FindMilestones(const Run& run) {
  Milestones m;
  std::vector<std::size_t> stable;  // indices of stable simulations so far
  for (std::size_t i = 0; i < run.evals.size(); ++i) {
    if (!Stable(run.evals[i])) continue;
    if (!m.first) {
      m.first = i + 1;
      m.t_first = run.t[i];
    }
    stable.push_back(i);
    if (stable.size() < static_cast<std::size_t>(kTop)) continue;
    // Distinct among the stable ones so far, ranked as the planner ranks (ε desc, ties by order).
    std::vector<std::size_t> order = stable;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return run.evals[a].epsilon() > run.evals[b].epsilon();
    });
    std::vector<planner::GraspPose> poses;
    for (std::size_t j : order) poses.push_back({run.evals[j].result.X_OH, run.evals[j].result.joint_values});
    const std::vector<std::size_t> leader = planner::ClusterDistinct(poses, planner::DistinctConfig{});
    std::size_t leaders = 0;
    for (std::size_t j = 0; j < leader.size(); ++j) leaders += leader[j] == j;
    if (leaders >= static_cast<std::size_t>(kTop)) {
      m.tenth = i + 1;
      m.t_tenth = run.t[i];
      break;
    }
  }
  return m;
}

// ---- brute-force samplers --------------------------------------------------------------------

struct Hit {
  double t = 0.0;
  std::size_t triangle = 0;
};

// Nearest hit of the ray o + t d (t > 0) with the mesh (Möller–Trumbore, both sides).
std::optional<Hit> Raycast(const geometry::TriangleMesh& mesh, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<Hit> best;
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& tri = mesh.triangles[k];
    const Eigen::Vector3d& p0 = mesh.vertices[tri[0]];
    const Eigen::Vector3d e1 = mesh.vertices[tri[1]] - p0;
    const Eigen::Vector3d e2 = mesh.vertices[tri[2]] - p0;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = o - p0;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = e2.dot(q) * inv;
    if (t <= 1e-9) continue;
    if (!best || t < best->t) best = Hit{t, k};
  }
  return best;
}

// A thumb direction orthogonal to `approach`, from the world axis least aligned with it.
Eigen::Vector3d BaseThumb(const Eigen::Vector3d& approach) {
  Eigen::Index k = 0;
  approach.cwiseAbs().minCoeff(&k);
  return approach.cross(Eigen::Vector3d::Unit(k)).normalized();
}

Eigen::Isometry3d HandPose(const hand::GraspSettings& settings, const Eigen::Vector3d& origin,
                           const Eigen::Vector3d& approach, double roll) {
  const Eigen::Vector3d thumb = (Eigen::AngleAxisd(roll, approach) * BaseThumb(approach)).normalized();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = planner::HandRotation(settings, approach, thumb - thumb.dot(approach) * approach);
  X.translation() = origin;
  return X;
}

// (a) OpenRAVE-style box rays. Returns the start poses (unshuffled) and the number of rays.
std::vector<Eigen::Isometry3d> BoxRayPoses(const sim::SimModel& model, const hand::GraspSettings& settings,
                                           std::size_t* rays, std::size_t* hits,
                                           std::size_t* back_faces) {
  const geometry::TriangleMesh& mesh = model.mesh();
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const Eigen::Vector3d lo = box.min().array() - 0.01, hi = box.max().array() + 0.01;
  constexpr double kStep = 0.02;
  std::vector<Eigen::Isometry3d> poses;
  *rays = *hits = *back_faces = 0;
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    const int nu = static_cast<int>(std::floor((hi[u] - lo[u]) / kStep + 1e-9)) + 1;
    const int nv = static_cast<int>(std::floor((hi[v] - lo[v]) / kStep + 1e-9)) + 1;
    const double ou = lo[u] + 0.5 * ((hi[u] - lo[u]) - (nu - 1) * kStep);
    const double ov = lo[v] + 0.5 * ((hi[v] - lo[v]) - (nv - 1) * kStep);
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d dir = (side == 0 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(a);  // inward
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
          Eigen::Vector3d o;
          o[a] = side == 0 ? lo[a] : hi[a];
          o[u] = ou + i * kStep;
          o[v] = ov + j * kStep;
          ++*rays;
          const std::optional<Hit> hit = Raycast(mesh, o, dir);
          if (!hit) continue;
          Eigen::Vector3d n = model.triangle_normals()[hit->triangle];
          // A back face first (a mesh not consistently wound): take the side the ray sees.
          if (n.dot(dir) > 0.0) {
            n = -n;
            ++*back_faces;
          }
          ++*hits;
          const Eigen::Vector3d p = o + hit->t * dir;
          for (int r = 0; r < 4; ++r)
            poses.push_back(HandPose(settings, p + kStandoff * n, -n, r * 0.5 * std::numbers::pi));
        }
    }
  }
  return poses;
}

// (b) random directions on the sphere aimed at the centre of mass, random roll.
std::vector<Eigen::Isometry3d> RandomPoses(const sim::SimModel& model, const hand::GraspSettings& settings,
                                           std::size_t count, std::uint64_t seed) {
  math::Rng rng(seed);
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Vector3d c = model.p_OCm();
  const double far = model.max_radius() + 0.05;
  for (std::size_t i = 0; i < count; ++i) {
    Eigen::Vector3d d;
    do d = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    while (d.norm() < 1e-9);
    d.normalize();  // from the centre outwards
    const Eigen::Vector3d o = c + far * d;
    const std::optional<Hit> hit = Raycast(model.mesh(), o, -d);
    const Eigen::Vector3d origin = hit ? Eigen::Vector3d(o - hit->t * d + kStandoff * d)
                                       : Eigen::Vector3d(c + (model.max_radius() + kStandoff) * d);
    poses.push_back(HandPose(settings, origin, -d, rng.Uniform(0.0, 2.0 * std::numbers::pi)));
  }
  return poses;
}

void Shuffle(std::vector<Eigen::Isometry3d>& v, std::uint64_t seed) {
  math::Rng rng(seed);
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.Below(i)]);
}

// Simulates the first n poses. The time of each includes its share of the generation of
// the list (generation_seconds / poses.size() per candidate, as if generated lazily: the
// bench's ray casting is brute force over all triangles, so charging it up front would
// measure that, not the method).
Run Simulate(const sim::SimModel& model, const std::vector<Eigen::Isometry3d>& poses, std::size_t n,
             double generation_seconds) {
  Run run;
  const auto t0 = Clock::now();  // the SimData (ODE's collision tree) is counted, as in Plan
  sim::SimData data(model);
  sim::EvalRequest req;  // spread: the preset (60°), μ 1, fast ε
  const hand::GraspSettings& settings = model.hand().settings();
  for (std::size_t i = 0; i < std::min(n, poses.size()); ++i) {
    req.X_OH = poses[i];
    planner::Evaluation e;
    e.candidate.id = {0, static_cast<int>(i), 0};
    e.candidate.X_OH = poses[i];
    // The rest of the candidate, for part 4's refinement: the pose starts kStandoff off the
    // surface point it aims at.
    e.candidate.approach_O = poses[i].linear() * settings.approach_axis_H;
    e.candidate.thumb_O = poses[i].linear() * settings.thumb_axis_H;
    e.candidate.nhat_OA = -e.candidate.approach_O;
    e.candidate.p_OA = poses[i].translation() + kStandoff * e.candidate.approach_O;
    e.candidate.spread = settings.spread_preset;
    e.result = sim::Evaluate(model, data, req);
    run.evals.push_back(std::move(e));
    run.t.push_back(generation_seconds * static_cast<double>(i + 1) / static_cast<double>(poses.size()) +
                    Seconds(t0, Clock::now()));
  }
  return run;
}

// ---- the tree planner --------------------------------------------------------------------------

planner::PlannerConfig BaseConfig() {
  planner::PlannerConfig c;
  c.threshold = kThreshold;
  c.top = kTop;
  c.compute_volume = false;
  c.threads = 1;
  c.candidates.spacing = g_spacing;
  return c;
}

// Plan with per-simulation timestamps (one thread: callbacks come in planning order).
Run PlanRun(const sim::SimModel& model, const superquadric::DecompositionTree& tree, planner::PlannerConfig config,
            planner::PlanResult* out) {
  config.threads = 1;
  Run run;
  std::vector<double> stamps;
  std::size_t last = 0;
  const auto t0 = Clock::now();
  planner::PlanResult r = planner::Plan(model, tree, config, [&](const planner::PlanProgress& p) {
    if (p.simulated > last) {
      last = p.simulated;
      stamps.push_back(Seconds(t0, Clock::now()));
    }
  });
  run.evals = r.evaluations;
  run.t = stamps;
  run.t.resize(run.evals.size(), run.t.empty() ? 0.0 : run.t.back());
  if (out) *out = std::move(r);
  return run;
}

std::string Opt(const std::optional<std::size_t>& v) { return v ? std::to_string(*v) : std::string("-"); }
std::string OptT(const std::optional<std::size_t>& v, double t) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", t);
  return buf;
}

double GeoMean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += std::log(x);
  return std::exp(s / static_cast<double>(v.size()));
}

// ---- gnuplot -------------------------------------------------------------------------------------

bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void Plot(const std::filesystem::path& png, const std::vector<std::string>& objects,
          const std::vector<std::vector<double>>& full_eps, const std::vector<std::vector<double>>& level_eps,
          const std::vector<long>& budgets, const std::map<std::string, std::vector<double>>& mean10_by_method) {
  if (!HaveGnuplot()) {
    std::printf("\ngnuplot not found: skipping the figure %s (apt-get install gnuplot-nox)\n", png.c_str());
    return;
  }
  const std::filesystem::path script = std::filesystem::path(png).replace_extension(".gp");
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 1600,700 font 'sans,10'\nset output '" << png.string() << "'\n";
  // Fig. 4: mean over objects of the ε of the i-th distinct grasp.
  gp << "$fig4 << EOD\n";
  for (int i = 0; i < kTop; ++i) {
    double f = 0, l = 0;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      f += At(full_eps[o], static_cast<std::size_t>(i));
      l += At(level_eps[o], static_cast<std::size_t>(i));
    }
    gp << i + 1 << ' ' << f / objects.size() << ' ' << l / objects.size() << '\n';
  }
  gp << "EOD\n$budget << EOD\n";
  for (std::size_t b = 0; b < budgets.size(); ++b) {
    gp << budgets[b];
    for (const char* m : {"tree", "boxray", "random", "refine"}) gp << ' ' << mean10_by_method.at(m)[b];
    gp << '\n';
  }
  gp << "EOD\n";
  gp << "set multiplot layout 1,2\n"
        "set title 'Multilevel (full) vs best single level, mean over " << objects.size() << " objects'\n"
        "set xlabel 'i-th distinct grasp'\nset ylabel 'epsilon'\nset xrange [0.5:10.5]\nset yrange [0:*]\n"
        "set key top right\nset grid\n"
        "plot $fig4 using 1:2 with linespoints lw 2 pt 7 title 'full (all levels)', "
        "$fig4 using 1:3 with linespoints lw 2 pt 5 title 'best single level (a posteriori)'\n"
        "set title 'Mean epsilon of the top 10 distinct grasps vs simulation budget, mean over objects'\n"
        "set xlabel 'simulations'\nset logscale x\nset xrange [*:*]\nset key bottom right\n"
        "plot $budget using 1:2 with linespoints lw 2 pt 7 title 'decomposition tree (full)', "
        "$budget using 1:3 with linespoints lw 2 pt 5 title 'box rays (OpenRAVE-style)', "
        "$budget using 1:4 with linespoints lw 2 pt 9 title 'random directions to CoM', "
        "$budget using 1:5 with linespoints lw 2 pt 11 title 'tree + refinement'\n"
        "unset multiplot\n";
  gp.close();
  const std::string cmd = "gnuplot '" + script.string() + "'";
  if (std::system(cmd.c_str()) == 0)
    std::printf("\nfigure: %s (script %s)\n", png.c_str(), script.c_str());
  else
    std::printf("\ngnuplot failed on %s: no figure\n", script.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string only;  // comma-separated object names, empty: all
  std::filesystem::path csv_path = "planner_bench.csv";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick")
      quick = true;
    else if (a == "--refine-top" && i + 1 < argc)
      g_refine_top = std::atoi(argv[++i]);
    else if (a == "--refine-sims" && i + 1 < argc)
      g_refine_per_grasp = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (a == "--refine-share" && i + 1 < argc)
      g_refine_share = std::atof(argv[++i]);
    else if (a == "--refine-algorithm" && i + 1 < argc)
      g_refine_algorithm = argv[++i];
    else if (a == "--spacing" && i + 1 < argc)
      g_spacing = std::atof(argv[++i]);
    else if (a == "--ceiling" && i + 1 < argc)
      g_ceiling = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (a == "--ceiling-refine" && i + 1 < argc)
      g_ceiling_refine = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (a == "--objects" && i + 1 < argc)
      only = argv[++i];
    else if (a == "-h" || a == "--help") {
      std::printf("usage: planner_bench [--quick] [--refine-top K] [--refine-sims N] [--refine-share S] "
                  "[--refine-algorithm A] [--spacing M] [--objects NAME,NAME...] [--ceiling N] [--ceiling-refine P] [csv_path (default ./planner_bench.csv)]\n");
      return 0;
    } else
      csv_path = a;
  }
  const auto t_all = Clock::now();
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  const hand::GraspSettings& settings = hand->settings();

  std::vector<Object> objects;
  std::vector<std::string> names;
  if (quick)
    names = {"box", "cylinder", "mug"};
  else
    for (const std::string& n : objects::ObjectNames())
      if (n != "superquadric") names.push_back(n);  // a superquadric is trivially one node
  for (const std::string& n : names) objects.push_back({n, objects::MakeObject(n)});
  {
    const char* wuson = "/usr/share/assimp/models/OFF/Wuson.off";
    try {
      geometry::TriangleMesh m = geometry::LoadMesh(wuson).mesh;
      const Eigen::AlignedBox3d b = m.Bounds();
      const double size = b.sizes().maxCoeff();
      Eigen::Affine3d X = Eigen::Affine3d::Identity();
      X.scale(0.2 / size);
      X.translate(-b.center());
      geometry::Transform(m, X);
      std::printf("Wuson: %s, largest extent %.3f file units, scaled by %.4f to 0.200 m, centred\n", wuson, size,
                  0.2 / size);
      objects.push_back({"wuson", std::move(m)});
    } catch (const std::exception& e) {
      std::printf("Wuson not loaded (%s): skipped\n", e.what());
    }
  }
  if (!quick) {
    for (bench::BenchObject& o : bench::HardObjects()) objects.push_back({o.name, std::move(o.mesh)});
  }
  if (!only.empty()) {
    const std::string list = "," + only + ",";
    std::erase_if(objects, [&](const Object& o) { return list.find("," + o.name + ",") == std::string::npos; });
  }
  const std::vector<long> budgets = quick ? std::vector<long>{100, 300} : std::vector<long>{100, 300, 1000};
  const std::size_t max_budget = static_cast<std::size_t>(budgets.back());

  std::printf("planner_bench%s: Barrett hand, spread 60 deg, mu 1, fast eps, 1 thread, standoff 80 mm, "
              "stable eps >= %.1f, distinct: default DistinctConfig; %zu objects\n",
              quick ? " --quick" : "", kThreshold, objects.size());

  Csv csv;
  std::vector<std::string> obj_names;
  std::vector<std::vector<double>> fig_full, fig_level;
  std::vector<double> sim_ratios, time_ratios;
  int better_secondary = 0, better_mean = 0;
  std::map<std::string, std::vector<std::vector<double>>> mean10;  // method -> object -> per budget
  std::map<std::string, std::vector<std::vector<double>>> best_eps, tenth_eps;
  std::map<std::string, std::vector<Milestones>> milestones;
  std::ostringstream table1, table2, table3, table4;
  std::vector<double> ceilings;  // part 4, per object
  std::vector<double> ceilings_sampled;  // the same before --ceiling-refine
  char line[512];

  for (const Object& obj : objects) {
    const auto t_obj = Clock::now();
    // SimModel orients the winding outward (the Wuson is wound inside out and open);
    // every sampler below works on model.mesh().
    const sim::SimModel model(hand, obj.mesh);
    const auto td = Clock::now();
    const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(model.mesh(), {});
    const double decomp_s = Seconds(td, Clock::now());
    obj_names.push_back(obj.name);
    csv.Row("setup", obj.name, "tree", 0, 0, "decomposition_s", decomp_s);
    csv.Row("setup", obj.name, "-", 0, 0, "triangles", static_cast<double>(model.mesh().triangles.size()));

    // ---- 1. full vs single levels
    planner::PlanResult full;
    planner::PlannerConfig cfg = BaseConfig();
    cfg.mode = planner::Mode::kFull;
    const Run full_run = PlanRun(model, tree, cfg, &full);
    std::vector<double> full_eps;
    for (const planner::Grasp& g : full.grasps) full_eps.push_back(g.epsilon);
    int best_k = 1;
    double best_mean = -1.0;
    planner::PlanResult best_level;
    for (int k = 1; k <= tree.levels(); ++k) {
      planner::PlannerConfig c = BaseConfig();
      c.mode = planner::Mode::kLevel;
      c.level = k;
      planner::PlanResult r;
      PlanRun(model, tree, c, &r);
      std::vector<double> eps;
      for (const planner::Grasp& g : r.grasps) eps.push_back(g.epsilon);
      const double m = MeanTop(eps);
      csv.Row("levels", obj.name, "level", k, 0, "mean_top10_eps", m);
      csv.Row("levels", obj.name, "level", k, 0, "simulations", static_cast<double>(r.stats.simulated));
      csv.Row("levels", obj.name, "level", k, 0, "seconds", r.stats.seconds);
      if (m > best_mean) {
        best_mean = m;
        best_k = k;
        best_level = std::move(r);
      }
    }
    std::vector<double> level_eps;
    for (const planner::Grasp& g : best_level.grasps) level_eps.push_back(g.epsilon);
    fig_full.push_back(full_eps);
    fig_level.push_back(level_eps);
    for (int i = 0; i < kTop; ++i) {
      csv.Row("fig4", obj.name, "full", 0, 0, "eps_rank" + std::to_string(i + 1), At(full_eps, i));
      csv.Row("fig4", obj.name, "level", best_k, 0, "eps_rank" + std::to_string(i + 1), At(level_eps, i));
    }
    const double sr = static_cast<double>(full.stats.simulated) / std::max<std::size_t>(1, best_level.stats.simulated);
    const double tr = full.stats.seconds / std::max(1e-9, best_level.stats.seconds);
    sim_ratios.push_back(sr);
    time_ratios.push_back(tr);
    csv.Row("fig4", obj.name, "full", 0, 0, "simulations", static_cast<double>(full.stats.simulated));
    csv.Row("fig4", obj.name, "full", 0, 0, "seconds", full.stats.seconds);
    csv.Row("fig4", obj.name, "level", best_k, 0, "simulations", static_cast<double>(best_level.stats.simulated));
    csv.Row("fig4", obj.name, "level", best_k, 0, "seconds", best_level.stats.seconds);
    double sec_full = 0, sec_level = 0;
    for (int i = 1; i < kTop; ++i) {
      sec_full += At(full_eps, i);
      sec_level += At(level_eps, i);
    }
    better_secondary += sec_full >= sec_level;
    better_mean += MeanTop(full_eps) >= MeanTop(level_eps);
    std::snprintf(line, sizeof line, "%-10s %7zu %6.1f | full %5zu sims %6.2f s | best level k=%d %5zu sims %6.2f s | x%5.2f sims x%5.2f time | mean10 %.3f vs %.3f\n",
                  obj.name.c_str(), model.mesh().triangles.size(), decomp_s, full.stats.simulated, full.stats.seconds,
                  best_k, best_level.stats.simulated, best_level.stats.seconds, sr, tr, MeanTop(full_eps),
                  MeanTop(level_eps));
    table1 << line;
    std::string row = "  " + obj.name + std::string(10 - std::min<std::size_t>(10, obj.name.size()), ' ') + " full    ";
    for (int i = 0; i < kTop; ++i) {
      std::snprintf(line, sizeof line, " %.3f", At(full_eps, i));
      row += line;
    }
    std::snprintf(line, sizeof line, "\n  %-10s level=%d ", "", best_k);
    row += line;
    for (int i = 0; i < kTop; ++i) {
      std::snprintf(line, sizeof line, " %.3f", At(level_eps, i));
      row += line;
    }
    table1 << row << "\n";

    // ---- 2. tree vs brute force at equal budgets
    std::map<std::string, Run> runs;
    // The tree is planned at each budget: the budget chooses which candidates it takes
    // (PlannerConfig::max_simulations), so a smaller budget's plan is not a prefix of a
    // larger one's. runs["tree"] is the largest budget's (the milestones).
    std::map<long, Run> tree_at;
    for (long b : budgets) {
      planner::PlannerConfig c = BaseConfig();
      c.mode = planner::Mode::kFull;
      c.max_simulations = static_cast<std::size_t>(b);
      tree_at[b] = PlanRun(model, tree, c, nullptr);
    }
    runs["tree"] = tree_at.at(budgets.back());
    // The same plan taking the first N candidates in planning order (the root's first),
    // as the budget did before it chose the most promising: the unbudgeted plan's prefix.
    runs["inorder"] = full_run;
    std::size_t rays = 0, hits = 0, back_faces = 0, boxray_total = 0;
    double boxray_gen = 0.0, random_gen = 0.0;
    {
      const auto t0 = Clock::now();
      std::vector<Eigen::Isometry3d> poses = BoxRayPoses(model, settings, &rays, &hits, &back_faces);
      boxray_total = poses.size();
      Shuffle(poses, 1);
      boxray_gen = Seconds(t0, Clock::now());
      runs["boxray"] = Simulate(model, poses, max_budget, boxray_gen);
    }
    {
      const auto t0 = Clock::now();
      const std::vector<Eigen::Isometry3d> poses = RandomPoses(model, settings, max_budget, 2);
      random_gen = Seconds(t0, Clock::now());
      runs["random"] = Simulate(model, poses, max_budget, random_gen);
    }
    // ---- 3. tree + refinement at the same total budgets
    std::vector<planner::Evaluation> refined_grasps;  // for part 4's pool
    {
      std::vector<double> per_budget_mean, per_budget_best;
      for (long b : budgets) {
        planner::PlannerConfig c = BaseConfig();
        c.mode = planner::Mode::kFull;
        c.max_simulations = static_cast<std::size_t>(b);
        c.refine.top = g_refine_top;
        c.refine.per_grasp = g_refine_per_grasp;
        c.refine.budget_share = g_refine_share;
        c.refine.algorithm = planner::ParseRefineAlgorithm(g_refine_algorithm);
        planner::PlanResult r;
        PlanRun(model, tree, c, &r);
        std::vector<double> eps;
        for (const planner::Grasp& g : r.grasps) {
          eps.push_back(g.epsilon);
          refined_grasps.push_back(planner::Evaluation{g.candidate, g.result});
        }
        per_budget_mean.push_back(MeanTop(eps));
        per_budget_best.push_back(At(eps, 0));
        const std::size_t n = r.stats.simulated + r.stats.refinement_simulations;
        csv.Row("budget", obj.name, "refine", 0, b, "simulations", static_cast<double>(n));
        csv.Row("budget", obj.name, "refine", 0, b, "refinement_simulations", static_cast<double>(r.stats.refinement_simulations));
        csv.Row("budget", obj.name, "refine", 0, b, "best_eps", At(eps, 0));
        csv.Row("budget", obj.name, "refine", 0, b, "mean_top10_eps", MeanTop(eps));
        std::snprintf(line, sizeof line, "  %-7s %5ld %5zu | %.3f  %.3f  %.3f | refined %zu of %zu improved, %zu sims\n", "refine",
                      b, n, At(eps, 0), At(eps, kTop - 1), MeanTop(eps), r.stats.refined_improved, r.stats.refined,
                      r.stats.refinement_simulations);
        table4 << obj.name << line;
      }
      mean10["refine"].push_back(per_budget_mean);
      best_eps["refine"].push_back(per_budget_best);
    }
    // ---- 4. the pool's top 10
    if (g_ceiling > 0) {
      std::vector<planner::Evaluation> pool = full_run.evals;
      for (const char* m : {"boxray", "random"}) pool.insert(pool.end(), runs[m].evals.begin(), runs[m].evals.end());
      pool.insert(pool.end(), refined_grasps.begin(), refined_grasps.end());
      const Run more = Simulate(model, RandomPoses(model, settings, g_ceiling, 3), g_ceiling, 0.0);
      pool.insert(pool.end(), more.evals.begin(), more.evals.end());
      ceilings_sampled.push_back(MeanTop(DistinctEpsilons(pool, pool.size())));
      csv.Row("ceiling", obj.name, "sampled", 0, static_cast<long>(pool.size()), "mean_top10_eps", ceilings_sampled.back());
      if (g_ceiling_refine > 0) {
        // The pool's best distinct grasps, each searched further (the planner's refinement,
        // g_ceiling_refine simulations each): better grasps than sampling found, if any.
        planner::RefineConfig rc;
        rc.top = 1;
        rc.per_grasp = g_ceiling_refine;
        rc.algorithm = planner::ParseRefineAlgorithm(g_refine_algorithm);  // as part 3's
        const planner::PlannerConfig pc = BaseConfig();
        sim::SimData data(model);
        const std::vector<std::size_t> best = DistinctIndices(pool, pool.size());
        std::vector<planner::Evaluation> found;
        for (std::size_t k = 0; k < std::min<std::size_t>(best.size(), kCeilingRefined); ++k) {
          const planner::Evaluation& e = pool[best[k]];
          const planner::Refinement r =
              planner::RefineGrasp(e.candidate, e.result, g_ceiling_refine, rc, model.hand(),
                                   [&](const planner::Candidate& c) { return planner::EvaluateCandidate(model, data, c, pc); });
          if (r.improved) found.push_back(planner::Evaluation{r.candidate, r.result});
        }
        pool.insert(pool.end(), found.begin(), found.end());
      }
      const double ceiling = MeanTop(DistinctEpsilons(pool, pool.size()));
      ceilings.push_back(ceiling);
      csv.Row("ceiling", obj.name, "pool", 0, static_cast<long>(pool.size()), "mean_top10_eps", ceiling);
    }
    csv.Row("setup", obj.name, "boxray", 0, 0, "rays", static_cast<double>(rays));
    csv.Row("setup", obj.name, "boxray", 0, 0, "candidates", static_cast<double>(boxray_total));
    csv.Row("setup", obj.name, "tree", 0, 0, "candidates", static_cast<double>(full.stats.generated));
    std::snprintf(line, sizeof line, "%s (%zu tri; tree: %zu candidates, decomposition %.1f s; box rays: %zu rays, %zu hit (%zu on a back face), %zu candidates; watertight %s; generation box rays %.3f s, random %.3f s)\n",
                  obj.name.c_str(), model.mesh().triangles.size(), full.stats.generated, decomp_s, rays, hits,
                  back_faces, boxray_total, model.watertight() ? "yes" : "no", boxray_gen, random_gen);
    table2 << line;
    for (const char* m : {"tree", "inorder", "boxray", "random"}) {
      const Run& run = runs[m];
      std::vector<double> per_budget_mean, per_budget_best, per_budget_tenth;
      for (long b : budgets) {
        const Run& at = std::string(m) == "tree" ? tree_at.at(b) : run;
        const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(b), at.evals.size());
        const std::vector<double> eps = DistinctEpsilons(at.evals, n);
        std::size_t stable = 0;
        for (double e : eps) stable += e >= kThreshold;
        per_budget_mean.push_back(MeanTop(eps));
        per_budget_best.push_back(At(eps, 0));
        per_budget_tenth.push_back(At(eps, kTop - 1));
        csv.Row("budget", obj.name, m, 0, b, "simulations", static_cast<double>(n));
        csv.Row("budget", obj.name, m, 0, b, "best_eps", At(eps, 0));
        csv.Row("budget", obj.name, m, 0, b, "eps_10th", At(eps, kTop - 1));
        csv.Row("budget", obj.name, m, 0, b, "mean_top10_eps", MeanTop(eps));
        csv.Row("budget", obj.name, m, 0, b, "distinct_stable", static_cast<double>(stable));
        std::snprintf(line, sizeof line, "  %-7s %5ld %5zu | %.3f  %.3f  %.3f | %4zu\n", m, b, n, At(eps, 0),
                      At(eps, kTop - 1), MeanTop(eps), stable);
        table2 << line;
      }
      mean10[m].push_back(per_budget_mean);
      best_eps[m].push_back(per_budget_best);
      tenth_eps[m].push_back(per_budget_tenth);
      const Milestones ms = FindMilestones(run);
      milestones[m].push_back(ms);
      csv.Row("milestones", obj.name, m, 0, static_cast<long>(run.evals.size()), "sims_to_first_stable",
              ms.first ? static_cast<double>(*ms.first) : std::numeric_limits<double>::quiet_NaN());
      csv.Row("milestones", obj.name, m, 0, static_cast<long>(run.evals.size()), "s_to_first_stable",
              ms.first ? ms.t_first : std::numeric_limits<double>::quiet_NaN());
      csv.Row("milestones", obj.name, m, 0, static_cast<long>(run.evals.size()), "sims_to_10th_distinct_stable",
              ms.tenth ? static_cast<double>(*ms.tenth) : std::numeric_limits<double>::quiet_NaN());
      csv.Row("milestones", obj.name, m, 0, static_cast<long>(run.evals.size()), "s_to_10th_distinct_stable",
              ms.tenth ? ms.t_tenth : std::numeric_limits<double>::quiet_NaN());
      std::snprintf(line, sizeof line, "%-10s %-7s %5zu | %6s %8s | %6s %8s\n", obj.name.c_str(), m, run.evals.size(),
                    Opt(ms.first).c_str(), OptT(ms.first, ms.t_first).c_str(), Opt(ms.tenth).c_str(),
                    OptT(ms.tenth, ms.t_tenth).c_str());
      table3 << line;
    }
    std::fprintf(stderr, "[%s done in %.1f s]\n", obj.name.c_str(), Seconds(t_obj, Clock::now()));
  }

  // ---- print
  std::printf("\n== 1. Multilevel (full) vs the best single level chosen a posteriori (paper Fig. 4)\n");
  std::printf("object        tris decomp_s | cost of full and of the best level k | ratio full/k | mean eps of top 10 (full vs k)\n");
  std::printf("   eps of the 1st..10th distinct grasp (0.000 = no such grasp)\n");
  std::printf("%s", table1.str().c_str());
  std::printf("summary: cost full / best level: simulations x%.2f, time x%.2f (geometric means over %zu objects; paper: ~2x)\n",
              GeoMean(sim_ratios), GeoMean(time_ratios), sim_ratios.size());
  std::printf("         full's 2nd..10th grasps (sum of eps) >= the best level's on %d of %zu objects; mean top-10 eps >= on %d of %zu\n",
              better_secondary, objects.size(), better_mean, objects.size());

  std::printf("\n== 2. Decomposition tree vs brute force at equal simulation budgets\n");
  std::printf("  sims: simulations actually run at that budget (fewer when a method has fewer candidates)\n");
  std::printf("  method  budget  sims |  best  10th  mean10 | distinct stable (eps >= 0.1)\n");
  std::printf("%s", table2.str().c_str());
  std::printf("\n   time to stable grasps, within %zu simulations ('-': not reached; time: the tree's from the start of Plan, candidate generation included;\n"
              "   the baselines' simulation time plus their amortised share of candidate generation)\n",
              max_budget);
  std::printf("object     method   sims | first stable: sims  s | 10th distinct stable: sims  s\n");
  std::printf("%s", table3.str().c_str());

  std::printf("\nsummary (over %zu objects): mean over objects of mean-top-10 eps | ratio tree/baseline (geometric mean over objects where both > 0)\n",
              objects.size());
  std::map<std::string, std::vector<double>> mean_by_method;
  for (std::size_t b = 0; b < budgets.size(); ++b) {
    std::map<std::string, double> avg;
    for (const char* m : {"tree", "inorder", "boxray", "random"}) {
      double s = 0;
      for (const auto& v : mean10[m]) s += v[b];
      avg[m] = s / static_cast<double>(objects.size());
      mean_by_method[m].push_back(avg[m]);
    }
    std::vector<double> r_box, r_rand, rb_box, rb_rand, r_order;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      if (mean10["tree"][o][b] > 0 && mean10["inorder"][o][b] > 0) r_order.push_back(mean10["tree"][o][b] / mean10["inorder"][o][b]);
      if (mean10["tree"][o][b] > 0 && mean10["boxray"][o][b] > 0) r_box.push_back(mean10["tree"][o][b] / mean10["boxray"][o][b]);
      if (mean10["tree"][o][b] > 0 && mean10["random"][o][b] > 0) r_rand.push_back(mean10["tree"][o][b] / mean10["random"][o][b]);
      if (best_eps["tree"][o][b] > 0 && best_eps["boxray"][o][b] > 0) rb_box.push_back(best_eps["tree"][o][b] / best_eps["boxray"][o][b]);
      if (best_eps["tree"][o][b] > 0 && best_eps["random"][o][b] > 0) rb_rand.push_back(best_eps["tree"][o][b] / best_eps["random"][o][b]);
    }
    std::printf("  budget %5ld: mean10 tree %.3f  boxray %.3f  random %.3f | mean10 ratio tree/boxray x%.2f  tree/random x%.2f | best-eps ratio tree/boxray x%.2f  tree/random x%.2f\n",
                budgets[b], avg["tree"], avg["boxray"], avg["random"], GeoMean(r_box), GeoMean(r_rand), GeoMean(rb_box),
                GeoMean(rb_rand));
    std::printf("                mean10 tree taking the first in planning order (inorder) %.3f: tree/inorder x%.2f\n",
                avg["inorder"], GeoMean(r_order));
  }
  for (const char* base : {"boxray", "random"}) {
    std::vector<double> f, t;
    int tree_only = 0, base_only = 0, neither = 0;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      const Milestones& a = milestones["tree"][o];
      const Milestones& b = milestones[base][o];
      if (a.tenth && b.tenth) {
        f.push_back(static_cast<double>(*a.tenth) / static_cast<double>(*b.tenth));
        t.push_back(a.t_tenth / b.t_tenth);
      } else if (a.tenth) {
        ++tree_only;
      } else if (b.tenth) {
        ++base_only;
      } else {
        ++neither;
      }
    }
    std::printf("  to the 10th distinct stable grasp, tree/%s: simulations x%.2f, time x%.2f (geometric mean over %zu objects "
                "both reached; only tree reached: %d, only %s: %d, neither: %d)\n",
                base, GeoMean(f), GeoMean(t), f.size(), tree_only, base, base_only, neither);
  }

  // The better naive sampler's mean top-10 ε on object o at budget index b.
  const auto better_baseline = [&](std::size_t o, std::size_t b) {
    return std::max(mean10["boxray"][o][b], mean10["random"][o][b]);
  };
  std::printf("\n== 3. Tree + refinement (%s: the best %d distinct grasps, at most %zu simulations each, %.0f%% of the budget) at equal total budgets\n",
              g_refine_algorithm.c_str(), g_refine_top, g_refine_per_grasp, 100.0 * g_refine_share);
  std::printf("object  method  budget  sims |  best  10th  mean10\n%s", table4.str().c_str());
  for (std::size_t b = 0; b < budgets.size(); ++b) {
    std::vector<double> vs_better, vs_tree;
    int ahead = 0;
    for (std::size_t o = 0; o < objects.size(); ++o) {
      const double better = better_baseline(o, b);
      const double mine = mean10["refine"][o][b];
      if (better > 0 && mine > 0) vs_better.push_back(mine / better);
      if (mean10["tree"][o][b] > 0 && mine > 0) vs_tree.push_back(mine / mean10["tree"][o][b]);
      ahead += mine >= better ? 1 : 0;
    }
    double avg = 0;
    for (const auto& v : mean10["refine"]) avg += v[b];
    mean_by_method["refine"].push_back(avg / static_cast<double>(objects.size()));
    std::printf("  budget %5ld: mean10 tree+refine %.3f | ratio to the better baseline x%.2f (geometric mean over %zu objects), "
                "ahead or level on %d of %zu | ratio to the tree alone x%.2f\n",
                budgets[b], avg / static_cast<double>(objects.size()), GeoMean(vs_better), vs_better.size(), ahead,
                objects.size(), GeoMean(vs_tree));
  }

  if (!ceilings.empty()) {
    std::printf("\n== 4. The best known: mean eps of the top 10 distinct grasps of every simulation run on the object "
                "and %zu more random ones\n", g_ceiling);
    if (g_ceiling_refine > 0)
      std::printf("and the best %zu distinct of them refined with %zu simulations each (sampled: pool10 before)\n",
                  kCeilingRefined, g_ceiling_refine);
    std::printf("object        pool10 sampled | better baseline / pool10 at each budget | tree+refine / pool10 at each budget\n");
    for (std::size_t o = 0; o < objects.size(); ++o) {
      std::printf("%-13s %.3f  %.3f |", obj_names[o].c_str(), ceilings[o], ceilings_sampled[o]);
      for (std::size_t b = 0; b < budgets.size(); ++b)
        std::printf(" %.2f", better_baseline(o, b) / ceilings[o]);
      std::printf(" |");
      for (std::size_t b = 0; b < budgets.size(); ++b) std::printf(" %.2f", mean10["refine"][o][b] / ceilings[o]);
      std::printf("\n");
    }
    for (std::size_t b = 0; b < budgets.size(); ++b) {
      std::vector<double> headroom, mine;
      for (std::size_t o = 0; o < objects.size(); ++o) {
        const double better = better_baseline(o, b);
        if (better > 0) headroom.push_back(ceilings[o] / better);
        if (mean10["refine"][o][b] > 0) mine.push_back(mean10["refine"][o][b] / ceilings[o]);
      }
      std::printf("  budget %5ld: pool10 / better baseline x%.2f (the most any method could lead it by, as far as the "
                  "pool shows; geometric mean over %zu objects) | tree+refine / pool10 x%.2f\n",
                  budgets[b], GeoMean(headroom), headroom.size(), GeoMean(mine));
    }
  }

  {
    std::ofstream f(csv_path);
    f << csv.out.str();
    std::printf("\nCSV: %s\n", std::filesystem::absolute(csv_path).c_str());
  }
  Plot(std::filesystem::absolute(std::filesystem::path(csv_path).replace_extension(".png")), obj_names, fig_full,
       fig_level, budgets, mean_by_method);
  std::printf("total %.1f s\n", Seconds(t_all, Clock::now()));
  return 0;
}
