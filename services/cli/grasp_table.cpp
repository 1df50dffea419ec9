#include "grasp_table.h"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "archive/archive.h"
#include "archive/plan.h"
#include "environment/voxelise.h"
#include "geometry/mesh_io.h"
#include "hand/hand_mesh.h"
#include "palette.h"
#include "shared_options.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::cli {

namespace {

void PrintBudget(const planner::PlanStats& s, const TableContext& context, std::ostream& out) {
  // The budget took the most promising candidates of the rounds planned (in greedy mode
  // of the last one) and skipped the rest, and the rounds after the last it took from.
  const std::size_t rounds = context.planned_rounds;
  const std::size_t skipped = s.generated - s.start_blocked - s.approach_blocked - s.simulated;  // culled apart
  out << "simulation budget";
  if (context.budget) out << " of " << *context.budget;
  out << " reached (--budget)";
  if (skipped > 0) {
    out << ": " << skipped << (skipped == 1 ? " candidate" : " candidates")
        << " not simulated (the budget took the most promising)";
  }
  if (!s.levels.empty() && s.levels.size() < rounds) {
    out << (skipped > 0 ? ", " : ": ");
    out << "level" << (s.levels.size() + 1 == rounds ? " " : "s ") << s.levels.size() + 1;
    if (s.levels.size() + 1 < rounds) out << "-" << rounds;
    out << " not planned";
  }
  out << "\n";
}

}  // namespace

TableContext ContextOf(const planner::PlannerConfig& config) {
  TableContext context;
  context.budget = config.max_simulations;
  context.planned_rounds =
      config.mode == planner::Mode::kLevel ? 1 : static_cast<std::size_t>(config.decomposition.leaves);
  return context;
}

void PrintGrasps(const planner::PlanStats& s, const std::vector<planner::Grasp>& grasps, const TableContext& context,
                 std::ostream& out) {
  out << "simulated " << s.simulated << " of " << s.generated << " candidates";
  if (!s.levels.empty()) out << " on " << s.levels.size() << (s.levels.size() == 1 ? " level" : " levels");
  if (context.timing) {
    out << " in " << Fixed(s.seconds, 2) << " s (" << s.threads << (s.threads == 1 ? " thread" : " threads") << ")";
  }
  out << ": " << s.force_closure << " force closure, " << s.stable << " stable, " << s.not_force_closure
      << " not force closure, " << s.missed << " missed, " << s.start_in_collision << " start in collision"
      << (s.greedy_stopped ? "; greedy stopped" : "") << "\n";
  // Numerical trouble is never folded into the outcomes above without a word.
  if (s.quality_failed > 0) {
    out << "warning: " << s.quality_failed << " grasped candidates have no ε (qhull precision error even with "
        << "joggled input); they are not ranked\n";
  }
  if (s.quality_fallbacks > 0) {
    out << "note: the fast ε fell back to qhull on " << s.quality_fallbacks << " candidates\n";
  }
  if (s.final_blocked > 0) {
    out << "rejected " << s.final_blocked << " grasps whose hand at its final pose meets an obstacle\n";
  }
  if (s.start_blocked + s.approach_blocked > 0) {
    out << "culled " << s.start_blocked + s.approach_blocked << " candidates before simulation (the environment): "
        << s.start_blocked << " start blocked, " << s.approach_blocked << " approach blocked\n";
  }
  if (s.refined > 0) {
    out << "refined the best " << s.refined << " distinct grasps in " << s.refinement_simulations
        << " more simulations: " << s.refined_improved << " improved\n";
  }
  if (s.flat_nodes > 0) {
    out << "note: " << s.flat_nodes << " planned nodes are flat parts (coplanar points), a thin box standing in "
        << "for their superquadric\n";
  }
  for (const auto& l : s.levels) {
    out << "  level " << l.level << ": nodes";
    for (int n : l.nodes) out << " " << n;
    out << ", " << l.simulated << " simulated, " << l.stable << " stable, best ε " << Fixed(l.best_epsilon, 4) << "\n";
  }
  if (s.budget_reached) PrintBudget(s, context, out);
  out << s.distinct << " distinct force-closure grasps, " << s.distinct_stable << " of them stable\n";
  if (grasps.empty()) {
    out << "no force-closure grasp found\n";
    return;
  }
  out << "rank  epsilon  volume    level node  candidate   contacts  position X_OH (m)            approach\n";
  for (const planner::Grasp& g : grasps) {
    const Eigen::Vector3d p = g.result.X_OH.translation();
    const Eigen::Vector3d z = g.result.X_OH.rotation().col(2);
    out << std::setw(4) << g.rank + 1 << "  " << Fixed(g.epsilon, 4) << "  " << std::setw(8)
        << (g.volume ? Fixed(*g.volume, 4) : std::string("-")) << "  " << std::setw(5) << g.level << std::setw(5)
        << g.node << "  " << std::left << std::setw(11) << g.id.ToString() << std::right << std::setw(9)
        << g.result.contacts.size() << "  (" << Fixed(p.x(), 4) << ", " << Fixed(p.y(), 4) << ", " << Fixed(p.z(), 4)
        << ")  (" << Fixed(z.x(), 2) << ", " << Fixed(z.y(), 2) << ", " << Fixed(z.z(), 2) << ")"
        << (g.stable ? "" : "  below threshold") << (g.candidate.refined ? "  refined from " + g.id.ToString() : "")
        << "\n";
  }
}

