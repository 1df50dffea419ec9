#include "planner/planner.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "math/clock.h"
#include "math/errors.h"
#include "math/ranges.h"
#include "planner/worker_pool.h"
#include "quality/quality.h"

namespace dtgrasp::planner {

namespace {

using math::Clock;
using math::Seconds;

constexpr std::string_view kConfig = "PlannerConfig";  // the struct Validate() names in its errors

void AddTo(const LevelStats& s, PlanStats& total) {
  total.generated += s.generated;
  total.start_blocked += s.start_blocked;
  total.approach_blocked += s.approach_blocked;
  total.simulated += s.simulated;
  total.start_in_collision += s.start_in_collision;
  total.missed += s.missed;
  total.final_blocked += s.final_blocked;
  total.not_force_closure += s.not_force_closure;
  total.quality_failed += s.quality_failed;
  total.force_closure += s.force_closure;
  total.stable += s.stable;
  total.quality_fallbacks += s.quality_fallbacks;
  total.flat_nodes += s.flat_nodes;
  total.best_epsilon = std::max(total.best_epsilon, s.best_epsilon);
}

}  // namespace

environment::Blocked CullCandidate(const environment::Culler& culler, const Candidate& candidate) {
  const double travel = (candidate.X_OH.translation() - candidate.p_OA).norm();
  return culler.CheckPreshape(candidate.X_OH, candidate.spread, candidate.approach_O, travel);
}

void Tally(const Evaluation& e, double threshold, LevelStats& s) {
  ++s.simulated;
  switch (e.result.status) {
    case sim::EvalStatus::kStartInCollision:
      ++s.start_in_collision;
      return;
    case sim::EvalStatus::kMissed:
      ++s.missed;
      return;
    case sim::EvalStatus::kFinalBlocked:
      ++s.final_blocked;
      return;
    case sim::EvalStatus::kGrasped:
      break;
  }
  if (e.result.quality_fell_back) ++s.quality_fallbacks;
  if (e.result.quality_status == quality::QualityStatus::kPrecisionError) {
    ++s.quality_failed;
    return;
  }
  if (!e.force_closure()) {
    ++s.not_force_closure;
    return;
  }
  ++s.force_closure;
  if (e.epsilon() >= threshold) ++s.stable;
  s.best_epsilon = std::max(s.best_epsilon, e.epsilon());
}

namespace {

std::string CandidateLimitMessage(const LevelStats& level, const PlannerConfig& config) {
  std::ostringstream msg;
  msg << "level " << level.level << " (node" << (level.nodes.size() == 1 ? "" : "s");
  for (int n : level.nodes) msg << " " << n;
  msg << ") has " << level.generated << " candidates, more than the cap of " << config.max_candidates
      << " (PlannerConfig.max_candidates) at approach points " << config.candidates.spacing
      << " m apart: is the object far larger than the hand (a file in the wrong unit)? Raise the spacing or "
         "the cap to plan on it anyway";
  return msg.str();
}

}  // namespace

void PlannerConfig::Validate() const {
  decomposition.Validate();
  if (mode == Mode::kLevel && !(level >= 1 && level <= decomposition.leaves)) {
    math::ThrowOutOfRange(kConfig, "level", level,
                "[1, leaves = " + std::to_string(decomposition.leaves) + "] for mode level=K");
  }
  if (!math::kQualityThresholdRange.Contains(threshold)) {
    math::ThrowOutOfRange(kConfig, "threshold", threshold, math::kQualityThresholdRange.ToString());
  }
  candidates.Validate();
  distinct.Validate();
  refine.Validate();
  if (!math::kTopRange.Contains(top)) math::ThrowOutOfRange(kConfig, "top", top, math::kTopRange.ToString());
  if (!math::kFrictionMuRange.Contains(simulation.mu))
    math::ThrowOutOfRange(kConfig, "simulation.mu", simulation.mu, math::kFrictionMuRange.ToString());
  if (threads < 0 || threads > kMaxThreads) {
    math::ThrowOutOfRange(kConfig, "threads", threads,
                          "[0, " + std::to_string(kMaxThreads) + "] (0 = one per hardware thread)");
  }
}

std::string ModeString(Mode mode, int level) {
  switch (mode) {
    case Mode::kGreedy:
      return "greedy";
    case Mode::kFull:
      return "full";
    case Mode::kLevel:
      return "level=" + std::to_string(level);
  }
  return "?";
}

std::pair<Mode, int> ParseMode(std::string_view text) {
  if (text == "greedy") return {Mode::kGreedy, 0};
  if (text == "full") return {Mode::kFull, 0};
  constexpr std::string_view kPrefix = "level=";
  if (text.starts_with(kPrefix)) {
    const std::string_view digits = text.substr(kPrefix.size());
    int k = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
    if (ec == std::errc() && end == digits.data() + digits.size() && !digits.empty() && k >= 1) {
      return {Mode::kLevel, k};
    }
  }
  throw std::invalid_argument("planner mode \"" + std::string(text) +
                              "\" is not one of greedy, full, level=K (K a positive integer)");
}

sim::EvalRequest MakeRequest(const Candidate& candidate, const PlannerConfig& config) {
  sim::EvalRequest request = config.simulation;
  request.X_OH = candidate.X_OH;
  request.spread = candidate.spread;
  request.compute_volume = false;
  return request;
}

std::vector<Candidate> NodeCandidates(const superquadric::DecompositionTree& tree,
                                      const std::vector<int>& nodes, const hand::GraspSettings& settings,
                                      const CandidateConfig& config) {
  std::vector<int> sorted = nodes;
  std::sort(sorted.begin(), sorted.end());
  const Eigen::Vector3d aim_O = CloudCentroid(tree);
  std::vector<Candidate> out;
  for (int id : sorted) {
    if (id < 0 || static_cast<std::size_t>(id) >= tree.nodes.size()) {
      throw std::out_of_range("node " + std::to_string(id) + " is not in the tree (" +
                              std::to_string(tree.nodes.size()) + " nodes)");
    }
    const superquadric::DecompositionNode& node = tree.nodes[static_cast<std::size_t>(id)];
    std::vector<Candidate> c = GenerateCandidates(node.superquadric, node.id, node.level, settings, config, aim_O);
    out.insert(out.end(), c.begin(), c.end());
  }
  return out;
}

std::vector<std::size_t> Rank(const std::vector<Evaluation>& evaluations) {
  std::vector<std::size_t> ranking;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    if (evaluations[i].force_closure()) ranking.push_back(i);
  }
  std::sort(ranking.begin(), ranking.end(), [&](std::size_t a, std::size_t b) {
    const double ea = evaluations[a].epsilon(), eb = evaluations[b].epsilon();
    if (ea != eb) return ea > eb;
    if (evaluations[a].candidate.id != evaluations[b].candidate.id) {
      return evaluations[a].candidate.id < evaluations[b].candidate.id;
    }
    return a < b;  // the same candidate twice (not made by Plan): planning order
  });
  return ranking;
}

