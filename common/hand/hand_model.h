#pragma once
// A robot hand as data: kinematic tree, collision shapes, and how it grasps (which joints
// close together at which ratios, which break away, the spread preset). Loaded once into
// an immutable HandModel from a URDF plus a grasp config (YAML); each evaluation keeps
// its own HandState (docs/conventions.md §6). Frames: H is the palm link's frame, L a
// link's frame, J a joint's frame (common/math/NOTATION.md). Units SI.

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dtgrasp::hand {

/// Bad hand description: missing or unreadable file, malformed URDF or YAML, unknown
/// link or joint, bad ratio or limit. The message names the file and the item at fault.
class HandError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class ShapeType { kBox, kCylinder, kSphere };

/// One collision primitive of a link, in its own frame G.
struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full edge lengths along x, y, z of G
  double radius = 0.0;                             ///< cylinder, sphere
  double length = 0.0;                             ///< cylinder: full length along z_G
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();  ///< G in its link's frame L

  /// Smallest full extent (box: smallest edge; cylinder: min(2r, length); sphere: 2r), m.
  double Thickness() const;
  /// Half edge lengths, in G, of the box that bounds the shape: a box's own; a
  /// cylinder's (r, r, length / 2); a sphere's (r, r, r). Obstacle tests use it.
  Eigen::Vector3d BoundingHalfExtents() const;
};

struct Link {
  std::string name;
  int parent_joint = -1;  ///< index into HandModel::joints(); -1 for the root link
  std::vector<Shape> shapes;
};

enum class JointType { kFixed, kRevolute, kPrismatic };

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;  ///< index into HandModel::links()
  int child_link = -1;   ///< its frame is the joint frame J
  /// J in the parent link's frame at joint value 0 (URDF origin).
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  /// Unit axis in J: of rotation (revolute), of translation (prismatic).
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();
  double lower = 0.0;  ///< joint limits: rad (revolute), m (prismatic); 0 for fixed joints
  double upper = 0.0;
  /// URDF <mimic>: the joint this one follows (index into joints(); -1: none), value =
  /// mimic_multiplier * that joint's value. A mimic joint no DOF of the grasp config lists
  /// is driven by its master's DOF at ratio mimic_multiplier x the master's ratio.
  int mimic = -1;
  double mimic_multiplier = 1.0;
};

/// One joint of a DOF: joint value = ratio * DOF value (until the joint breaks away). DOF
/// values are in the joints' units: rad for revolute joints, m for prismatic ones.
struct DofJoint {
  int joint = -1;          ///< index into HandModel::joints()
  double ratio = 1.0;      ///< finite, non-zero
  bool breakaway = false;  ///< see Dof
};

/// A degree of freedom driving several joints. For a closing DOF (a finger), joints are
/// listed from the palm outwards, and when a link touches, the joints up to the one that
/// moves it stop; if that joint has `breakaway`, the joints after it keep closing, if not,
/// the whole DOF stops.
struct Dof {
  std::string name;
  std::vector<DofJoint> joints;
  double lower = 0.0;  ///< DOF range (rad or m): the tightest joint limit / ratio over its joints
  double upper = 0.0;
};

/// What the grasp config says about approaching and closing, with its defaults.
struct GraspSettings {
  Eigen::Vector3d approach_axis_H = Eigen::Vector3d::UnitZ();  ///< unit, in H
  Eigen::Vector3d thumb_axis_H = -Eigen::Vector3d::UnitY();   ///< unit, in H, orthogonal to approach
  double spread_preset = 0.0;             ///< rad, within the spread DOF's range
  double close_step = 0.01;               ///< DOF per closing step (rad, or m for prismatic DOFs), (0, 0.1]
  double max_travel = 0.15;               ///< m, longest approach, > 0
  double contact_threshold = 0.0002;      ///< m, (0, 0.005]
  double contact_merge_distance = 0.003;  ///< m, [0, 0.05]
  /// m along approach_axis from H's origin to the point a candidate's standoff is measured
  /// from, [0, 1]: 0 for the Barrett (GraspIt!'s standoff is from the palm), the tool
  /// centre point between the jaws for a parallel gripper, whose fingers stand that far
  /// ahead of its frame.
  double tcp_depth = 0.0;
  /// How far the planner's candidates turn their approach from the inward normal toward
  /// the object's centroid, [0, 1] (planner::CandidateConfig::aim, which overrides it): 0
  /// the paper's normal approach (the default, and the Franka's: a parallel gripper's
  /// jaws close across the faces it approaches square-on); the Barrett's 0.5 (a hand that
  /// wraps its fingers around the object).
  double approach_aim = 0.0;
};

/// Per-evaluation state of a hand (docs/conventions.md §6): joint values and which joints
/// have stopped (broken away). Made by HandModel::MakeState, changed through the model.
struct HandState {
  std::vector<double> joint_values;  ///< per joint, rad (0 for fixed joints)
  std::vector<double> finger_values; ///< per closing DOF, rad
  std::vector<char> stopped;         ///< per joint: 1 = no longer follows its DOF
  double spread = 0.0;               ///< rad
};

