#pragma once
// GraspIt!'s own results for the Barrett on dtgrasp's procedural objects
// (tests/data/graspit_barrett_procedural.txt, its header says how they were made), read
// into structs, and the agreement of dtgrasp's simulation with them: every start pose run
// through sim::Evaluate and compared with what GraspIt!'s autoGrasp did from it.
//
// Frames (common/math/NOTATION.md): O the object's frame as `dtgrasp make-object` writes
// it; H the Barrett's palm frame, which is GraspIt!'s hand frame (origin on the palm's
// axis at the level of its flat face, +z_H the approach, the thumb on -y_H).

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/sim.h"

namespace dtgrasp::reference {

/// One contact as GraspIt! reports it.
struct GraspitContact {
  std::string link;  ///< GraspIt!'s body name, e.g. "BarrettBase", "Barrett_chain2_link1"
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();  ///< on the object's surface, in O, m
  Eigen::Vector3d n_in = Eigen::Vector3d::UnitZ();  ///< unit, in O, pointing INTO the object
};

/// One start pose and what GraspIt! made of it.
struct GraspitGrasp {
  int index = 0;           ///< 1..320, running
  std::string object;      ///< dtgrasp object name
  int pose_index = 0;      ///< 1..40 within the object
  Eigen::Isometry3d X_OH_start = Eigen::Isometry3d::Identity();
  double spread = 0.0;        ///< rad, held
  double approach_max = 0.0;  ///< m
  bool start_ok = false;
  double epsilon = -1.0;  ///< GraspIt!'s L1 ε; -1 not force closure (or its qhull failed)
  double volume = 0.0;
  /// j0..j7 = F1 spread, F1 proximal, F1 distal, F2 spread, F2 proximal, F2 distal,
  /// F3 proximal, F3 distal (rad, without GraspIt!'s DH offsets).
  std::array<double, 8> joints{};
  std::array<double, 4> dofs{};  ///< spread, F1, F2, F3 (rad)
  Eigen::Isometry3d X_OH_final = Eigen::Isometry3d::Identity();
  std::vector<GraspitContact> contacts;
  /// GraspIt!'s qhull failed (ε -1, volume 0): the file gives ε of the listed contacts
  /// recomputed independently.
  bool qhull_failure = false;
  double epsilon_recomputed = 0.0;
  int runs = 0;  ///< of 10 GraspIt! processes, how many gave this result

  /// GraspIt!'s verdict on the grasp as simulated: ε > 0 (the recomputed ε where its qhull
  /// failed).
  bool ForceClosure() const { return TrueEpsilon() > 0.0; }
  /// ε with "not force closure" as 0, and the recomputed value where qhull failed.
  double TrueEpsilon() const;
};

/// One object of the set, as GraspIt! saw it.
struct GraspitObject {
  std::string name;
  int vertices = 0;
  int triangles = 0;
  double volume = 0.0;                             ///< m^3
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();  ///< GraspIt!'s CoG, in O
  double max_radius = 0.0;                         ///< GraspIt!'s maxRadius, m
};

struct GraspitReference {
  std::vector<GraspitObject> objects;  ///< in the file's order
  std::vector<GraspitGrasp> grasps;    ///< in the file's order
  const GraspitObject& Object(const std::string& name) const;
};

/// tests/data/graspit_barrett_procedural.txt in the source tree.
std::filesystem::path DefaultReferencePath();

/// Reads the file. Throws std::runtime_error naming the line for anything it cannot read
/// (unknown key, wrong count of values, a block without `end`, a contact count that does
/// not match `ncontacts`).
GraspitReference ReadGraspitReference(const std::filesystem::path& path);

/// The dtgrasp link name of a GraspIt! body ("BarrettBase" -> "palm",
/// "Barrett_chain0_link2" -> "f1_distal", "Barrett_chain2_link0" -> "f3_proximal").
/// Throws std::invalid_argument for an unknown body.
std::string DtgraspLinkName(const std::string& graspit_body);

/// GraspIt!'s joint j0..j7 as dtgrasp's Barrett joint names.
const std::array<const char*, 8>& DtgraspJointNames();

/// One pose run through dtgrasp and set beside GraspIt!'s result.
struct PoseComparison {
  const GraspitGrasp* reference = nullptr;
  sim::EvalResult result;
  double epsilon = 0.0;  ///< dtgrasp's ε, 0 unless force closure
  bool force_closure = false;
  /// |final palm position (dtgrasp) - GraspIt!'s|, m; both hands move along the same line.
  double palm_distance = 0.0;
  /// dtgrasp joint - GraspIt! joint, rad, for j1, j2, j4, j5, j6, j7 (the closing joints).
  std::array<double, 6> joint_delta{};
  /// Contacts per GraspIt! body name, dtgrasp's (by the mapped link) and GraspIt!'s.
  std::map<std::string, int> dtgrasp_contacts, graspit_contacts;
};

/// The figures the hands issue sets targets for.
struct AgreementSummary {
  int poses = 0;
  int both_grasped = 0;             ///< dtgrasp grasped (GraspIt! always closes)
  int force_closure_agree = 0;      ///< same verdict
  int dtgrasp_fc = 0, graspit_fc = 0;
  double force_closure_agreement = 0.0;  ///< fraction
  double spearman_all = 0.0;      ///< of ε over all poses (not FC = 0, ties averaged)
  double spearman_both_fc = 0.0;  ///< of ε over the poses both call force closure
  double median_abs_depsilon = 0.0;   ///< over all poses (not FC = 0)
  double mean_depsilon = 0.0;         ///< dtgrasp - GraspIt!, over all poses
  double median_palm_distance = 0.0;  ///< m, over poses dtgrasp grasped
  double median_abs_djoint = 0.0;     ///< rad, over the closing joints of grasped poses
};

/// Runs every pose of `grasps` (all on the named object) through sim::Evaluate with the
/// Barrett, μ = 1, the pose's spread and approach_max as the travel, everything else the
/// hand's defaults.
std::vector<PoseComparison> ComparePoses(const sim::SimModel& model, const std::vector<const GraspitGrasp*>& grasps);

/// ComparePoses for every pose of the named object, on that object as
/// objects::MakeObject makes it. The comparisons point into `ref`.
std::vector<PoseComparison> CompareObject(const GraspitReference& ref, std::shared_ptr<const hand::HandModel> hand,
                                          const std::string& object);

AgreementSummary Summarise(const std::vector<PoseComparison>& poses);

/// Spearman's rank correlation, ties given their average rank; 0 when either side has no
/// spread.
double Spearman(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace dtgrasp::reference