namespace {

// The largest clearance (environment::Culler's range), so a region holds for any.
constexpr double kMaxClearance = 0.05;

double ReachRadius(const hand::HandModel& hand, const PlannerConfig& config) {
  return hand.reach() + config.simulation.max_travel.value_or(hand.settings().max_travel) + kMaxClearance;
}

}  // namespace

Eigen::AlignedBox3d ReachRegion(const hand::HandModel& hand, const Eigen::Vector3d& p_OH, const PlannerConfig& config) {
  if (!p_OH.allFinite()) throw std::invalid_argument("ReachRegion: the position is not finite");
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(ReachRadius(hand, config));
  return Eigen::AlignedBox3d(p_OH - r, p_OH + r);
}

Eigen::AlignedBox3d SimulationRegion(const hand::HandModel& hand, const superquadric::DecompositionTree& tree,
                                     const PlannerConfig& config) {
  Eigen::AlignedBox3d region;
  for (const superquadric::DecompositionNode& node : tree.nodes) {
    const superquadric::Superquadric& sq = node.superquadric;
    const Eigen::Vector3d half = sq.X_OS.linear().cwiseAbs() * sq.a;
    region.extend(sq.X_OS.translation() - half);
    region.extend(sq.X_OS.translation() + half);
  }
  if (region.isEmpty()) throw std::invalid_argument("SimulationRegion: the tree has no nodes");
  double grow = config.candidates.standoff + hand.settings().tcp_depth + ReachRadius(hand, config);
  if (config.refine.top > 0) grow += RefineMove(config.refine);
  return Eigen::AlignedBox3d(region.min().array() - grow, region.max().array() + grow);
}

