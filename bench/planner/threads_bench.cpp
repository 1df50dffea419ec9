// threads_bench: planner::Plan with 1 thread and with N threads, side by side, on the same
// model and tree (what `dtgrasp plan MESH --threads N` runs after a decomposition-cache
// hit). Runs alternate (1, N, 1, N, ...) so that a noisy machine slows both alike; it
// prints the wall time of every run, the ratio of each pair, their median, and whether
// every N-thread plan equals the 1-thread plan (every simulation's status, final pose,
// joints, contacts and ε, bitwise; the reported grasps).
//
//   threads_bench [--objects mug,box,...] [--mode greedy|full|level=K] [--threads N]
//                 [--pairs P] [--refine K]
//
// Defaults: the mug, plan's defaults (greedy, no refinement), 2 threads, 5 pairs.
// Exit status 1 when a plan differs.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hand/hand_model.h"
#include "math/statistics.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"

namespace {

using namespace dtgrasp;
using math::Median;
using Clock = std::chrono::steady_clock;

bool SameBits(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), sizeof(double) * 16) == 0;
}

bool SameResult(const sim::EvalResult& a, const sim::EvalResult& b) {
  if (a.status != b.status || !SameBits(a.X_OH, b.X_OH) || a.joint_values != b.joint_values ||
      a.contacts.size() != b.contacts.size() || a.force_closure != b.force_closure)
    return false;
  if (std::memcmp(&a.epsilon, &b.epsilon, sizeof(double)) != 0) return false;
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    if (a.contacts[i].link != b.contacts[i].link || a.contacts[i].triangle != b.contacts[i].triangle ||
        a.contacts[i].p_OC != b.contacts[i].p_OC || a.contacts[i].nhat_OC != b.contacts[i].nhat_OC)
      return false;
  }
  return true;
}

// Empty when equal, else what differs first.
std::string Difference(const planner::PlanResult& a, const planner::PlanResult& b) {
  if (a.evaluations.size() != b.evaluations.size())
    return std::to_string(a.evaluations.size()) + " vs " + std::to_string(b.evaluations.size()) + " simulations";
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) {
    if (!(a.evaluations[i].candidate.id == b.evaluations[i].candidate.id))
      return "simulation " + std::to_string(i) + ": another candidate";
    if (!SameResult(a.evaluations[i].result, b.evaluations[i].result))
      return "simulation " + std::to_string(i) + ": another result";
  }
  if (a.grasps.size() != b.grasps.size()) return "another number of grasps";
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    if (!(a.grasps[i].id == b.grasps[i].id) || !SameResult(a.grasps[i].result, b.grasps[i].result))
      return "grasp " + std::to_string(i) + " differs";
  }
  if (a.stats.refinement_simulations != b.stats.refinement_simulations) return "refinement spent differently";
  return "";
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

[[noreturn]] void Usage() {
  std::fprintf(stderr,
               "usage: threads_bench [--objects a,b,...] [--mode greedy|full|level=K] [--threads N] "
               "[--pairs P] [--refine K]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> objects = {"mug"};
  std::string mode = "greedy";
  int threads = 2, pairs = 5, refine = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) Usage();
    const std::string v = argv[++i];
    if (a == "--objects") objects = Split(v);
    else if (a == "--mode") mode = v;
    else if (a == "--threads") threads = std::atoi(v.c_str());
    else if (a == "--pairs") pairs = std::atoi(v.c_str());
    else if (a == "--refine") refine = std::atoi(v.c_str());
    else Usage();
  }
  if (objects.empty() || threads < 2 || pairs < 1 || refine < 0) Usage();

  std::printf("ODE mesh queries in parallel: %s\n", sim::MeshQueriesRunInParallel() ? "yes" : "no (serialised)");
  std::printf("mode %s, refine %d, 1 vs %d threads, %d pairs\n\n", mode.c_str(), refine, threads, pairs);
  std::printf("%-14s %6s %9s %9s %7s  %s\n", "object", "sims", "1 thr s", "N thr s", "ratio", "plans");
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  bool all_equal = true;
  std::vector<double> all_ratios;
  for (const std::string& name : objects) {
    const sim::SimModel model(hand, objects::MakeObject(name));
    planner::PlannerConfig config;
    std::tie(config.mode, config.level) = planner::ParseMode(mode);
    config.refine.top = refine;
    const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(model.mesh(), config.decomposition);
    std::vector<double> one, many, ratios;
    planner::PlanResult reference;
    std::string differs;
    for (int p = 0; p < pairs; ++p) {
      for (int n : {1, threads}) {
        config.threads = n;
        const auto t0 = Clock::now();
        planner::PlanResult r = planner::Plan(model, tree, config);
        const double s = std::chrono::duration<double>(Clock::now() - t0).count();
        (n == 1 ? one : many).push_back(s);
        if (p == 0 && n == 1) {
          reference = std::move(r);
        } else if (differs.empty()) {
          differs = Difference(reference, r);
        }
      }
      ratios.push_back(one.back() / many.back());
    }
    all_equal = all_equal && differs.empty();
    all_ratios.insert(all_ratios.end(), ratios.begin(), ratios.end());
    std::printf("%-14s %6zu %9.3f %9.3f %6.2fx  %s\n", name.c_str(), reference.stats.simulated, Median(one),
                Median(many), Median(ratios), differs.empty() ? "equal" : ("DIFFER: " + differs).c_str());
    std::printf("%-14s pairs:", "");
    for (double r : ratios) std::printf(" %.2f", r);
    std::printf("\n");
  }
  std::printf("\nmedian ratio over all pairs: %.2fx (1 thread / %d threads, wall time of Plan)\n", Median(all_ratios),
              threads);
  std::printf("plans: %s\n", all_equal ? "every N-thread plan equals the 1-thread plan" : "SOME DIFFER");
  return all_equal ? 0 : 1;
}
