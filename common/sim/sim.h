#pragma once
// Grasp simulation on the original mesh (docs/method.md §6): the hand approaches from a
// start pose until it touches, closes its fingers as GraspIt!'s autoGrasp does
// (couplings, breakaway, each finger on its own, spread held), and the contacts within
// the contact threshold are reported on the object's surface, with the quality of the
// grasp from common/quality.
//
// Collision is ODE's (double precision, OPCODE trimesh): the object is its triangle
// mesh, each hand link its primitives. ODE reports only overlaps, so contact is found by
// bisection between a free and an overlapping configuration, and steps are kept below half
// the thinnest link (a primitive that jumps wholly inside the mesh is not seen).
//
// Threading (docs/conventions.md §6): SimModel is immutable and shared; each thread owns a SimData
// (its ODE geoms) and calls Evaluate with it. Evaluate is deterministic: the same model
// and request give bitwise the same result, on any thread, whatever ran before.
// The mesh queries run in parallel when ODE has thread-local collision caches
// (ODE_EXT_mt_collisions), as the ODE that scripts/build-ode builds does; with Debian's
// libode8 (-DDTGRASP_SYSTEM_ODE=ON) they are serialised on a process-wide mutex: threads
// are still safe and give the same results, but do not run the mesh queries in parallel.
//
// Frames (common/math/NOTATION.md): O object (the mesh's frame), H hand (palm; approach
// along the hand's approach axis, +z_H for the Barrett), L a link.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/triangle_mesh.h"
#include "hand/hand_model.h"
#include "quality/quality.h"
#include "sim/obstacles.h"

namespace dtgrasp::sim {

/// Whether the linked ODE runs triangle-mesh queries of several threads at once (it has
/// ODE_EXT_mt_collisions); if not, they are serialised and threads do not speed the
/// simulation up.
bool MeshQueriesRunInParallel();

/// The hand and one object, immutable; share it between threads.
class SimModel {
 public:
  /// `mesh` in O, metres: the object as given (not simplified). Its triangles' normals
  /// tell the contacts which side is outside (docs/method.md §6), so the winding is first
  /// made consistent and outward per component
  /// (geometry::OrientOutward: faces flipped in the file, meshes wound inside out, closed
  /// or open). Computes the centre of mass and max radius for the quality.
  /// Throws geometry::MeshError for an invalid mesh (non-finite vertex, bad index, no
  /// triangle of non-zero area), std::invalid_argument for a null hand.
  SimModel(std::shared_ptr<const hand::HandModel> hand, geometry::TriangleMesh mesh);
  /// SimData keeps a pointer to its model: a model stays where it was made.
  SimModel(const SimModel&) = delete;
  SimModel& operator=(const SimModel&) = delete;

  const hand::HandModel& hand() const { return *hand_; }
  const std::shared_ptr<const hand::HandModel>& hand_ptr() const { return hand_; }
  /// The object mesh in O, its winding made consistent and outward.
  const geometry::TriangleMesh& mesh() const { return mesh_; }
  /// Unit outward normal of each triangle, in O.
  const std::vector<Eigen::Vector3d>& triangle_normals() const { return normals_; }
  const Eigen::Vector3d& p_OCm() const { return p_OCm_; }  ///< centre of mass, in O
  double max_radius() const { return max_radius_; }         ///< largest Cm-to-vertex distance, m
  /// Closed two-manifold: then a start pose with a link wholly inside the object is also
  /// recognised (ray parity), not only overlaps.
  bool watertight() const { return watertight_; }

  // For SimData: the arrays ODE reads (ODE keeps pointers into them).
  const std::vector<double>& ode_vertices() const { return ode_vertices_; }
  const std::vector<std::uint32_t>& ode_indices() const { return ode_indices_; }