double RefineMove(const RefineConfig& r) {
  // Across the approach by up to bound x step_position on each of two axes, backed off by
  // bound x step_standoff; the tilt turns the start about A, keeping its distance.
  return r.bound * (std::sqrt(2.0) * r.step_position + r.step_standoff);
}

Eigen::AlignedBox3d RefineRegion(const hand::HandModel& hand, const Candidate& candidate, const PlannerConfig& config) {
  const double radius =
      (candidate.X_OH.translation() - candidate.p_OA).norm() + RefineMove(config.refine) + ReachRadius(hand, config);
  if (!std::isfinite(radius) || !candidate.p_OA.allFinite()) {
    throw std::invalid_argument("RefineRegion: the candidate is not finite");
  }
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius);
  return Eigen::AlignedBox3d(candidate.p_OA - r, candidate.p_OA + r);
}

void UseEnvironment(PlannerConfig& config, std::shared_ptr<const octomap::OcTree> occupied,
                    const Eigen::Isometry3d& X_WO, double clearance, std::shared_ptr<const hand::HandModel> hand,
                    const Eigen::AlignedBox3d& region_O) {
  if (!hand) throw std::invalid_argument("UseEnvironment: no hand");
  if (!occupied) throw std::invalid_argument("UseEnvironment: no octree");
  auto culler = std::make_shared<const environment::Culler>(occupied, X_WO, std::move(hand), clearance);
  config.simulation.obstacles = environment::SimulationObstacles(*occupied, X_WO, clearance, region_O);
  config.culler = std::move(culler);
}

sim::EvalResult EvaluateCandidate(const sim::SimModel& model, sim::SimData& data, const Candidate& candidate,
                                  const PlannerConfig& config) {
  sim::EvalResult r = sim::Evaluate(model, data, MakeRequest(candidate, config));
  CheckFinalPose(config.culler.get(), r);
  return r;
}

void CheckFinalPose(const environment::Culler* culler, sim::EvalResult& r) {
  if (culler && r.status == sim::EvalStatus::kGrasped &&
      culler->Check(r.X_OH, r.joint_values, Eigen::Vector3d::UnitZ(), 0.0) != environment::Blocked::kNone) {
    r.status = sim::EvalStatus::kFinalBlocked;
  }
}

Eigen::Vector3d CloudCentroid(const superquadric::DecompositionTree& tree) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : tree.points) sum += p;
  return tree.points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(tree.points.size()));
}

double ApproachRayDistance(const Candidate& candidate, const Eigen::Vector3d& p_O) {
  const Eigen::Vector3d v = p_O - candidate.p_OA;
  const double along = v.dot(candidate.approach_O);
  return along <= 0.0 ? v.norm() : (v - along * candidate.approach_O).norm();
}

std::vector<std::vector<bool>> MostPromising(const std::vector<const std::vector<Candidate>*>& rounds, std::size_t n,
                                             const Eigen::Vector3d& p_O) {
  std::vector<std::vector<bool>> taken;
  std::size_t total = 0;
  for (const std::vector<Candidate>* r : rounds) {
    taken.emplace_back(r->size(), true);
    total += r->size();
  }
  if (total <= n) return taken;
  struct Entry {
    double distance;
    std::size_t round, index;
  };
  std::vector<Entry> entries;
  entries.reserve(total);
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    for (std::size_t i = 0; i < rounds[r]->size(); ++i) {
      entries.push_back({ApproachRayDistance((*rounds[r])[i], p_O), r, i});
      taken[r][i] = false;
    }
  }
  std::nth_element(entries.begin(), entries.begin() + static_cast<std::ptrdiff_t>(n), entries.end(),
                   [](const Entry& a, const Entry& b) {
                     return std::tie(a.distance, a.round, a.index) < std::tie(b.distance, b.round, b.index);
                   });
  for (std::size_t k = 0; k < n; ++k) taken[entries[k].round][entries[k].index] = true;
  return taken;
}

