#pragma once
// The decomposition-tree grasp planner (paper §III.B, docs/method.md §5–9): candidates on
// the superquadrics of the tree, level by level (1 = the root, n = the leaves), simulated
// on the original mesh, ranked by ε, clustered into distinct grasps.
//
// Modes:
//   greedy   levels 1, 2, …, n; stop after the first level whose best ε reaches the
//            threshold, i.e. that has a force-closure grasp with ε >= threshold (the
//            paper's greedy strategy).
//   full     every level: all 2n − 1 nodes.
//   level=k  the k-part decomposition only (PartsAtLevel(k)): the paper's single-level
//            planner of its Fig. 4.
//
// Determinism: candidates are evaluated on a pool of threads, one sim::SimData each, and
// collected by their position in the planning order, so the result (everything but the
// timings) is the same for any number of threads and on every run.
//
// Frames (common/math/NOTATION.md): O object, H hand.

#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "environment/culling.h"
#include "planner/candidates.h"
#include "planner/ranking.h"
#include "planner/refine.h"
#include "sim/sim.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::planner {

enum class Mode {
  kGreedy,  ///< levels in order until one reaches the threshold
  kFull,    ///< all levels (2n − 1 nodes)
  kLevel,   ///< the decomposition at one level k (k nodes)
};

/// Most simulation threads PlannerConfig::threads may ask for. More threads than cores
/// do not simulate faster but slower: each thread that simulates builds its own copy of
/// the mesh's collision tree (about 70 ms for 40 000 triangles), and with an ODE that
/// serialises the mesh queries (sim::MeshQueriesRunInParallel) they contend for its lock.
inline constexpr int kMaxThreads = 64;

/// Configuration of one planning job. Plain data with defaults (docs/conventions.md §8).
struct PlannerConfig {
  /// The decomposition the tree must come from (the lead's cache key); Plan checks that
  /// the tree has `decomposition.leaves` leaves. leaves = n = 6 for the Barrett hand.
  superquadric::DecompositionConfig decomposition;
  Mode mode = Mode::kGreedy;
  /// k for Mode::kLevel, in [1, decomposition.leaves]; ignored otherwise.
  int level = 0;
  /// ε a grasp needs to count as stable, and the greedy stop (paper: 0.1); range
  /// math::kQualityThresholdRange ([0, inf), math/ranges.h).
  double threshold = 0.1;
  CandidateConfig candidates;
  DistinctConfig distinct;
  /// Distinct grasps reported (PlanResult::grasps); range math::kTopRange ([0, inf)).
  int top = 10;
  /// The simulation request every candidate uses: its X_OH and spread are set from the
  /// candidate; everything else (friction mu, quality method, contact threshold, travel,
  /// steps) is taken as is. compute_volume is ignored: volumes are computed only for the
  /// reported grasps (compute_volume below).
  sim::EvalRequest simulation;
  /// Compute the grasp wrench space volume of the reported grasps (from their contacts).
  bool compute_volume = true;
  /// Simulation threads, [0, kMaxThreads]; 0 = std::thread::hardware_concurrency() (at
  /// most kMaxThreads). The result does not depend on it.
  int threads = 0;
  /// The simulation budget: at most this many simulations in total, 0 = no limit. When
  /// the plan has more candidates, the budget takes the most promising (MostPromising:
  /// approach rays passing nearest the object's centroid): outside greedy mode those of
  /// the whole tree, so a deeper level's may run instead of the root's; in greedy mode
  /// those of each round, up to what is left. Rounds keep their order, and each simulates
  /// the candidates taken in id order. PlanStats::budget_reached says when it cut the plan.
  std::size_t max_simulations = 0;
  /// Most candidates one round (one level; mode level=K: its K parts) may have, 0 = no
  /// cap. A round over it is refused before any of it is simulated: that many means an
  /// object far larger than the hand (a file in the wrong unit) or a spacing far too
  /// fine. 100 000 is ample: a 0.42 x 0.63 x 0.98 m box has 5 000 at level 1 (25.4 mm).
  std::size_t max_candidates = 100000;
  /// The environment's obstacles (environment::Culler: the occupied octree in W, the
  /// object's pose X_WO, clearance), or null for none. A candidate whose hand meets
  /// occupied space at its start pose, or on its approach to the superquadric (moved
  /// along approach_O by its standoff), is culled when its round is made: not simulated,
  /// counted in LevelStats::start_blocked or approach_blocked. A simulated grasp whose
  /// hand at its final pose meets occupied space is kFinalBlocked (EvaluateCandidate):
  /// never ranked. The simulation sees the obstacles through simulation.obstacles (the
  /// hand stops at them); UseEnvironment sets both from one octree.
  std::shared_ptr<const environment::Culler> culler;
  /// Local refinement of the best distinct grasps after the rounds (planner/refine.h);
  /// refine.top = 0: none. Under max_simulations, refinement's simulations count against
  /// it (the rounds get max_simulations minus RefineConfig's share).
  RefineConfig refine;

