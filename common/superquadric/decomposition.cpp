#include "superquadric/decomposition.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>

#include "geometry/sampling.h"

namespace dtgrasp::superquadric {

namespace {

using Indices = std::vector<std::uint32_t>;

[[noreturn]] void ThrowConfig(const std::string& field, double value, const std::string& range) {
  std::ostringstream msg;
  msg << "DecompositionConfig." << field << " = " << value << " is out of range " << range;
  throw std::invalid_argument(msg.str());
}

[[noreturn]] void ThrowTree(const std::string& what) {
  throw std::invalid_argument("decomposition tree: " + what);
}

// ---- fits of parts -------------------------------------------------------------------------

struct PartFit {
  Superquadric superquadric;
  double rms = 0.0;    // m, over all of the part's points
  double error = 0.0;  // rms / object diagonal
  FitStatus status = FitStatus::kConverged;
};

class Fitter {
 public:
  Fitter(std::span<const Eigen::Vector3d> points, const DecompositionConfig& config, double object_diagonal)
      : points_(points), config_(config), diagonal_(object_diagonal) {}

  PartFit Fit(const Indices& idx) {
    ++fits_;
    // An evenly strided subset of at most max_fit_points (idx is ascending, so the subset
    // is spread over the whole part when the sampling was random).
    const std::size_t m = std::min(idx.size(), config_.max_fit_points);
    scratch_.resize(m);
    for (std::size_t i = 0; i < m; ++i) scratch_[i] = points_[idx[i * idx.size() / m]];
    PartFit out;
    try {
      const FitResult fit = FitSuperquadric(scratch_, config_.fit);
      iterations_ += static_cast<std::size_t>(fit.total_iterations);
      fit_points_ += m;
      out.superquadric = fit.superquadric;
      out.status = fit.status;
    } catch (const std::invalid_argument&) {
      // A flat (coplanar) part cannot be fitted: a thin box over its extent stands in.
      out.superquadric = FlatBox(scratch_);
    }
    double sum = 0.0;
    for (std::uint32_t i : idx) {
      const double r = out.superquadric.SignedRadialDistance(points_[i]);
      sum += r * r;
    }
    out.rms = std::sqrt(sum / static_cast<double>(idx.size()));
    out.error = out.rms / diagonal_;
    return out;
  }

  std::size_t fits() const { return fits_; }
  std::size_t iterations() const { return iterations_; }
  std::size_t fit_points() const { return fit_points_; }

 private:
  Superquadric FlatBox(const std::vector<Eigen::Vector3d>& pts) const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : pts) cov += (p - c) * (p - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
    // Columns by decreasing variance: z_S across the plane; right-handed.
    Eigen::Matrix3d R = eigen.eigenvectors().rowwise().reverse();
    R.col(2) = R.col(0).cross(R.col(1));
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& p : pts) box.extend(R.transpose() * (p - c));
    Superquadric sq;
    sq.a = (0.5 * box.sizes()).cwiseMax(1e-4 * diagonal_);
    sq.e1 = sq.e2 = kMinExponent;
    sq.X_OS.linear() = R;
    sq.X_OS.translation() = c + R * box.center();
    return sq;
  }

  std::span<const Eigen::Vector3d> points_;
  const DecompositionConfig& config_;
  double diagonal_;
  std::vector<Eigen::Vector3d> scratch_;
  std::size_t fits_ = 0;
  std::size_t iterations_ = 0;
  std::size_t fit_points_ = 0;
};

// ---- split -----------------------------------------------------------------------------------

// Halves of a part cut by the plane through its centroid orthogonal to its principal axis
// (points on the plane go to the second half).
std::pair<Indices, Indices> SplitByPrincipalPlane(std::span<const Eigen::Vector3d> points, const Indices& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::uint32_t i : idx) c += points[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t i : idx) cov += (points[i] - c) * (points[i] - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
  const Eigen::Vector3d axis = eigen.eigenvectors().col(2);
  std::pair<Indices, Indices> halves;
  for (std::uint32_t i : idx) ((points[i] - c).dot(axis) < 0.0 ? halves.first : halves.second).push_back(i);
  return halves;
}

struct Part {
  Indices idx;  // ascending
  PartFit fit;
  bool alive = true;
};

bool CanSplit(std::span<const Eigen::Vector3d> points, const Indices& idx, std::size_t min_points,
              std::pair<Indices, Indices>* halves) {
  if (idx.size() < 2 * min_points) return false;
  *halves = SplitByPrincipalPlane(points, idx);
  return halves->first.size() >= min_points && halves->second.size() >= min_points;
}