namespace {

// Keeps the candidates whose mask entry is true, in their order.
void KeepTaken(std::vector<Candidate>& candidates, const std::vector<bool>& taken) {
  std::size_t k = 0, out = 0;
  for (Candidate& c : candidates) {
    if (taken[k++]) {
      if (&candidates[out] != &c) candidates[out] = std::move(c);
      ++out;
    }
  }
  candidates.resize(out);
}

}  // namespace

Planning::Planning(const superquadric::DecompositionTree& tree, const PlannerConfig& config,
                   const hand::GraspSettings& settings)
    : tree_(tree), config_(config), settings_(settings), centroid_(CloudCentroid(tree)) {
  config.Validate();
  tree.Validate();
  if (tree.leaves != config.decomposition.leaves) {
    throw std::invalid_argument(
        "the decomposition tree has " + std::to_string(tree.leaves) +
        " leaves but PlannerConfig.decomposition.leaves = " + std::to_string(config.decomposition.leaves));
  }
  if (config.mode == Mode::kLevel) {
    specs_.push_back({config.level, tree.PartsAtLevel(config.level)});
  } else {
    for (int level = 1; level <= tree.levels(); ++level) specs_.push_back({level, tree.NodesOfLevel(level)});
  }
  prepared_.resize(specs_.size());
  end_ = specs_.size();
  // Outside greedy every round runs (up to the budget), so they are made first: a round
  // over the cap is refused before anything is simulated, and the budget takes the most
  // promising candidates of them all. Greedy makes a round's only when it comes to it
  // (it may stop before).
  if (config.mode != Mode::kGreedy) {
    std::vector<const std::vector<Candidate>*> rounds;
    for (std::size_t r = 0; r < specs_.size(); ++r) {
      Prepare(r);
      rounds.push_back(&prepared_[r]->candidates);
    }
    if (config.max_simulations > 0) {
      const std::vector<std::vector<bool>> taken = MostPromising(rounds, config.max_simulations, centroid_);
      for (std::size_t r = 0; r < specs_.size(); ++r) {
        const std::size_t before = prepared_[r]->candidates.size();
        KeepTaken(prepared_[r]->candidates, taken[r]);
        if (prepared_[r]->candidates.size() < before) stats_.budget_reached = true;
      }
    }
  }
}

void Planning::Prepare(std::size_t r) {
  Round& round = prepared_[r].emplace();
  round.index = static_cast<int>(r);
  LevelStats& level = round.level;
  level.level = specs_[r].level;
  level.nodes = specs_[r].nodes;
  std::sort(level.nodes.begin(), level.nodes.end());
  for (int node : level.nodes) {
    if (tree_.nodes[static_cast<std::size_t>(node)].fit_status == superquadric::FitStatus::kFlat) ++level.flat_nodes;
  }
  round.candidates = NodeCandidates(tree_, level.nodes, settings_, config_.candidates);
  level.generated = round.candidates.size();
  if (config_.max_candidates > 0 && level.generated > config_.max_candidates) {
    throw CandidateLimitError(CandidateLimitMessage(level, config_));
  }
  if (config_.culler) {
    // Culled candidates leave the round (they keep their ids: the rest stay in id order).
    std::vector<Candidate> kept;
    kept.reserve(round.candidates.size());
    for (Candidate& c : round.candidates) {
      switch (CullCandidate(*config_.culler, c)) {
        case environment::Blocked::kStart:
          ++level.start_blocked;
          break;
        case environment::Blocked::kApproach:
          ++level.approach_blocked;
          break;
        case environment::Blocked::kNone:
          kept.push_back(std::move(c));
          break;
      }
    }
    round.candidates = std::move(kept);
  }
}