  /// Throws std::invalid_argument naming the first field out of range, e.g.
  /// "PlannerConfig.threshold = -1 is out of range [0, inf)"; the nested configs name
  /// theirs ("DecompositionConfig.leaves = 0 ...", "CandidateConfig.spacing = ...").
  void Validate() const;
};

/// "greedy", "full", "level=K".
std::string ModeString(Mode mode, int level);
/// Parses "greedy", "full" or "level=K" (K a positive integer) into (mode, level; 0 unless
/// kLevel). Throws std::invalid_argument naming the text.
std::pair<Mode, int> ParseMode(std::string_view text);

/// One simulated candidate.
struct Evaluation {
  Candidate candidate;
  sim::EvalResult result;
  /// ε if grasped with force closure, else 0.
  double epsilon() const { return result.status == sim::EvalStatus::kGrasped ? result.epsilon : 0.0; }
  bool force_closure() const { return result.status == sim::EvalStatus::kGrasped && result.force_closure; }
};

/// A reported distinct grasp: the best of its cluster.
struct Grasp {
  int rank = 0;    ///< 0-based among the distinct grasps, best first
  CandidateId id;  ///< the candidate it came from
  int level = 1;   ///< level at which the candidate's node appears in the tree
  int node = 0;    ///< = id.node
  double epsilon = 0.0;
  /// GWS volume from the final contacts (when PlannerConfig::compute_volume).
  std::optional<double> volume;
  bool stable = false;           ///< epsilon >= threshold
  std::size_t cluster_size = 1;  ///< force-closure candidates in its cluster, itself included
  Candidate candidate;           ///< start pose, approach point, thumb
  sim::EvalRequest request;  ///< exactly what was simulated: Evaluate(model, data, request) gives `result`
  /// The simulation: final X_OH, joint values, fingers, contacts, ε (volume set as above).
  sim::EvalResult result;
};

/// Counters of one planning round (one level; for Mode::kLevel the single round k).
struct LevelStats {
  int level = 1;
  std::vector<int> nodes;     ///< the nodes planned on, ascending
  std::size_t generated = 0;  ///< candidates made on those nodes
  /// Of them culled before simulation (PlannerConfig::culler): the hand meets occupied
  /// space at the start pose / on the approach.
  std::size_t start_blocked = 0;
  std::size_t approach_blocked = 0;
  /// Of the rest, those simulated (fewer only under max_simulations)
  std::size_t simulated = 0;
  std::size_t start_in_collision = 0;
  std::size_t missed = 0;
  /// Closed on the object, but the hand at its final pose meets an obstacle (the culler's
  /// test with no sweep): never ranked.
  std::size_t final_blocked = 0;
  std::size_t not_force_closure = 0;  ///< grasped, ε = 0
  /// Grasped, but ε could not be computed (qhull precision error even with joggled
  /// input): not counted as not_force_closure, and never ranked.
  std::size_t quality_failed = 0;
  std::size_t force_closure = 0;      ///< grasped, ε > 0
  std::size_t stable = 0;             ///< ε >= threshold
  /// Of the grasped, those whose fast ε fell back to qhull (also counted in their outcome).
  std::size_t quality_fallbacks = 0;
  /// Of `nodes`, those whose superquadric is a thin box standing in for a flat part
  /// (superquadric::FitStatus::kFlat).
  std::size_t flat_nodes = 0;
  double best_epsilon = 0.0;
  double seconds = 0.0;  ///< wall time of the round (not deterministic)
};