 private:
  std::shared_ptr<const hand::HandModel> hand_;
  geometry::TriangleMesh mesh_;
  std::vector<Eigen::Vector3d> normals_;
  Eigen::Vector3d p_OCm_ = Eigen::Vector3d::Zero();
  double max_radius_ = 0.0;
  bool watertight_ = false;
  std::vector<double> ode_vertices_;
  std::vector<std::uint32_t> ode_indices_;
};

namespace internal {
class Scene;
}

/// Wall-clock seconds of the last Evaluate on a SimData (for benchmarks; not part of
/// the deterministic result).
struct EvalTiming {
  double approach = 0.0;  ///< start check and approach to first contact
  double close = 0.0;     ///< closing the fingers
  double contacts = 0.0;  ///< finding and merging the contacts
  double quality = 0.0;   ///< ε (and volume)
};

/// Per-thread scratch of the simulation: ODE geoms for the object and the hand links.
/// Not thread-safe; one per thread. Movable, not copyable.
class SimData {
 public:
  /// Builds the ODE objects (the mesh's collision tree: O(n log n) in triangles).
  /// `model` must outlive the SimData.
  explicit SimData(const SimModel& model);
  ~SimData();
  SimData(SimData&&) noexcept;
  SimData& operator=(SimData&&) noexcept;
  SimData(const SimData&) = delete;
  SimData& operator=(const SimData&) = delete;

  const EvalTiming& last_timing() const { return timing_; }

  // For the implementation.
  internal::Scene& scene() { return *scene_; }
  const SimModel* model() const { return model_; }
  EvalTiming& timing() { return timing_; }