std::optional<Round> Planning::NextRound() {
  if (!takes_ahead() && taken_ > next_) {
    math::Abort(__FILE__, __LINE__, "Planning::NextRound in greedy mode before the last round was completed");
  }
  if (done_ || taken_ == end_) return std::nullopt;
  if (!prepared_[taken_]) Prepare(taken_);
  Round round = std::move(*prepared_[taken_]);
  prepared_[taken_].reset();
  if (config_.max_simulations > 0 && config_.mode == Mode::kGreedy) {
    // (Outside greedy the constructor chose the budget's candidates.) Every candidate
    // taken before has been simulated, so this is what the budget leaves.
    const std::size_t left = config_.max_simulations - taken_candidates_;
    if (round.candidates.size() >= left) {
      if (round.candidates.size() > left) {  // the round's most promising, in id order
        stats_.budget_reached = true;
        KeepTaken(round.candidates, MostPromising({&round.candidates}, left, centroid_).front());
      }
      end_ = taken_ + 1;  // the budget ends with this round
    }
  }
  taken_candidates_ += round.candidates.size();
  ++taken_;
  return round;
}

void Planning::CompleteRound(Round round, std::vector<sim::EvalResult> results, double seconds) {
  if (next_ == taken_ || round.index != static_cast<int>(next_)) {
    throw std::invalid_argument("Planning::CompleteRound: round " + std::to_string(round.index + 1) +
                                " is not the earliest round in progress");
  }
  if (results.size() != round.candidates.size()) {
    throw std::invalid_argument("Planning::CompleteRound: " + std::to_string(results.size()) + " results for " +
                                std::to_string(round.candidates.size()) + " candidates");
  }
  LevelStats level = std::move(round.level);
  evaluations_.reserve(evaluations_.size() + results.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    evaluations_.push_back(Evaluation{std::move(round.candidates[i]), std::move(results[i])});
    Tally(evaluations_.back(), config_.threshold, level);
  }
  level.seconds = seconds;
  AddTo(level, stats_);
  const bool last = next_ + 1 == specs_.size();
  const bool stable = level.stable > 0;
  stats_.levels.push_back(std::move(level));
  ++next_;
  // Greedy first: a plan that would have stopped here anyway was not cut by the budget.
  if (!stats_.budget_reached && config_.mode == Mode::kGreedy && stable && !last) {
    stats_.greedy_stopped = true;
    done_ = true;
  } else if (next_ == end_) {  // the last round, or the budget ended with this one
    stats_.budget_reached = stats_.budget_reached || !last;  // later rounds are skipped
    done_ = true;
  }
}

PlanStats SumRounds(std::vector<LevelStats> levels) {
  PlanStats stats;
  for (const LevelStats& level : levels) AddTo(level, stats);
  stats.levels = std::move(levels);
  return stats;
}

PlanResult RankAndCluster(std::vector<Evaluation> evaluations, PlanStats stats, const PlannerConfig& config) {
  PlanResult out;
  out.evaluations = std::move(evaluations);
  out.stats = std::move(stats);
  out.stats.distinct = 0;
  out.stats.distinct_stable = 0;
  out.ranking = Rank(out.evaluations);
  std::vector<GraspPose> poses;
  poses.reserve(out.ranking.size());
  for (std::size_t i : out.ranking) {
    poses.push_back(GraspPose{out.evaluations[i].result.X_OH, out.evaluations[i].result.joint_values});
  }
  const std::vector<std::size_t> leader_of = ClusterDistinct(poses, config.distinct);
  std::vector<std::size_t> cluster_size(poses.size(), 0);
  for (std::size_t leader : leader_of) ++cluster_size[leader];
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (leader_of[k] != k) continue;
    const Evaluation& e = out.evaluations[out.ranking[k]];
    ++out.stats.distinct;
    if (e.epsilon() >= config.threshold) ++out.stats.distinct_stable;
    if (out.grasps.size() >= static_cast<std::size_t>(config.top)) continue;
    Grasp g;
    g.rank = static_cast<int>(out.grasps.size());
    g.id = e.candidate.id;
    g.level = e.candidate.level;
    g.node = e.candidate.id.node;
    g.epsilon = e.epsilon();
    g.stable = g.epsilon >= config.threshold;
    g.cluster_size = cluster_size[k];
    g.candidate = e.candidate;
    g.request = MakeRequest(e.candidate, config);
    g.result = e.result;
    out.grasps.push_back(std::move(g));
  }
  return out;
}

