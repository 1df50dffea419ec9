// How closely dtgrasp's Barrett simulation follows GraspIt!'s: each of the 320 start poses
// of tests/data/graspit_barrett_procedural.txt (GraspIt!'s approachToContact + autoGrasp on
// eight procedural objects) is run through sim::Evaluate, and the results are compared with
// GraspIt!'s per object and over all: force-closure agreement, Spearman rank correlation of
// ε, median |Δε|, median distance of the final palm positions, median |Δ joint| of the
// closing joints, and which links touch.
//
//   graspit_agreement [--hand YAML] [--object NAME] [--detail] [--reference FILE]
//
// The targets (the hands issue): agreement >= 92%, Spearman >= 0.9, median |Δε| <= 0.03,
// palm <= 2 mm, joints <= 3 deg.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hand/hand_model.h"
#include "reference/graspit_reference.h"
#include "sim/sim.h"

namespace {

using dtgrasp::reference::AgreementSummary;
using dtgrasp::reference::PoseComparison;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

void PrintRow(const char* name, const AgreementSummary& s) {
  std::printf("%-9s %5d %8d %7d %7d %7.1f%% %7.3f %7.3f %7.4f %+8.4f %7.2f %7.2f\n", name, s.poses, s.both_grasped,
              s.dtgrasp_fc, s.graspit_fc, 100.0 * s.force_closure_agreement, s.spearman_all, s.spearman_both_fc,
              s.median_abs_depsilon, s.mean_depsilon, 1000.0 * s.median_palm_distance, kDeg * s.median_abs_djoint);
}

}  // namespace

int main(int argc, char** argv) {
  std::string hand_path, only, reference_path;
  bool detail = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--hand" && i + 1 < argc) {
      hand_path = argv[++i];
    } else if (a == "--object" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--reference" && i + 1 < argc) {
      reference_path = argv[++i];
    } else if (a == "--detail") {
      detail = true;
    } else {
      std::fprintf(stderr, "usage: graspit_agreement [--hand YAML] [--object NAME] [--detail] [--reference FILE]\n");
      return 2;
    }
  }
  try {
    const auto ref = dtgrasp::reference::ReadGraspitReference(
        reference_path.empty() ? dtgrasp::reference::DefaultReferencePath() : std::filesystem::path(reference_path));
    auto hand = std::make_shared<const dtgrasp::hand::HandModel>(dtgrasp::hand::HandModel::Load(
        hand_path.empty() ? dtgrasp::hand::HandConfigPath("barrett") : std::filesystem::path(hand_path)));
    std::printf("hand %s (%s); reference %zu poses on %zu objects\n", hand->name().c_str(),
                hand->source().string().c_str(), ref.grasps.size(), ref.objects.size());
    std::printf("%-9s %5s %8s %7s %7s %8s %7s %7s %7s %8s %7s %7s\n", "object", "poses", "grasped", "fc_dtg",
                "fc_git", "agree", "rho", "rho_fc", "|de|", "mean_de", "palm_mm", "jnt_deg");
    std::vector<PoseComparison> all;
    for (const auto& object : ref.objects) {
      if (!only.empty() && object.name != only) continue;
      std::vector<PoseComparison> poses = dtgrasp::reference::CompareObject(ref, hand, object.name);
      PrintRow(object.name.c_str(), dtgrasp::reference::Summarise(poses));
      if (detail) {
        for (const PoseComparison& p : poses) {
          // Contacts per body, GraspIt!'s (g:) and dtgrasp's (d:), "Barrett_" left off.
          const auto label = [](const std::string& body) { return body.rfind("Barrett_", 0) == 0 ? body.substr(8) : body; };
          std::string links;
          for (const auto& [body, n] : p.graspit_contacts) links += " g:" + label(body) + "=" + std::to_string(n);
          for (const auto& [body, n] : p.dtgrasp_contacts) links += " d:" + label(body) + "=" + std::to_string(n);
          std::printf("  %3d %-9s %2d  eps %.4f / %.4f  palm %6.2f mm  status %s  j[deg]", p.reference->index,
                      object.name.c_str(), p.reference->pose_index, p.epsilon, p.reference->TrueEpsilon(),
                      1000.0 * p.palm_distance, std::string(dtgrasp::sim::ToString(p.result.status)).c_str());
          for (double d : p.joint_delta) std::printf(" %+6.1f", kDeg * d);
          std::printf("  %s\n", links.c_str());
        }
      }
      all.insert(all.end(), std::make_move_iterator(poses.begin()), std::make_move_iterator(poses.end()));
    }
    const AgreementSummary s = dtgrasp::reference::Summarise(all);
    PrintRow("all", s);
    std::printf("targets: agree >= 92%%, rho >= 0.9, |de| <= 0.03, palm <= 2 mm, joints <= 3 deg\n");

    // Which links touch: poses with a contact on each body, dtgrasp vs GraspIt!.
    std::map<std::string, std::pair<int, int>> touch;
    for (const PoseComparison& p : all) {
      for (const auto& [body, n] : p.dtgrasp_contacts) touch[body].first += n > 0 ? 1 : 0;
      for (const auto& [body, n] : p.graspit_contacts) touch[body].second += n > 0 ? 1 : 0;
    }
    std::printf("poses touching each body (dtgrasp / GraspIt!):\n");
    for (const auto& [body, counts] : touch) std::printf("  %-22s %4d / %4d\n", body.c_str(), counts.first, counts.second);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "graspit_agreement: %s\n", e.what());
    return 1;
  }
  return 0;
}