void SplitRecursively(std::span<const Eigen::Vector3d> points, Indices idx, PartFit fit, const DecompositionConfig& config,
                      Fitter& fitter, std::vector<Part>& out) {
  std::pair<Indices, Indices> halves;
  if (fit.error > config.split_threshold && CanSplit(points, idx, config.min_part_points, &halves)) {
    PartFit first = fitter.Fit(halves.first);
    PartFit second = fitter.Fit(halves.second);
    SplitRecursively(points, std::move(halves.first), std::move(first), config, fitter, out);
    SplitRecursively(points, std::move(halves.second), std::move(second), config, fitter, out);
    return;
  }
  out.push_back(Part{std::move(idx), std::move(fit), true});
}

// ---- distances between parts ----------------------------------------------------------------

class PartCloud {
 public:
  PartCloud(std::span<const Eigen::Vector3d> points, const Indices& idx) : idx_(idx), points_(points) {
    tree_ = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  std::size_t kdtree_get_point_count() const { return idx_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points_[idx_[i]][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }

  double SquaredDistanceTo(const Eigen::Vector3d& p) const {
    std::uint32_t i;
    double d2;
    tree_->knnSearch(p.data(), 1, &i, &d2);
    return d2;
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PartCloud>, PartCloud, 3,
                                                   std::uint32_t>;
  const Indices& idx_;
  std::span<const Eigen::Vector3d> points_;
  std::unique_ptr<Tree> tree_;
};

// Minimum point-to-point distance between every pair of parts (M x M, 0 on the diagonal).
std::vector<std::vector<double>> PartDistances(std::span<const Eigen::Vector3d> points, const std::vector<Part>& parts) {
  const std::size_t m = parts.size();
  std::vector<std::unique_ptr<PartCloud>> clouds;
  for (const Part& p : parts) clouds.push_back(std::make_unique<PartCloud>(points, p.idx));
  std::vector<std::vector<double>> d(m, std::vector<double>(m, 0.0));
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = a + 1; b < m; ++b) {
      // Query the smaller part against the larger one's tree.
      const bool a_small = parts[a].idx.size() <= parts[b].idx.size();
      const Indices& small = a_small ? parts[a].idx : parts[b].idx;
      const PartCloud& large = a_small ? *clouds[b] : *clouds[a];
      double best = std::numeric_limits<double>::infinity();
      for (std::uint32_t i : small) best = std::min(best, large.SquaredDistanceTo(points[i]));
      d[a][b] = d[b][a] = std::sqrt(best);
    }
  }
  return d;
}

double MergeScore(const PartFit& u, const Part& p, const Part& q) {
  static const int mode = std::getenv("SQ_MERGE") ? std::atoi(std::getenv("SQ_MERGE")) : 0;
  const double n = static_cast<double>(p.idx.size() + q.idx.size());
  if (mode == 0) return u.error;
  if (mode == 1) return u.error * u.error * n;
  return u.error * u.error * n - p.fit.error * p.fit.error * static_cast<double>(p.idx.size()) - q.fit.error * q.fit.error * static_cast<double>(q.idx.size());
}

Indices Union(const Indices& a, const Indices& b) {
  Indices u(a.size() + b.size());
  std::merge(a.begin(), a.end(), b.begin(), b.end(), u.begin());
  return u;
}

}  // namespace

void DecompositionConfig::Validate() const {
  if (!(leaves >= 1 && leaves <= 64)) ThrowConfig("leaves", leaves, "[1, 64]");
  if (!(neighbours >= 1 && neighbours <= 64)) ThrowConfig("neighbours", neighbours, "[1, 64]");
  if (!(split_threshold > 0.0 && split_threshold < 1.0)) ThrowConfig("split_threshold", split_threshold, "(0, 1)");
  if (min_part_points < 11) ThrowConfig("min_part_points", static_cast<double>(min_part_points), ">= 11");
  if (max_fit_points < 11) ThrowConfig("max_fit_points", static_cast<double>(max_fit_points), ">= 11");
  if (!(sample_points >= 100 && sample_points <= 1'000'000)) {
    ThrowConfig("sample_points", static_cast<double>(sample_points), "[100, 1000000]");
  }
  fit.Validate();
}

std::vector<int> DecompositionTree::NodesOfLevel(int level) const {
  if (level < 1 || level > leaves) {
    throw std::out_of_range("decomposition level " + std::to_string(level) + " is outside [1, " +
                            std::to_string(leaves) + "]");
  }
  if (level == 1) return {0};
  return {2 * level - 3, 2 * level - 2};
}