namespace {

// The volume needs the full 6-D hull (qhull): seconds for a grasp with many contacts, so
// only for the reported grasps, on the pool.
void AddVolumes(const sim::SimModel& model, PlanResult& result, internal::WorkerPool& pool) {
  // A volume's 6-D hull costs steeply more with more contacts (on the mug 11 contacts take
  // 0.04 s, 44 take 0.68 s); the threads take the costliest first, so that no long one is
  // left to run alone at the end. Each volume is independent: the order changes no value.
  std::vector<std::size_t> order(result.grasps.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return result.grasps[a].result.contacts.size() > result.grasps[b].result.contacts.size();
  });
  pool.Run(order.size(), [&](std::size_t k) {
    Grasp& g = result.grasps[order[k]];
    g.volume = sim::GraspQuality(model, g.result.contacts, g.request.mu, g.request.quality_method, true).volume;
    g.result.volume = g.volume;
  });
}

}  // namespace

void AddVolumes(const sim::SimModel& model, PlanResult& result, int threads) {
  internal::WorkerPool pool(model, std::clamp(threads, 1, kMaxThreads));
  AddVolumes(model, result, pool);
}

PlannerConfig RoundsConfig(const PlannerConfig& config) {
  PlannerConfig c = config;
  if (config.max_simulations > 0 && config.refine.top > 0) {
    const std::size_t wanted = static_cast<std::size_t>(config.refine.top) * config.refine.per_grasp;
    const auto share =
        static_cast<std::size_t>(std::floor(config.refine.budget_share * static_cast<double>(config.max_simulations)));
    const std::size_t kept = std::min(wanted, share);
    c.max_simulations = std::max<std::size_t>(1, config.max_simulations - std::min(kept, config.max_simulations - 1));
  }
  return c;
}

std::vector<RefineTask> RefineTasks(const PlanResult& ranked, const PlannerConfig& config) {
  const RefineConfig& rc = config.refine;
  std::size_t k = std::min(static_cast<std::size_t>(std::max(rc.top, 0)), ranked.grasps.size());
  std::vector<RefineTask> tasks;
  if (k == 0) return tasks;
  std::size_t budget = k * rc.per_grasp;
  if (config.max_simulations > 0) {
    budget = std::min(budget, config.max_simulations - std::min(config.max_simulations, ranked.stats.simulated));
    // A search of fewer simulations than it has variables cannot try each once: a small
    // budget refines fewer grasps (at least one), each with as many as that.
    k = std::max<std::size_t>(1, std::min(k, budget / kRefineVariables));
  }
  for (std::size_t i = 0; i < k; ++i) {
    const Grasp& g = ranked.grasps[i];
    tasks.push_back({i, g.candidate, g.result, std::min(rc.per_grasp, budget / k + (i < budget % k ? 1 : 0))});
  }
  return tasks;
}

namespace {

// The most grasps RunRefineTask keeps of one search.
std::size_t MostFound(const PlannerConfig& config) {
  return std::min(static_cast<std::size_t>(std::max(config.top, 0)), kMaxRefinementFound);
}

}  // namespace