namespace {

void WriteScene(const std::filesystem::path& file, const sim::SimModel& model,
                const superquadric::DecompositionTree& tree, const planner::PlannerConfig& config,
                const planner::PlanResult& result) {
  std::vector<geometry::TriangleMesh> meshes;
  std::vector<std::pair<std::string, Eigen::Vector4d>> names;
  meshes.push_back(model.mesh());
  names.emplace_back("object", Eigen::Vector4d(0.75, 0.75, 0.75, 1.0));
  if (config.culler) {
    // The occupied voxels within reach of the hand: the object's bounds in W grown by
    // the hand's span.
    const Eigen::Isometry3d& X_WO = config.culler->X_WO();
    const Eigen::AlignedBox3d box_O = model.mesh().Bounds();
    Eigen::AlignedBox3d region_W;
    for (int corner = 0; corner < 8; ++corner) {
      region_W.extend(X_WO * box_O.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
    }
    const double reach = hand::HandSpan(model.hand());
    region_W.min().array() -= reach;
    region_W.max().array() += reach;
    bool truncated = false;
    meshes.push_back(environment::OccupiedMesh(config.culler->occupied(), region_W, X_WO, 50000, &truncated));
    names.emplace_back("obstacles", Eigen::Vector4d(0.35, 0.45, 0.60, 0.6));
    if (truncated) Warn("scene.glb shows the first 50000 occupied voxels near the object only");
  }
  for (int id : tree.Leaves()) {
    meshes.push_back(superquadric::MakeMesh(tree.nodes[id].superquadric, 48));
    names.emplace_back("superquadric_node_" + std::to_string(id), Eigen::Vector4d(0.95, 0.75, 0.30, 0.35));
  }
  for (std::size_t i = 0; i < result.grasps.size(); ++i) {
    const planner::Grasp& g = result.grasps[i];
    meshes.push_back(hand::HandMesh(model.hand(), g.result.joint_values, g.result.X_OH));
    names.emplace_back("grasp_" + std::to_string(i + 1) + "_eps_" + Fixed(g.epsilon, 3), PaletteColour(i));
  }
  std::vector<geometry::SceneMesh> scene;
  for (std::size_t i = 0; i < meshes.size(); ++i) scene.push_back({names[i].first, &meshes[i], names[i].second});
  geometry::SaveScene(scene, file);
}

}  // namespace

void WritePlanFiles(const std::filesystem::path& dir, const sim::SimModel& model,
                    const superquadric::DecompositionTree& tree, const planner::PlannerConfig& config,
                    const planner::PlanResult& result, const std::string& input_hash, const std::string& source,
                    const archive::PlanEnvironment* environment) {
  archive::GraspPlan plan = archive::ToProto(model, tree, config, result, input_hash, source);
  if (environment != nullptr) *plan.mutable_environment() = *environment;
  std::ofstream json(dir / "grasps.json");
  json << archive::ToJson(plan);
  if (!json) throw std::runtime_error((dir / "grasps.json").string() + ": cannot write");
  archive::WriteBinary(dir / "grasps.pb", plan);
  WriteScene(dir / "scene.glb", model, tree, config, result);
}

}  // namespace dtgrasp::cli