struct PlanStats {
  std::vector<LevelStats> levels;  ///< rounds in planning order
  std::size_t generated = 0;       ///< sums over the rounds
  std::size_t start_blocked = 0;
  std::size_t approach_blocked = 0;
  std::size_t simulated = 0;
  std::size_t start_in_collision = 0;
  std::size_t missed = 0;
  std::size_t final_blocked = 0;
  std::size_t not_force_closure = 0;
  std::size_t quality_failed = 0;
  std::size_t force_closure = 0;
  std::size_t stable = 0;
  std::size_t quality_fallbacks = 0;
  std::size_t flat_nodes = 0;
  std::size_t distinct = 0;         ///< distinct force-closure grasps (all clusters)
  std::size_t distinct_stable = 0;  ///< of them with ε >= threshold
  double best_epsilon = 0.0;
  bool greedy_stopped = false;  ///< greedy reached the threshold before the last level
  bool budget_reached = false;  ///< max_simulations cut the plan short
  /// Refinement (PlannerConfig::refine): grasps refined, of them improved and taken (an
  /// improvement that lands on another reported grasp, or on a search's grasp taken
  /// before, is dropped: ranked again, the two would be one), simulations spent (not in
  /// `simulated`, which counts the rounds'). The searches' other distinct grasps are
  /// ranked too (MergeRefinements).
  std::size_t refined = 0;
  std::size_t refined_improved = 0;
  std::size_t refinement_simulations = 0;
  int threads = 1;              ///< threads used
  double seconds = 0.0;         ///< wall time of Plan (not deterministic)
};

struct PlanResult {
  /// Every simulated candidate, in planning order (round, then candidate id).
  std::vector<Evaluation> evaluations;
  /// Indices into `evaluations` of the force-closure grasps, by ε descending, ties by id.
  std::vector<std::size_t> ranking;
  /// The top `top` distinct grasps, best first.
  std::vector<Grasp> grasps;
  PlanStats stats;
};

/// What the progress callback sees.
struct PlanProgress {
  int level = 1;              ///< the round's level
  int round = 1;              ///< 1-based round
  int rounds = 1;             ///< rounds at most (greedy may stop earlier)
  std::size_t done = 0;       ///< candidates of this round simulated
  std::size_t total = 0;      ///< candidates of this round to simulate
  std::size_t simulated = 0;  ///< over all rounds so far
  double best_epsilon = 0.0;  ///< best ε so far, over all rounds
  /// The refinement phase (after the rounds): done/total then count its simulations
  /// against its budget.
  bool refining = false;
};

/// Called at the start of each round and after every simulation. Calls never overlap
/// (they are serialised), but may come from any of the planner's threads: keep it short.
/// An exception thrown from it aborts the plan and is rethrown by Plan.
using ProgressCallback = std::function<void(const PlanProgress&)>;

/// A planning round has more candidates than PlannerConfig::max_candidates. what() names
/// the level, the count, the cap and the spacing.
class CandidateLimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The simulation request of a candidate: config.simulation with the candidate's X_OH and
/// spread, no volume.
sim::EvalRequest MakeRequest(const Candidate& candidate, const PlannerConfig& config);

/// The centroid of the decomposed cloud, in O: the mean of tree.points (area-weighted
/// surface samples). Zero for a tree without points.
Eigen::Vector3d CloudCentroid(const superquadric::DecompositionTree& tree);

/// How far the candidate's approach ray {p_OA + t approach_O : t >= 0} passes from p_O, m
/// (|p_O - p_OA| when p_O lies behind the approach point). The budget's measure of
/// promise: ε takes its torques about the centre of mass, and a hand closing around a
/// line through it tends to balance them best (on the bench's objects, taking the
/// budget's candidates by it raised the mean ε of the top 10 distinct grasps at 100
/// simulations by about a tenth).
double ApproachRayDistance(const Candidate& candidate, const Eigen::Vector3d& p_O);

/// Of the candidates of `rounds` (taken in that order), which `n` are the most promising:
/// the smallest ApproachRayDistance to p_O, ties by round, then position. Returns one
/// mask per round (true = taken); all true when there are at most n.
std::vector<std::vector<bool>> MostPromising(const std::vector<const std::vector<Candidate>*>& rounds, std::size_t n,
                                             const Eigen::Vector3d& p_O);

/// Candidates of the given nodes, in id order (node ascending, then point, orientation),
/// their approaches aimed (CandidateConfig::aim) at the tree's CloudCentroid.
/// Throws std::out_of_range for a node id outside the tree, as GenerateCandidates.
std::vector<Candidate> NodeCandidates(const superquadric::DecompositionTree& tree,
                                      const std::vector<int>& nodes, const hand::GraspSettings& settings,
                                      const CandidateConfig& config);

/// Whether `candidate`'s hand meets the culler's occupied space: in its preshape (fingers
/// open, its spread) at its start pose, or moved along approach_O by its standoff (the
/// distance from the start pose to the approach point A, where the palm meets the
/// superquadric).
environment::Blocked CullCandidate(const environment::Culler& culler, const Candidate& candidate);