Refinement RunRefineTask(const sim::SimModel& model, sim::SimData& data, const RefineTask& task,
                         const PlannerConfig& config, const std::function<void(const sim::EvalResult&)>& on_simulation) {
  Refinement r = RefineGrasp(task.candidate, task.start, task.budget, config.refine, model.hand(), [&](const Candidate& c) {
    // Culled as the rounds' candidates are: a start the environment blocks is not
    // simulated (the attempt counts against the budget) and scores as no grasp.
    sim::EvalResult r;
    if (config.culler && CullCandidate(*config.culler, c) != environment::Blocked::kNone) {
      r.status = sim::EvalStatus::kStartInCollision;
      r.start_blocked = true;
      r.X_OH = c.X_OH;
    } else {
      r = EvaluateCandidate(model, data, c, config);
    }
    if (on_simulation) on_simulation(r);
    return r;
  });
  // The distinct ones of the search's grasps, best first (leader clustering): each kept
  // unless within the tolerances of one kept before, or of the start without a higher ε;
  // at most as many as are reported.
  const std::size_t most = MostFound(config);
  const GraspPose start{task.start.X_OH, task.start.joint_values};
  std::vector<GraspPose> poses;
  std::vector<SearchGrasp> kept;
  for (SearchGrasp& g : r.found) {
    if (kept.size() >= most) break;
    const GraspPose pose{g.result.X_OH, g.result.joint_values};
    bool same = g.result.epsilon <= task.start.epsilon && SameGrasp(pose, start, config.distinct);
    for (std::size_t j = 0; j < poses.size() && !same; ++j) same = SameGrasp(pose, poses[j], config.distinct);
    if (same) continue;
    poses.push_back(pose);
    kept.push_back(std::move(g));
  }
  r.found = std::move(kept);
  return r;
}

std::optional<std::string> RefinementProblem(const RefineTask& task, const Refinement& refinement,
                                             const PlannerConfig& config) {
  const std::string id = task.candidate.id.ToString();
  if (refinement.candidate.id != task.candidate.id) {
    return "is of candidate " + refinement.candidate.id.ToString() + ", not the task's " + id;
  }
  if (refinement.simulations > task.budget) {
    return "spent " + std::to_string(refinement.simulations) + " simulations of a budget of " + std::to_string(task.budget);
  }
  const std::size_t most = MostFound(config);
  if (refinement.found.size() > refinement.simulations) {
    return "found " + std::to_string(refinement.found.size()) + " grasps in " + std::to_string(refinement.simulations) +
           " simulations";
  }
  if (refinement.found.size() > most) {
    return "found " + std::to_string(refinement.found.size()) + " grasps, at most " + std::to_string(most) +
           " are kept";
  }
  for (const SearchGrasp& g : refinement.found) {
    if (g.candidate.id != task.candidate.id) {
      return "found a grasp of candidate " + g.candidate.id.ToString() + ", not of the task's " + id;
    }
    if (!g.candidate.refined) return "found a grasp not marked refined";
    if (g.result.status != sim::EvalStatus::kGrasped || !g.result.force_closure) {
      return "found a grasp that is not force closure";
    }
  }
  return std::nullopt;
}

void MergeRefinements(PlanResult& ranked, const std::vector<RefineTask>& tasks, const std::vector<Refinement>& refined,
                      const PlannerConfig& config) {
  if (tasks.size() != refined.size()) {
    throw std::invalid_argument("MergeRefinements: " + std::to_string(refined.size()) + " refinements for " +
                                std::to_string(tasks.size()) + " tasks");
  }
  if (tasks.empty()) return;
  // A search's grasp that came to the same grasp as a reported one or as a search's grasp
  // already taken would make two distinct grasps one when ranked again, and the list
  // could lose one of them: it is not taken. (Only a task's improvement may land on the
  // task's own grasp, which it replaces; see below.)
  std::vector<GraspPose> kept;
  for (const Grasp& g : ranked.grasps) kept.push_back({g.result.X_OH, g.result.joint_values});
  std::vector<Evaluation> evaluations = std::move(ranked.evaluations);
  PlanStats stats = std::move(ranked.stats);
  // Every search's grasps, best first (ties: by task, then as the search ranked them).
  struct Entry {
    double epsilon;
    std::size_t task, k;
  };
  std::vector<Entry> entries;
  constexpr std::size_t kImprovement = std::numeric_limits<std::size_t>::max();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const Refinement& r = refined[i];
    ++stats.refined;
    stats.refinement_simulations += r.simulations;
    for (std::size_t k = 0; k < r.found.size(); ++k) entries.push_back({r.found[k].result.epsilon, i, k});
    // None found but improved (a refinement made without them): the improvement alone.
    if (r.found.empty() && r.improved) entries.push_back({r.result.epsilon, i, kImprovement});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.epsilon > b.epsilon; });
  const std::size_t reported = kept.size();
  for (const Entry& e : entries) {
    const Refinement& r = refined[e.task];
    const Candidate& candidate = e.k == kImprovement ? r.candidate : r.found[e.k].candidate;
    const sim::EvalResult& result = e.k == kImprovement ? r.result : r.found[e.k].result;
    const GraspPose pose{result.X_OH, result.joint_values};
    // Only the task's improvement may take its origin's place: another grasp of the
    // search near the origin would free the origin's cluster, whose members could then
    // take reported grasps in.
    const bool improvement = (e.k == 0 || e.k == kImprovement) && r.improved;
    bool duplicates = false;
    for (std::size_t j = 0; j < kept.size() && !duplicates; ++j) {
      duplicates = (j >= reported || j != tasks[e.task].grasp || !improvement) && SameGrasp(pose, kept[j], config.distinct);
    }
    if (duplicates) continue;
    kept.push_back(pose);
    if (improvement) ++stats.refined_improved;
    stats.best_epsilon = std::max(stats.best_epsilon, result.epsilon);
    evaluations.push_back({candidate, result});
  }
  ranked = RankAndCluster(std::move(evaluations), std::move(stats), config);
}