std::vector<int> DecompositionTree::PartsAtLevel(int level) const {
  NodesOfLevel(level);  // range check
  std::vector<int> parts;
  for (const DecompositionNode& node : nodes) {
    if (node.level > level) continue;
    if (node.IsLeaf() || nodes[static_cast<std::size_t>(node.children[0])].level > level) parts.push_back(node.id);
  }
  return parts;
}

void DecompositionTree::Validate() const {
  if (leaves < 1) ThrowTree("leaves = " + std::to_string(leaves) + " (expected >= 1)");
  const std::size_t expected = 2 * static_cast<std::size_t>(leaves) - 1;
  if (nodes.size() != expected) {
    ThrowTree(std::to_string(nodes.size()) + " nodes for " + std::to_string(leaves) + " leaves (expected " +
              std::to_string(expected) + ")");
  }
  const auto node_name = [](std::size_t i) { return "node " + std::to_string(i); };
  const int count = static_cast<int>(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const DecompositionNode& n = nodes[i];
    if (n.id != static_cast<int>(i)) ThrowTree(node_name(i) + " has id " + std::to_string(n.id));
    const int want_level = i == 0 ? 1 : static_cast<int>((i + 3) / 2);
    if (n.level != want_level) {
      ThrowTree(node_name(i) + " has level " + std::to_string(n.level) + " (expected " + std::to_string(want_level) + ")");
    }
    if ((i == 0) != (n.parent < 0)) ThrowTree(node_name(i) + " has parent " + std::to_string(n.parent));
    if (n.parent >= count) ThrowTree(node_name(i) + " has parent " + std::to_string(n.parent) + " out of range");
    if (n.parent >= 0) {
      const DecompositionNode& p = nodes[static_cast<std::size_t>(n.parent)];
      if (p.children[0] != n.id && p.children[1] != n.id) ThrowTree(node_name(i) + " is not a child of its parent");
    }
    if ((n.children[0] < 0) != (n.children[1] < 0)) ThrowTree(node_name(i) + " has exactly one child");
    if (n.point_indices.empty()) ThrowTree(node_name(i) + " has no points");
    if (!std::is_sorted(n.point_indices.begin(), n.point_indices.end()) ||
        std::adjacent_find(n.point_indices.begin(), n.point_indices.end()) != n.point_indices.end()) {
      ThrowTree(node_name(i) + " point indices are not strictly ascending");
    }
    if (n.point_indices.back() >= points.size()) ThrowTree(node_name(i) + " has a point index out of range");
    if (!std::isfinite(n.fit_error) || !std::isfinite(n.rms_distance)) ThrowTree(node_name(i) + " has a non-finite fit error");
    try {
      n.superquadric.Validate();
    } catch (const std::invalid_argument& e) {
      ThrowTree(node_name(i) + ": " + e.what());
    }
    if (!n.IsLeaf()) {
      for (int c : n.children) {
        if (c <= n.id || c >= count) ThrowTree(node_name(i) + " has child " + std::to_string(c) + " out of order");
        if (nodes[static_cast<std::size_t>(c)].parent != n.id) ThrowTree(node_name(i) + " child " + std::to_string(c) + " names another parent");
      }
      const Indices u = Union(nodes[static_cast<std::size_t>(n.children[0])].point_indices,
                              nodes[static_cast<std::size_t>(n.children[1])].point_indices);
      if (u != n.point_indices) ThrowTree(node_name(i) + ": its children's points do not partition its own");
    }
  }
  if (root().point_indices.size() != points.size()) ThrowTree("the root does not hold every point");
  // Level L (>= 2) undoes one merge: its two nodes are the children of one node of a lower level.
  for (int level = 2; level <= leaves; ++level) {
    const DecompositionNode& a = nodes[static_cast<std::size_t>(2 * level - 3)];
    const DecompositionNode& b = nodes[static_cast<std::size_t>(2 * level - 2)];
    if (a.parent != b.parent) ThrowTree("the nodes of level " + std::to_string(level) + " are not siblings");
  }
  const int leaf_count = static_cast<int>(std::count_if(nodes.begin(), nodes.end(), [](const auto& n) { return n.IsLeaf(); }));
  if (leaf_count != leaves) ThrowTree(std::to_string(leaf_count) + " leaves (expected " + std::to_string(leaves) + ")");
}

