// culling_bench: what culling costs next to what it saves, and what the obstacles cost
// the simulation. For procedural objects standing on a table (the table's top at the
// object's lowest point) and in an open bin (walls higher than half the object), the
// planner's candidates on every node of the object's decomposition tree are culled
// (Culler::Check), and a sample of them simulated (planner::EvaluateCandidate, no
// obstacles): the time per candidate of each, their ratio, and the fraction culled by
// reason. Then the candidates culling keeps (a sample) are simulated twice, side by side
// in one run: without obstacles and with the scene's (planner::UseEnvironment: the hand
// stops at them) — the time per simulation of each and their ratio, and how many of
// those simulations the obstacles changed (the approach or a finger stopped at one).
//
// Usage: culling_bench [--quick]   (--quick: the mug only, 100 simulations)

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "environment/culling.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "hand/hand_model.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "superquadric/decomposition.h"

namespace {

using namespace dtgrasp;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

struct Row {
  std::size_t candidates = 0, start = 0, approach = 0;
  double cull_us = 0.0;
};

Row Cull(const environment::Culler& culler, const std::vector<planner::Candidate>& cs) {
  Row row;
  row.candidates = cs.size();
  const auto t0 = Clock::now();
  for (const planner::Candidate& c : cs) {
    const environment::Blocked b = planner::CullCandidate(culler, c);
    row.start += b == environment::Blocked::kStart ? 1 : 0;
    row.approach += b == environment::Blocked::kApproach ? 1 : 0;
  }
  row.cull_us = 1e6 * Seconds(t0) / static_cast<double>(cs.size());
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const std::vector<std::string> names = quick ? std::vector<std::string>{"mug"}
                                               : std::vector<std::string>{"mug", "bottle", "box", "l_bracket", "glass"};
  const std::size_t sims = quick ? 100 : 300;
  const auto hand = std::make_shared<const hand::HandModel>(hand::HandModel::Load(hand::HandConfigPath("barrett")));
  const planner::PlannerConfig config;
  std::printf("culling vs simulation per candidate (Barrett, spacing %.4f m, voxels 5 mm, clearance 0)\n",
              config.candidates.spacing);
  std::printf("%-10s %-6s %10s %9s %9s %10s %10s %8s %6s %10s %10s %9s %8s\n", "object", "scene", "candidates",
              "start_bl", "appr_bl", "cull_us", "sim_us", "sim/cull", "kept", "plain_us", "obst_us", "obst/pl",
              "stopped");
  for (const std::string& name : names) {
    const geometry::TriangleMesh mesh = objects::MakeObject(name);
    const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(mesh, config.decomposition);
    std::vector<int> nodes(tree.nodes.size());
    std::iota(nodes.begin(), nodes.end(), 0);
    const std::vector<planner::Candidate> candidates =
        planner::NodeCandidates(tree, nodes, hand->settings(), config.candidates);
    // Simulation cost on a sample spread over the candidates.
    const sim::SimModel model(hand, mesh);
    sim::SimData data(model);
    const std::size_t stride = std::max<std::size_t>(1, candidates.size() / sims);
    std::size_t simulated = 0;
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < candidates.size(); i += stride, ++simulated) {
      planner::EvaluateCandidate(model, data, candidates[i], config);
    }
    const double sim_us = 1e6 * Seconds(t0) / static_cast<double>(simulated);
    // The scenes: the object on a table; in a bin whose walls rise above half its height.
    const Eigen::AlignedBox3d box = mesh.Bounds();
    environment::Scene table;
    table.table = environment::TableUnder(mesh, 0.3);
    environment::Scene bin;
    environment::Bin b;
    b.centre = box.center().head<2>();
    b.size_x = box.sizes().x() + 0.06;
    b.size_y = box.sizes().y() + 0.06;
    b.floor_z = box.min().z();
    b.wall_height = 0.6 * box.sizes().z();
    bin.bin = b;
    for (const auto& [label, scene] : {std::pair<const char*, const environment::Scene*>{"table", &table},
                                       std::pair<const char*, const environment::Scene*>{"bin", &bin}}) {
      const std::shared_ptr<const octomap::OcTree> occupied = environment::MakeScene(*scene, 0.005);
      planner::PlannerConfig with = config;
      planner::UseEnvironment(with, occupied, Eigen::Isometry3d::Identity(), 0.0, hand,
                              planner::SimulationRegion(*hand, tree, with));
      const Row row = Cull(*with.culler, candidates);
      // The kept candidates (a sample), simulated without and with the obstacles, in
      // alternating blocks of 10 so that the machine's drift falls on both alike.
      std::vector<const planner::Candidate*> kept;
      for (const planner::Candidate& c : candidates) {
        if (planner::CullCandidate(*with.culler, c) == environment::Blocked::kNone) kept.push_back(&c);
      }
      const std::size_t kept_stride = std::max<std::size_t>(1, kept.size() / sims);
      std::vector<const planner::Candidate*> sample;
      for (std::size_t i = 0; i < kept.size(); i += kept_stride) sample.push_back(kept[i]);
      double plain_s = 0.0, obst_s = 0.0;
      std::size_t stopped = 0;
      for (std::size_t i = 0; i < sample.size(); i += 10) {
        const std::size_t end = std::min(sample.size(), i + 10);
        auto t = Clock::now();
        for (std::size_t k = i; k < end; ++k) planner::EvaluateCandidate(model, data, *sample[k], config);
        plain_s += Seconds(t);
        t = Clock::now();
        for (std::size_t k = i; k < end; ++k) {
          const sim::EvalResult r = planner::EvaluateCandidate(model, data, *sample[k], with);
          bool at_obstacle = r.approach_stopped || r.start_blocked;
          for (const sim::FingerOutcome& f : r.fingers) at_obstacle = at_obstacle || f.touched_obstacle;
          stopped += at_obstacle ? 1 : 0;
        }
        obst_s += Seconds(t);
      }
      const double n = static_cast<double>(std::max<std::size_t>(1, sample.size()));
      std::printf("%-10s %-6s %10zu %8.1f%% %8.1f%% %10.1f %10.1f %8.1f %6zu %10.1f %10.1f %9.2f %7.0f%%\n", name.c_str(),
                  label, row.candidates, 100.0 * row.start / row.candidates, 100.0 * row.approach / row.candidates,
                  row.cull_us, sim_us, sim_us / row.cull_us, sample.size(), 1e6 * plain_s / n, 1e6 * obst_s / n,
                  obst_s / std::max(1e-12, plain_s), 100.0 * static_cast<double>(stopped) / n);
    }
  }
  return 0;
}