/// Obstacles from one octree for both uses: config.culler (culling, final check) and
/// config.simulation.obstacles (the simulation's hand stops at them). `occupied` in W,
/// X_WO the object's pose, `clearance` (m, [0, 0.05]) the distance the hand keeps;
/// the simulation takes the occupied leaves within region_O (in O: SimulationRegion for
/// a plan's candidates, ReachRegion for one start pose), and refuses a start pose from
/// which the hand could reach outside it. Throws std::invalid_argument as
/// environment::Culler does, and for a null hand or an empty region.
void UseEnvironment(PlannerConfig& config, std::shared_ptr<const octomap::OcTree> occupied,
                    const Eigen::Isometry3d& X_WO, double clearance, std::shared_ptr<const hand::HandModel> hand,
                    const Eigen::AlignedBox3d& region_O);

/// The box (in O) that every simulation of the tree's candidates stays in: each node's
/// superquadric's bounding box (its approach points lie on it), grown by the standoff
/// (the start poses), by ReachRegion's radius and, with refinement on, by the farthest
/// refinement moves a start.
Eigen::AlignedBox3d SimulationRegion(const hand::HandModel& hand, const superquadric::DecompositionTree& tree,
                                     const PlannerConfig& config);

/// How far refinement moves a start from its approach point A beyond the start's own
/// distance from A, at most, m: bound x (sqrt(2) step_position + step_standoff) (the tilt
/// turns the start about A, keeping its distance).
double RefineMove(const RefineConfig& refine);

/// The box (in O) that every simulation of the refinement of `candidate` stays in: about
/// its approach point A, the start's distance from A plus RefineMove plus ReachRegion's
/// radius either way. Throws std::invalid_argument for a candidate that is not finite.
Eigen::AlignedBox3d RefineRegion(const hand::HandModel& hand, const Candidate& candidate, const PlannerConfig& config);

/// The box (in O) that a simulation starting with the hand's origin at p_OH stays in:
/// p_OH ± (the hand's reach + the max travel + the largest clearance, 0.05 m).
Eigen::AlignedBox3d ReachRegion(const hand::HandModel& hand, const Eigen::Vector3d& p_OH, const PlannerConfig& config);

/// Adds one simulated candidate to a round's counters, as LevelStats defines them
/// (simulated, then exactly one of start_in_collision, missed, final_blocked, quality_failed,
/// not_force_closure, force_closure; stable, quality_fallbacks and best_epsilon on top).
void Tally(const Evaluation& evaluation, double threshold, LevelStats& stats);

/// Indices of the force-closure evaluations by ε descending, ties by candidate id.
std::vector<std::size_t> Rank(const std::vector<Evaluation>& evaluations);

// --- The stages -----------------------------------------------------------------------
// Plan runs exactly these stages in one process; the distributed pipeline runs the same
// ones in its services (candidates: Planning with RoundsConfig, and with refinement
// RankAndCluster and RefineTasks once the rounds are done; sim-worker: EvaluateCandidate
// and RunRefineTask; ranker: SumRounds and RankAndCluster, RefineTasks and
// MergeRefinements, then AddVolumes). So a distributed plan equals Plan's result by
// construction, whatever computed each evaluation and in whichever order.

/// One planning round ready to simulate.
struct Round {
  int index = 0;  ///< 0-based position in the planning order
  /// The round's counters so far: level, nodes (ascending), generated, flat_nodes.
  LevelStats level;
  /// The candidates to simulate, in id order: all the round's, or under
  /// PlannerConfig::max_simulations those the budget took (MostPromising; outside greedy
  /// mode possibly none).
  std::vector<Candidate> candidates;
};

/// The independent final check: with a culler, a grasped result whose hand at its final
/// pose (X_OH, joint values) meets the culler's occupied space becomes
/// sim::EvalStatus::kFinalBlocked. (The simulation's own obstacles stop the hand before
/// it meets one; this catches a simulation run without them.)
void CheckFinalPose(const environment::Culler* culler, sim::EvalResult& result);

/// Simulates one candidate: sim::Evaluate with MakeRequest(candidate, config), then
/// CheckFinalPose with config.culler.
sim::EvalResult EvaluateCandidate(const sim::SimModel& model, sim::SimData& data, const Candidate& candidate,
                                  const PlannerConfig& config);