 private:
  const SimModel* model_;
  std::unique_ptr<internal::Scene> scene_;
  EvalTiming timing_;
};

/// One grasp to simulate. Unset optionals take the hand's grasp config value.
struct EvalRequest {
  /// Start pose of the hand frame H in O. Rotation orthonormal within 1e-6.
  Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();
  /// Spread DOF, rad, within the hand's spread range; unset: the config's preset
  /// (Barrett: 60 deg).
  std::optional<double> spread;
  /// Coulomb friction coefficient for ε, math::kFrictionMuRange ([0, 10], math/ranges.h).
  /// 1.0: rubber on plastic (GraspIt!).
  double mu = 1.0;
  /// m, (0, 0.005]: a link this close to the object is in contact; contact is bisected to
  /// half of it. Unset: config (0.2 mm, GraspIt!'s).
  std::optional<double> contact_threshold;
  /// m, (0, 10]: longest approach along the approach axis. Unset: config (0.15 m).
  std::optional<double> max_travel;
  /// m, approach step, (0, thinnest shape / 2). Unset: 0.45 x the thinnest shape.
  std::optional<double> approach_step;
  /// DOF per closing step, rad (m for a prismatic DOF), (0, 0.1]. Unset: config (0.01, GraspIt!'s).
  std::optional<double> close_step;
  /// m, [0, 0.05]: contacts of one link closer than this are merged. Unset: config (3 mm).
  std::optional<double> merge_distance;
  /// Closing fingers also stop on other links of the hand (GraspIt! does).
  bool self_collision = true;
  /// Compute ε and force closure (common/quality) from the contacts.
  bool compute_quality = true;
  /// Also compute the hull volume (needs the full 6-D hull: slower).
  bool compute_volume = false;
  quality::Method quality_method = quality::Method::kFast;
  /// The environment's occupied space around the object (sim/obstacles.h), or null for
  /// none. The approach stops where the hand would meet an obstacle, as at the object,
  /// and each finger stops where it would meet one; contacts are only ever with the
  /// object. A start pose that meets one is kStartInCollision (start_blocked). Throws
  /// std::invalid_argument when the ball of the hand's reach plus max_travel about the
  /// start pose's origin is not inside the region the obstacles were taken from (the hand
  /// could meet an obstacle that is not there).
  std::shared_ptr<const Obstacles> obstacles;
};

enum class EvalStatus {
  kGrasped,           ///< approached, touched, fingers closed (see contacts and ε)
  /// The hand overlaps the object (or a link is inside it) at the start pose, or meets an
  /// obstacle there (EvalResult::start_blocked).
  kStartInCollision,
  /// Nothing of the hand touched within max_travel; or (quality computed, not force
  /// closure) the fingers closed on nothing: no finger contact that the closing pressed
  /// into, e.g. a gripper's jaws on top of an object wider than their stroke. The final
  /// pose is then where the approach stopped, with what it touched in `contacts`.
  kMissed,
  /// Closed on the object, but the hand at its final pose meets an obstacle of the
  /// environment (set by planner::EvaluateCandidate's independent check against the
  /// octree; Evaluate's own obstacles stop the hand before it meets one).
  kFinalBlocked,
};

/// "grasped", "start_in_collision", "missed", "final_blocked".
std::string_view ToString(EvalStatus status);

/// A contact on the object's surface.
struct Contact {
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();     ///< on the surface, in O
  Eigen::Vector3d nhat_OC = Eigen::Vector3d::UnitZ(); ///< the object's outward unit normal there, in O
  int link = -1;                                      ///< index into hand().links()
  std::string link_name;
  std::uint32_t triangle = 0;  ///< the triangle the point lies on
  int merged = 1;              ///< shape–triangle pairs within the merge distance that this one stands for, >= 1
};

/// Why a finger stopped.
enum class FingerStop {
  kNotMoved,  ///< the evaluation ended before closing
  kContact,   ///< its last joint stopped on contact (object, hand or obstacle)
  kLimit,     ///< it reached its DOF limit (after any breakaway)
};

/// "not_moved", "contact", "limit".
std::string_view ToString(FingerStop stop);

struct FingerOutcome {
  FingerStop stop = FingerStop::kNotMoved;
  double value = 0.0;           ///< DOF value at the end, rad (m for a prismatic DOF)
  bool broke_away = false;      ///< a breakaway joint stopped and later joints went on
  bool touched_object = false;  ///< some link of the finger is in contact with the object
  bool touched_obstacle = false;  ///< a link of the finger stopped at an obstacle
};

struct EvalSteps {
  int approach = 0;            ///< approach steps taken (each a collision test of the hand)
  int approach_bisection = 0;  ///< bisection steps to the first contact
  int close = 0;               ///< finger steps, summed over fingers
  int close_bisection = 0;     ///< bisection steps, summed over fingers
  long collision_queries = 0;  ///< ODE primitive-vs-mesh and primitive-vs-primitive tests
};

struct EvalResult {
  EvalStatus status = EvalStatus::kMissed;
  /// The hand's pose at the end, in O: the start pose moved along the approach axis to
  /// the first contact (kGrasped; kMissed when the fingers closed on nothing), by
  /// max_travel (kMissed otherwise), or not (kStartInCollision).
  Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();
  double approach_distance = 0.0;  ///< m travelled from the start pose
  std::vector<double> joint_values;  ///< per hand joint, rad (m for prismatic joints), at the end
  std::vector<FingerOutcome> fingers;  ///< per closing DOF
  std::vector<Contact> contacts;       ///< grouped by link in link order
  /// With obstacles: the start pose meets one (status kStartInCollision).
  bool start_blocked = false;
  /// With obstacles: the approach stopped at one before the hand touched the object (the
  /// fingers then closed from there).
  bool approach_stopped = false;
  /// Quality (when computed and status == kGrasped).
  bool quality_computed = false;
  double epsilon = 0.0;
  std::optional<double> volume;
  bool force_closure = false;
  quality::QualityStatus quality_status = quality::QualityStatus::kTooFewWrenches;
  /// The fast ε hit a numerical inconsistency and qhull gave the answer instead.
  bool quality_fell_back = false;
  EvalSteps steps;
};

/// The approach step when EvalRequest::approach_step is unset: 0.45 x the hand's thinnest
/// shape, m (below half of it, so no link can jump wholly inside the mesh).
double DefaultApproachStep(const hand::HandModel& hand);

/// Simulates one grasp. Expected outcomes (missed, start in collision, no force closure)
/// are in the result. Throws std::invalid_argument for a bad request (non-finite or
/// non-rigid pose, spread out of range, a setting out of its range) and when `data` was
/// made for another model.
EvalResult Evaluate(const SimModel& model, SimData& data, const EvalRequest& request);

/// The contacts as common/quality takes them (inward normals).
std::vector<quality::Contact> QualityContacts(const std::vector<Contact>& contacts);

/// ε (and the volume when asked) of these contacts on the model's object: torques about
/// model.p_OCm() scaled by model.max_radius(), friction μ, the given method. The one place
/// a grasp's quality request is built (Evaluate uses it; so does the planner for volumes).
quality::QualityResult GraspQuality(const SimModel& model, const std::vector<Contact>& contacts, double mu,
                                    quality::Method method, bool compute_volume);

/// Deepest overlap (m) ODE reports between any link of the hand in this configuration
/// and the object (0 when none overlaps): a check for tests and diagnosis.
double MaxPenetration(const SimModel& model, SimData& data, const Eigen::Isometry3d& X_OH,
                      const std::vector<double>& joint_values);

/// Pairs of links (a < b, in order) that overlap in this configuration among the pairs
/// hand::HandModel::CollisionEnabled tests: a check that a preshape is valid.
std::vector<std::pair<int, int>> SelfCollisions(const SimModel& model, SimData& data,
                                                const std::vector<double>& joint_values);

}  // namespace dtgrasp::sim