/// Immutable hand: safe to share between threads.
class HandModel {
 public:
  /// Loads a grasp config (YAML) and the URDF it names (relative to the config's folder).
  /// Throws HandError naming the file and the item: missing/unreadable file, malformed
  /// YAML or URDF, unknown link or joint, a joint in two DOFs, a ratio that is zero or
  /// not finite, limits that leave a DOF no range, non-unit or non-finite axes, mesh
  /// collision geometry (only box, cylinder, sphere are supported), bad settings.
  static HandModel Load(const std::filesystem::path& config_yaml);

  const std::string& name() const { return name_; }
  const std::filesystem::path& source() const { return source_; }
  /// Links in topological order (a parent before its children; siblings by joint name).
  const std::vector<Link>& links() const { return links_; }
  /// Joints in the same order: joint i-1 is the parent joint of link i (root has none).
  const std::vector<Joint>& joints() const { return joints_; }
  int palm_link() const { return palm_link_; }
  /// The spread DOF (empty joints for a hand without one). Held fixed while closing.
  const Dof& spread() const { return spread_; }
  /// Closing DOFs, one per finger, in config order.
  const std::vector<Dof>& fingers() const { return fingers_; }
  const GraspSettings& settings() const { return settings_; }

  /// Index of the named link / joint, or -1.
  int FindLink(std::string_view name) const;
  int FindJoint(std::string_view name) const;

  /// For each link: the closing DOF that moves it (-1: moved by none, e.g. palm, knuckles).
  const std::vector<int>& finger_of_link() const { return finger_of_link_; }
  /// Whether links a and b are tested against each other (not the same link, not
  /// parent and child, not in the config's disabled_collisions).
  bool CollisionEnabled(int link_a, int link_b) const;
  /// Smallest Thickness() over every shape of the hand, m.
  double thinnest_shape() const { return thinnest_; }
  /// For each joint: the farthest any point of the shapes it moves lies from its axis, m
  /// (a point of those shapes moves at most reach * |dtheta|); 1 for a prismatic joint
  /// (every point moves by |dq|).
  const std::vector<double>& joint_reach() const { return joint_reach_; }
  /// The farthest any point of the hand's shapes can lie from H's origin, in any joint
  /// configuration, m (a bound: joint-origin offsets plus shape radii): every point of
  /// the hand lies within this of the palm frame's origin.
  double reach() const { return reach_; }

  /// The preshape: closing DOFs at their lower bounds, nothing stopped, spread set.
  /// Throws std::invalid_argument when spread is not finite or outside the spread range.
  HandState MakeState(double spread) const;
  /// Sets finger DOF `finger` to q (clamped to its range); joints not stopped follow
  /// their ratios, stopped joints keep their values.
  void SetFinger(HandState& state, std::size_t finger, double q) const;

  /// X_HL of every link for the state's joint values (size links()).
  std::vector<Eigen::Isometry3d> ForwardKinematics(const HandState& state) const;
  /// Same, into `X_HL` (resized), from raw joint values (size joints()).
  void ForwardKinematics(const std::vector<double>& joint_values, std::vector<Eigen::Isometry3d>& X_HL) const;

 private:
  HandModel() = default;

  std::string name_;
  std::filesystem::path source_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  int palm_link_ = 0;
  Dof spread_;
  std::vector<Dof> fingers_;
  GraspSettings settings_;
  std::vector<int> finger_of_link_;
  std::vector<char> collision_enabled_;  // links x links
  double thinnest_ = 0.0;
  std::vector<double> joint_reach_;
  double reach_ = 0.0;
  Eigen::Isometry3d X_HR_ = Eigen::Isometry3d::Identity();  // root link R in H

  friend class HandLoader;
};

/// Axis-aligned bounds, in H, of the hand's collision shapes at `joint_values` (size
/// joints(), rad); exact for boxes, cylinders and spheres. Throws std::invalid_argument
/// for the wrong number of joint values.
Eigen::AlignedBox3d HandBounds(const HandModel& hand, const std::vector<double>& joint_values);

/// The hand's size, m: the largest extent of HandBounds in the preshape (fingers open at
/// their lower bounds, spread at the preset). What an object's size is compared with to
/// tell a file read in the wrong unit (Barrett: 0.35 m, the fingers stretched out).
double HandSpan(const HandModel& hand);

/// The folders searched for hand descriptions (<folder>/<name>/<name>.yaml), in order:
/// only $DTGRASP_HANDS_DIR when that is set (and not empty); else the installed data next
/// to the running executable, <exe folder>/../share/dtgrasp/hands (so an installed or
/// moved binary finds its hands), then the source tree's hands/ (the build tree's
/// binaries). Each entry says where it came from ("$DTGRASP_HANDS_DIR", "next to the
/// executable", "the source tree").
struct HandsFolder {
  std::filesystem::path path;
  std::string origin;
};
std::vector<HandsFolder> HandsSearchPath();
/// The same for an explicit environment value and executable path (empty: not set or
/// not known), for tests.
std::vector<HandsFolder> HandsSearchPath(const std::string& env_hands_dir, const std::filesystem::path& executable);
/// The first folder of HandsSearchPath() that holds `name`/`name`.yaml (by default the
/// Barrett's). Throws HandError as HandConfigPath.
std::filesystem::path HandsDir(std::string_view name = "barrett");
/// HandsDir(name) / name / (name + ".yaml"), e.g. HandConfigPath("barrett").
/// Throws HandError for a name that is not a plain folder name, or when no folder holds
/// the hand: the message lists every file looked for.
std::filesystem::path HandConfigPath(std::string_view name);

}  // namespace dtgrasp::hand