/// The planning job as a sequence of rounds, without simulating: makes each round's
/// candidates (generate), takes its results (merge), and decides whether another round
/// follows (greedy stop, budget). Single-threaded; the caller simulates a round's
/// candidates however it likes and hands back their results in candidate order.
///
/// Rounds are taken (NextRound) and completed (CompleteRound) in planning order. In greedy
/// mode one round is in progress at a time: whether another follows depends on its
/// results. Outside greedy mode nothing depends on results (every round runs, some
/// perhaps with no candidate the budget took), so rounds may be taken ahead: NextRound gives the next one while earlier ones
/// are still in progress, and the distributed pipeline simulates them all at once. The
/// plan is the same either way: outside greedy mode the budget's candidates are chosen
/// over the whole tree when the Planning is made (PlannerConfig::max_simulations), before
/// any result exists; in greedy mode in each round, from what is left of it.
class Planning {
 public:
  /// Validates config and tree as Plan does (same exceptions). Outside greedy mode every
  /// round is made here, so a round over config.max_candidates throws
  /// CandidateLimitError before anything is simulated. Keeps references to
  /// `tree` and `config`: both must outlive the Planning.
  Planning(const superquadric::DecompositionTree& tree, const PlannerConfig& config,
           const hand::GraspSettings& settings);

  /// Rounds the plan has at most (in greedy mode the greedy stop or the budget may end it
  /// sooner).
  int planned_rounds() const { return static_cast<int>(specs_.size()); }
  /// No round is left: the plan is over.
  bool done() const { return done_; }
  /// Whether NextRound may be called while rounds are in progress: outside greedy mode.
  bool takes_ahead() const { return config_.mode != Mode::kGreedy; }
  /// The next round in planning order, or nullopt when no round is left to take: done(),
  /// or (outside greedy mode) every round the plan runs is taken already, while some are
  /// still in progress. Precondition in greedy mode: no round is in progress (the one
  /// returned before has been completed); asking then aborts (our bug). Throws
  /// CandidateLimitError for a greedy round over config.max_candidates.
  std::optional<Round> NextRound();
  /// Rounds taken and not completed yet (at most 1 in greedy mode).
  int rounds_in_progress() const { return static_cast<int>(taken_ - next_); }
  /// Takes the results of `round`, the earliest round in progress (rounds complete in
  /// the order NextRound gave them), results[i] of round.candidates[i]; tallies them
  /// (Tally), records `seconds` as the round's wall time, and decides what follows.
  /// Throws std::invalid_argument when the round is not the earliest in progress or the
  /// result count differs.
  void CompleteRound(Round round, std::vector<sim::EvalResult> results, double seconds);

  /// The counters so far (PlanStats::distinct, distinct_stable, threads and seconds are
  /// RankAndCluster's and the caller's).
  const PlanStats& stats() const { return stats_; }
  /// Every evaluation so far, in planning order.
  const std::vector<Evaluation>& evaluations() const { return evaluations_; }
  /// Moves the evaluations out (the Planning keeps none).
  std::vector<Evaluation> TakeEvaluations() { return std::move(evaluations_); }

 private:
  struct Spec {
    int level = 1;
    std::vector<int> nodes;
  };
  void Prepare(std::size_t r);

  const superquadric::DecompositionTree& tree_;
  const PlannerConfig& config_;
  hand::GraspSettings settings_;
  std::vector<Spec> specs_;
  std::vector<std::optional<Round>> prepared_;
  std::size_t next_ = 0;   // the next round to complete: the earliest in progress, if any
  std::size_t taken_ = 0;  // rounds NextRound gave (those from next_ on are in progress)
  std::size_t end_ = 0;    // rounds the plan runs at most: specs_.size(), or (greedy) fewer once the budget is spent
  std::size_t taken_candidates_ = 0;  // candidates of the rounds taken (under the budget: to simulate)
  Eigen::Vector3d centroid_;          // CloudCentroid(tree_): where the budget's candidates aim
  bool done_ = false;
  PlanStats stats_;
  std::vector<Evaluation> evaluations_;
};

/// PlanStats's totals over `levels` (the rounds in planning order): sums of the counters,
/// the best ε; flags, distinct counts, threads and seconds are left at their defaults.
PlanStats SumRounds(std::vector<LevelStats> levels);

/// The final stage: ranks `evaluations` (planning order) by ε, clusters them into
/// distinct grasps and reports the top config.top, with `stats` completed by the distinct
/// counts. Volumes are not computed (AddVolumes). Deterministic: depends only on the
/// evaluations and config.
PlanResult RankAndCluster(std::vector<Evaluation> evaluations, PlanStats stats, const PlannerConfig& config);