namespace {

// Refines the best distinct grasps of `out` (RefineTasks, RunRefineTask on the pool,
// MergeRefinements), reporting each simulation.
void Refine(const sim::SimModel& model, const PlannerConfig& config, internal::WorkerPool& pool,
            const ProgressCallback& progress, PlanProgress report, PlanResult& out) {
  const std::vector<RefineTask> tasks = RefineTasks(out, config);
  if (tasks.empty()) return;
  std::size_t budget = 0;
  for (const RefineTask& t : tasks) budget += t.budget;
  std::vector<Refinement> refined(tasks.size());
  std::mutex progress_mutex;
  report.refining = true;
  report.done = 0;
  report.total = budget;
  if (progress) progress(report);
  pool.Run(tasks.size(), [&](sim::SimData& data, std::size_t i) {
    refined[i] = RunRefineTask(model, data, tasks[i], config, [&](const sim::EvalResult& r) {
      if (!progress) return;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++report.done;
      if (r.status == sim::EvalStatus::kGrasped && r.force_closure) report.best_epsilon = std::max(report.best_epsilon, r.epsilon);
      progress(report);
    });
  });
  MergeRefinements(out, tasks, refined, config);
}

}  // namespace

PlanResult Plan(const sim::SimModel& model, const superquadric::DecompositionTree& tree,
                const PlannerConfig& config, const ProgressCallback& progress) {
  const auto t_start = Clock::now();
  const PlannerConfig rounds_config = RoundsConfig(config);
  Planning planning(tree, rounds_config, model.hand().settings());
  const int threads = config.threads > 0
                          ? config.threads
                          : std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxThreads);
  internal::WorkerPool pool(model, threads);

  std::mutex progress_mutex;
  PlanProgress report;
  report.rounds = planning.planned_rounds();
  while (std::optional<Round> round = planning.NextRound()) {
    const auto t_round = Clock::now();
    const std::size_t count = round->candidates.size();
    report.level = round->level.level;
    report.round = round->index + 1;
    report.done = 0;
    report.total = count;
    if (progress) progress(report);

    std::vector<sim::EvalResult> results(count);
    pool.Run(count, [&](sim::SimData& data, std::size_t i) {
      results[i] = EvaluateCandidate(model, data, round->candidates[i], config);
      if (!progress) return;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++report.done;
      ++report.simulated;
      if (results[i].status == sim::EvalStatus::kGrasped && results[i].force_closure) {
        report.best_epsilon = std::max(report.best_epsilon, results[i].epsilon);
      }
      progress(report);
    });
    planning.CompleteRound(std::move(*round), std::move(results), Seconds(t_round, Clock::now()));
  }

  PlanStats stats = planning.stats();
  stats.threads = threads;
  PlanResult out = RankAndCluster(planning.TakeEvaluations(), std::move(stats), config);
  if (config.refine.top > 0) Refine(model, config, pool, progress, report, out);
  if (config.compute_volume) AddVolumes(model, out, pool);
  out.stats.seconds = Seconds(t_start, Clock::now());
  return out;
}

}  // namespace dtgrasp::planner