DecompositionTree Decompose(std::span<const Eigen::Vector3d> points_O, const DecompositionConfig& config) {
  config.Validate();
  const std::size_t n_points = points_O.size();
  const std::size_t n_leaves = static_cast<std::size_t>(config.leaves);
  if (n_points < n_leaves * config.min_part_points || n_points < 11) {
    throw std::invalid_argument("decomposition into " + std::to_string(n_leaves) + " leaves of at least " +
                                std::to_string(config.min_part_points) + " points needs at least " +
                                std::to_string(std::max<std::size_t>(11, n_leaves * config.min_part_points)) +
                                " points, got " + std::to_string(n_points));
  }
  if (n_points > std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("decomposition: too many points");
  try {
    internal::FitProblem check(points_O);  // non-finite, coincident, collinear, coplanar
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("decomposition: ") + e.what());
  }
  DecompositionTree tree;
  tree.points.assign(points_O.begin(), points_O.end());
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : tree.points) box.extend(p);
  tree.object_diagonal = box.diagonal().norm();
  tree.leaves = config.leaves;
  const std::span<const Eigen::Vector3d> points(tree.points);
  Fitter fitter(points, config, tree.object_diagonal);

  // Split phase.
  std::vector<Part> parts;
  {
    Indices all(n_points);
    for (std::size_t i = 0; i < n_points; ++i) all[i] = static_cast<std::uint32_t>(i);
    PartFit fit = fitter.Fit(all);
    SplitRecursively(points, std::move(all), std::move(fit), config, fitter, parts);
  }
  tree.stats.split_parts = parts.size();
  if (std::getenv("SQ_DEBUG")) {  // DEBUG-REMOVE
    for (std::size_t i = 0; i < parts.size(); ++i) {
      std::size_t h = 0; Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (auto j : parts[i].idx) { h += std::hypot(points[j].x(), points[j].y()) > 0.0405; c += points[j]; }
      c /= parts[i].idx.size();
      std::fprintf(stderr, "part %zu n %zu handle %zu err %.4f c (%.0f %.0f %.0f)\n", i, parts[i].idx.size(), h, parts[i].fit.error, 1e3*c.x(), 1e3*c.y(), 1e3*c.z());
    }
  }
  // Fewer parts than leaves: split the part with the largest squared error sum further.
  while (parts.size() < n_leaves) {
    int worst = -1;
    double worst_sse = -1.0;
    std::pair<Indices, Indices> halves, worst_halves;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const double sse = parts[i].fit.rms * parts[i].fit.rms * static_cast<double>(parts[i].idx.size());
      if (sse > worst_sse && CanSplit(points, parts[i].idx, config.min_part_points, &halves)) {
        worst = static_cast<int>(i);
        worst_sse = sse;
        worst_halves = std::move(halves);
      }
    }
    if (worst < 0) {
      throw std::invalid_argument("decomposition: cannot split " + std::to_string(n_points) + " points into " +
                                  std::to_string(n_leaves) + " parts of at least " +
                                  std::to_string(config.min_part_points) + " points");
    }
    Part first{std::move(worst_halves.first), {}, true}, second{std::move(worst_halves.second), {}, true};
    first.fit = fitter.Fit(first.idx);
    second.fit = fitter.Fit(second.idx);
    parts[static_cast<std::size_t>(worst)] = std::move(first);
    parts.insert(parts.begin() + worst + 1, std::move(second));
    ++tree.stats.extra_splits;
  }

  // Merge phase: greedy, best-fitting union of neighbouring parts first.
  std::vector<std::vector<double>> distance = PartDistances(points, parts);
  struct Merge {
    int merged, a, b;
  };
  std::vector<Merge> merges;
  std::map<std::pair<int, int>, PartFit> pair_fits;
  const std::size_t k = static_cast<std::size_t>(config.neighbours);
  for (;;) {
    std::vector<int> alive;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (parts[i].alive) alive.push_back(static_cast<int>(i));
    }
    if (alive.size() == 1) break;
    std::set<std::pair<int, int>> candidates;
    for (int p : alive) {
      std::vector<std::pair<double, int>> near;
      for (int q : alive) {
        if (q != p) near.emplace_back(distance[static_cast<std::size_t>(p)][static_cast<std::size_t>(q)], q);
      }
      std::sort(near.begin(), near.end());
      for (std::size_t j = 0; j < std::min(k, near.size()); ++j) {
        candidates.insert({std::min(p, near[j].second), std::max(p, near[j].second)});
      }
    }
    std::pair<int, int> best{-1, -1};
    double best_error = std::numeric_limits<double>::infinity();
    for (const auto& pair : candidates) {
      auto it = pair_fits.find(pair);
      if (it == pair_fits.end()) {
        const Indices u = Union(parts[static_cast<std::size_t>(pair.first)].idx, parts[static_cast<std::size_t>(pair.second)].idx);
        it = pair_fits.emplace(pair, fitter.Fit(u)).first;
      }
      const double score = MergeScore(it->second, parts[static_cast<std::size_t>(pair.first)], parts[static_cast<std::size_t>(pair.second)]);
      if (score < best_error || best.first < 0) {  // ties: the first (lowest ids) pair
        best_error = score;
        best = pair;
      }
    }
    const auto [a, b] = best;
    Part merged{Union(parts[static_cast<std::size_t>(a)].idx, parts[static_cast<std::size_t>(b)].idx), pair_fits.at(best), true};
    parts[static_cast<std::size_t>(a)].alive = parts[static_cast<std::size_t>(b)].alive = false;
    const int id = static_cast<int>(parts.size());
    parts.push_back(std::move(merged));
    for (auto& row : distance) row.push_back(std::numeric_limits<double>::infinity());
    distance.emplace_back(parts.size(), std::numeric_limits<double>::infinity());
    for (int q = 0; q < id; ++q) {
      const double d = std::min(distance[static_cast<std::size_t>(a)][static_cast<std::size_t>(q)],
                                distance[static_cast<std::size_t>(b)][static_cast<std::size_t>(q)]);
      distance[static_cast<std::size_t>(id)][static_cast<std::size_t>(q)] = distance[static_cast<std::size_t>(q)][static_cast<std::size_t>(id)] = d;
    }
    distance[static_cast<std::size_t>(id)][static_cast<std::size_t>(id)] = 0.0;
    for (auto it = pair_fits.begin(); it != pair_fits.end();) {
      it = (it->first.first == a || it->first.first == b || it->first.second == a || it->first.second == b) ? pair_fits.erase(it)
                                                                                                              : std::next(it);
    }
    merges.push_back({id, a, b});
  }

  // The tree: the last n - 1 merges, undone from the top.
  const int root_part = merges.empty() ? 0 : merges.back().merged;
  std::vector<int> node_of(parts.size(), -1);
  std::vector<int> part_of_node(2 * n_leaves - 1, -1);
  tree.nodes.resize(2 * n_leaves - 1);
  node_of[static_cast<std::size_t>(root_part)] = 0;
  part_of_node[0] = root_part;
  tree.nodes[0].level = 1;
  for (std::size_t undo = 1; undo < n_leaves; ++undo) {
    const Merge& m = merges[merges.size() - undo];
    int first = m.a, second = m.b;
    const std::size_t size_a = parts[static_cast<std::size_t>(m.a)].idx.size(), size_b = parts[static_cast<std::size_t>(m.b)].idx.size();
    if (size_b > size_a) std::swap(first, second);
    const int parent = node_of[static_cast<std::size_t>(m.merged)];
    const int ids[2] = {static_cast<int>(2 * undo - 1), static_cast<int>(2 * undo)};
    node_of[static_cast<std::size_t>(first)] = ids[0];
    node_of[static_cast<std::size_t>(second)] = ids[1];
    part_of_node[static_cast<std::size_t>(ids[0])] = first;
    part_of_node[static_cast<std::size_t>(ids[1])] = second;
    tree.nodes[static_cast<std::size_t>(parent)].children = {ids[0], ids[1]};
    for (int id : ids) {
      tree.nodes[static_cast<std::size_t>(id)].parent = parent;
      tree.nodes[static_cast<std::size_t>(id)].level = static_cast<int>(undo) + 1;
    }
  }
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    DecompositionNode& node = tree.nodes[i];
    Part& part = parts[static_cast<std::size_t>(part_of_node[i])];
    node.id = static_cast<int>(i);
    node.superquadric = part.fit.superquadric;
    node.fit_error = part.fit.error;
    node.rms_distance = part.fit.rms;
    node.fit_status = part.fit.status;
    node.point_indices = std::move(part.idx);
  }
  tree.stats.fits = fitter.fits();
  tree.stats.fit_iterations = fitter.iterations();
  tree.stats.fit_points = fitter.fit_points();
  return tree;
}

DecompositionTree DecomposeMesh(const geometry::TriangleMesh& mesh, const DecompositionConfig& config) {
  config.Validate();
  mesh.Validate("decomposition input mesh");
  const std::vector<geometry::SurfacePoint> samples = geometry::SampleAreaWeighted(mesh, config.sample_points, config.seed);
  std::vector<Eigen::Vector3d> points;
  points.reserve(samples.size());
  for (const geometry::SurfacePoint& s : samples) points.push_back(s.p_O);
  return Decompose(points, config);
}

}  // namespace dtgrasp::superquadric