// --- Refinement's stages (Plan runs them after RankAndCluster when refine.top > 0) -------

/// The rounds' share of a total budget: `config` with max_simulations less what
/// refinement keeps (RefineConfig::budget_share, at most top x per_grasp); `config`
/// itself without a budget or refinement. Plan's Planning runs with it.
PlannerConfig RoundsConfig(const PlannerConfig& config);

/// One grasp to refine: the reported grasp `grasp` (its rank), where it started and what
/// its simulation gave, and the simulations it may spend.
struct RefineTask {
  std::size_t grasp = 0;
  Candidate candidate;
  sim::EvalResult start;
  std::size_t budget = 0;
};

/// The tasks of refining `ranked`'s best config.refine.top grasps (RankAndCluster's
/// result): refinement's budget, top x per_grasp or what the total budget leaves after
/// ranked.stats.simulated, shared out evenly, the first grasps getting the remainder.
/// Under a total budget that leaves fewer than kRefineVariables simulations a grasp,
/// fewer grasps are refined (at least one), each with that many: a search of fewer
/// cannot try each of its variables once.
std::vector<RefineTask> RefineTasks(const PlanResult& ranked, const PlannerConfig& config);

/// The most grasps one refinement passes on (Refinement::found after RunRefineTask).
inline constexpr std::size_t kMaxRefinementFound = 64;

/// Runs one task on `data` (RefineGrasp with EvaluateCandidate; a start the culler blocks
/// is not simulated, counts against the budget and scores as no grasp), and keeps of the
/// search's force-closure grasps (Refinement::found) the distinct ones (config.distinct),
/// best first: each kept unless within the tolerances of one kept before, or of the
/// start without a higher ε; at most min(config.top, kMaxRefinementFound).
/// `on_simulation`, if set, is called after each simulation with its result. Deterministic.
Refinement RunRefineTask(const sim::SimModel& model, sim::SimData& data, const RefineTask& task,
                         const PlannerConfig& config,
                         const std::function<void(const sim::EvalResult&)>& on_simulation = {});

/// What is wrong with `refinement` as the outcome of `task` (RunRefineTask with `config`),
/// as a phrase to follow "grasp N" ("is of candidate 0/4/0, not the task's 0/3/1"), or
/// nothing: another candidate's, more simulations than the budget, found grasps more
/// than the simulations or than RunRefineTask keeps, or of another candidate, unmarked
/// or not force closure. For the services that take refinements from sim workers.
std::optional<std::string> RefinementProblem(const RefineTask& task, const Refinement& refinement,
                                             const PlannerConfig& config);

/// Takes the refinements (refined[i] of tasks[i]) into `ranked`: counts them, adds the
/// grasps their searches found (Refinement::found, all of them best first, ties by task)
/// as evaluations — unless one lands within the distinct tolerances of a reported grasp
/// (only a task's improvement, found[0], may land on the task's own grasp, which it then
/// replaces) or of a search's grasp taken before: ranked again, the two would be one —
/// and ranks and clusters again (a refinement with none found but improved, as
/// an older sim worker sends, adds its improvement alone). stats.refined_improved counts
/// the tasks whose improvement (found[0]) was taken.
void MergeRefinements(PlanResult& ranked, const std::vector<RefineTask>& tasks, const std::vector<Refinement>& refined,
                      const PlannerConfig& config);

/// Computes the grasp wrench space volume of each reported grasp from its contacts
/// (Grasp::volume and result.volume), on `threads` threads (<= 1: the caller's). Throws
/// std::runtime_error when a thread cannot be started.
void AddVolumes(const sim::SimModel& model, PlanResult& result, int threads);

/// Plans grasps of model's hand on model's object using `tree` (decomposed from the same
/// object, in O). No stable grasp is an outcome (empty or unstable `grasps`), not an error.
/// Throws std::invalid_argument for a bad config (Validate), a tree whose leaves differ
/// from config.decomposition.leaves or that fails DecompositionTree::Validate, or a level
/// outside [1, n]; CandidateLimitError for a round over config.max_candidates;
/// std::runtime_error when a simulation thread cannot be started; rethrows what a
/// simulation or the callback threw.
PlanResult Plan(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                const PlannerConfig& config, const ProgressCallback& progress = {});

}  // namespace dtgrasp::planner
