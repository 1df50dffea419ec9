// descent_bench: where the greedy descent is needed on objects as they come (issue 8). For
// a grid of L brackets (objects::MakeLBracket) planned with one hand, the best ε of each
// level's candidates (every level planned, as greedy would with an unreachable
// threshold), the level greedy stops at with the paper's threshold, and a summary: on how
// many brackets the root stays below the threshold, and on how many level 2 reaches it.
//
//   descent_bench [--hand NAME|FILE] [--threshold T] [--arm-x a,b,...] [--arm-z ...]
//                 [--thickness ...] [--width ...]
//
// Defaults: the Franka Hand, threshold 0.1, arms 130/140/150 × 85/90/95 mm, 13/14/15 mm
// thick, 90/95/100 mm wide (81 brackets, about 30 s on 2 cores).

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hand/hand_model.h"
#include "objects/procedural.h"
#include "planner/planner.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"

namespace {

using namespace dtgrasp;

std::vector<double> Numbers(const std::string& s) {
  std::vector<double> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(std::atof(item.c_str()));
  }
  return out;
}

[[noreturn]] void Usage() {
  std::fprintf(stderr,
               "usage: descent_bench [--hand NAME|FILE] [--threshold T] [--arm-x a,b,...] [--arm-z ...] "
               "[--thickness ...] [--width ...]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string hand_name = "franka";
  double threshold = 0.1;
  std::vector<double> arm_x = {0.13, 0.14, 0.15}, arm_z = {0.085, 0.09, 0.095}, thickness = {0.013, 0.014, 0.015},
                      width = {0.09, 0.095, 0.10};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) Usage();
    const std::string v = argv[++i];
    if (a == "--hand") hand_name = v;
    else if (a == "--threshold") threshold = std::atof(v.c_str());
    else if (a == "--arm-x") arm_x = Numbers(v);
    else if (a == "--arm-z") arm_z = Numbers(v);
    else if (a == "--thickness") thickness = Numbers(v);
    else if (a == "--width") width = Numbers(v);
    else Usage();
  }
  if (!(threshold > 0.0) || arm_x.empty() || arm_z.empty() || thickness.empty() || width.empty()) Usage();

  const bool is_name = hand_name.find_first_of("/.") == std::string::npos;
  const auto hand = std::make_shared<const hand::HandModel>(
      hand::HandModel::Load(is_name ? hand::HandConfigPath(hand_name) : std::filesystem::path(hand_name)));
  planner::PlannerConfig config;  // plan's defaults: n = 6, 25.4 mm, 80 mm standoff
  config.mode = planner::Mode::kGreedy;
  config.threshold = 1e9;  // every level, to see each one's best
  config.compute_volume = false;
  std::printf("hand %s, threshold %.3f; best eps of each level's candidates; 'stop': the level greedy stops at\n\n",
              hand->name().c_str(), threshold);
  std::printf("%6s %6s %6s %6s  %-41s %s\n", "arm_x", "arm_z", "thick", "width", "best eps, levels 1..6", "stop");
  int brackets = 0, root_fails = 0, level2_reaches = 0, descends_and_finds = 0;
  double root_min = 1e9, root_max = 0.0, l2_min = 1e9, l2_max = 0.0;
  for (double ax : arm_x)
    for (double az : arm_z)
      for (double t : thickness)
        for (double w : width) {
          const geometry::TriangleMesh mesh = objects::MakeLBracket(ax, az, t, w);
          const superquadric::DecompositionTree tree = superquadric::DecomposeMesh(mesh, config.decomposition);
          const sim::SimModel model(hand, mesh);
          const planner::PlanResult r = planner::Plan(model, tree, config);
          std::string bests;
          int stop = 0;
          for (const planner::LevelStats& l : r.stats.levels) {
            char buf[16];
            std::snprintf(buf, sizeof buf, "%.3f ", l.best_epsilon);
            bests += buf;
            if (stop == 0 && l.best_epsilon >= threshold) stop = l.level;
          }
          const double root = r.stats.levels.front().best_epsilon;
          const double l2 = r.stats.levels.size() > 1 ? r.stats.levels[1].best_epsilon : 0.0;
          ++brackets;
          root_fails += root < threshold;
          level2_reaches += l2 >= threshold;
          descends_and_finds += root < threshold && l2 >= threshold;
          root_min = std::min(root_min, root);
          root_max = std::max(root_max, root);
          l2_min = std::min(l2_min, l2);
          l2_max = std::max(l2_max, l2);
          std::printf("%6.3f %6.3f %6.3f %6.3f  %-41s %s\n", ax, az, t, w, bests.c_str(),
                      stop ? std::to_string(stop).c_str() : "none");
          std::fflush(stdout);
        }
  std::printf("\n%d brackets: root below %.3f on %d (root's best %.3f-%.3f); level 2 reaches it on %d "
              "(%.3f-%.3f); greedy stops at level 2 on %d\n",
              brackets, threshold, root_fails, root_min, root_max, level2_reaches, l2_min, l2_max,
              descends_and_finds);
}
