#include "superquadric/decomposition.h"

#include <algorithm>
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
#include "math/ranges.h"
#include "superquadric/radial_distance.h"
#include "math/errors.h"

namespace dtgrasp::superquadric {

namespace {

using Indices = std::vector<std::uint32_t>;

constexpr std::string_view kConfig = "DecompositionConfig";  // the struct Validate() names in its errors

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

// Sum of squared radial distances of a part's points to its superquadric, in units of
// the object's diagonal squared: the merge score of a union.
double SquaredError(const PartFit& fit, std::size_t points) {
  return fit.error * fit.error * static_cast<double>(points);
}

class Fitter {
 public:
  Fitter(std::span<const Eigen::Vector3d> points, const FitConfig& config, std::size_t max_points, double object_diagonal)
      : points_(points), config_(config), max_points_(max_points), diagonal_(object_diagonal) {}

  PartFit Fit(const Indices& idx) {
    ++fits_;
    // An evenly strided subset of at most max_fit_points (idx is ascending, so the subset
    // is spread over the whole part when the sampling was random).
    const std::size_t m = std::min(idx.size(), max_points_);
    scratch_.resize(m);
    for (std::size_t i = 0; i < m; ++i) scratch_[i] = points_[idx[i * idx.size() / m]];
    PartFit out;
    try {
      const FitResult fit = FitSuperquadric(scratch_, config_);
      iterations_ += static_cast<std::size_t>(fit.total_iterations);
      fit_points_ += m;
      out.superquadric = fit.superquadric;
      out.status = fit.status;
    } catch (const std::invalid_argument&) {
      // A flat (coplanar) part cannot be fitted: a thin box over its extent stands in.
      out.superquadric = FlatBox(scratch_);
      out.status = FitStatus::kFlat;
    }
    const Eigen::Isometry3d X_SO = out.superquadric.X_OS.inverse(Eigen::Isometry);
    const Eigen::Vector3d& a = out.superquadric.a;
    const Eigen::Vector3d log_a = a.array().log().matrix();
    double sum = 0.0;
    for (std::uint32_t i : idx) {
      const double r = internal::EvaluateRadial(X_SO * points_[i], a, log_a, out.superquadric.e1, out.superquadric.e2).r;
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
  const FitConfig& config_;
  std::size_t max_points_;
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

double SquaredError(const Part& part) { return SquaredError(part.fit, part.idx.size()); }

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


Indices Union(const Indices& a, const Indices& b) {
  Indices u(a.size() + b.size());
  std::merge(a.begin(), a.end(), b.begin(), b.end(), u.begin());
  return u;
}

}  // namespace

void DecompositionConfig::Validate() const {
  if (!math::kLeavesRange.Contains(leaves)) math::ThrowOutOfRange(kConfig, "leaves", leaves, math::kLeavesRange.ToString());
  if (!(neighbours >= 1 && neighbours <= 64)) math::ThrowOutOfRange(kConfig, "neighbours", neighbours, "[1, 64]");
  if (!(split_threshold > 0.0 && split_threshold < 1.0)) math::ThrowOutOfRange(kConfig, "split_threshold", split_threshold, "(0, 1)");
  if (min_part_points < 11) math::ThrowOutOfRange(kConfig, "min_part_points", static_cast<double>(min_part_points), ">= 11");
  if (max_fit_points < 11) math::ThrowOutOfRange(kConfig, "max_fit_points", static_cast<double>(max_fit_points), ">= 11");
  if (!math::kSamplePointsRange.Contains(static_cast<double>(sample_points))) {
    math::ThrowOutOfRange(kConfig, "sample_points", static_cast<double>(sample_points),
                          math::kSamplePointsRange.ToString());
  }
  if (max_node_fit_points < 11) math::ThrowOutOfRange(kConfig, "max_node_fit_points", static_cast<double>(max_node_fit_points), ">= 11");
  fit.Validate();
  node_fit.Validate();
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
  const std::size_t needed = std::max<std::size_t>(11, n_leaves * config.min_part_points);
  if (n_points < needed) {
    throw std::invalid_argument("decomposition into " + std::to_string(n_leaves) + " leaves of at least " +
                                std::to_string(config.min_part_points) + " points needs at least " +
                                std::to_string(needed) + " points, got " + std::to_string(n_points));
  }
  if (n_points > std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("decomposition: too many points");
  try {
    const internal::FitProblem check(points_O);  // non-finite, coincident, collinear, coplanar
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
  Fitter fitter(points, config.fit, config.max_fit_points, tree.object_diagonal);

  // Split phase.
  std::vector<Part> parts;
  {
    Indices all(n_points);
    for (std::size_t i = 0; i < n_points; ++i) all[i] = static_cast<std::uint32_t>(i);
    PartFit fit = fitter.Fit(all);
    SplitRecursively(points, std::move(all), std::move(fit), config, fitter, parts);
  }
  tree.stats.split_parts = parts.size();
  // Fewer parts than leaves: split the part with the largest squared error further.
  while (parts.size() < n_leaves) {
    std::size_t worst = parts.size();
    std::pair<Indices, Indices> halves, worst_halves;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if ((worst == parts.size() || SquaredError(parts[i]) > SquaredError(parts[worst])) &&
          CanSplit(points, parts[i].idx, config.min_part_points, &halves)) {
        worst = i;
        worst_halves = std::move(halves);
      }
    }
    if (worst == parts.size()) {
      throw std::invalid_argument("decomposition: cannot split " + std::to_string(n_points) + " points into " +
                                  std::to_string(n_leaves) + " parts of at least " +
                                  std::to_string(config.min_part_points) + " points");
    }
    Part first{std::move(worst_halves.first), {}, true}, second{std::move(worst_halves.second), {}, true};
    first.fit = fitter.Fit(first.idx);
    second.fit = fitter.Fit(second.idx);
    parts[worst] = std::move(first);
    parts.insert(parts.begin() + static_cast<std::ptrdiff_t>(worst) + 1, std::move(second));
    ++tree.stats.extra_splits;
  }

  // Merge phase: repeatedly merge the neighbouring pair whose union fits best (smallest
  // squared error). Each part's neighbours are its k nearest parts by point-set distance;
  // the distance of a union to any part is the smaller of its halves' distances.
  std::vector<std::vector<double>> distance = PartDistances(points, parts);
  struct Merge {
    std::size_t merged, a, b;
  };
  std::vector<Merge> merges;
  std::map<std::pair<std::size_t, std::size_t>, PartFit> union_fits;  // cache, by part ids
  const std::size_t k = static_cast<std::size_t>(config.neighbours);
  std::size_t alive = parts.size();
  while (alive > 1) {
    // Candidate pairs: each part with its k nearest.
    std::set<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (!parts[p].alive) continue;
      std::vector<std::pair<double, std::size_t>> near;
      for (std::size_t q = 0; q < parts.size(); ++q) {
        if (q != p && parts[q].alive) near.emplace_back(distance[p][q], q);
      }
      const std::size_t take = std::min(k, near.size());
      std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(take), near.end());
      for (std::size_t j = 0; j < take; ++j) pairs.insert({std::min(p, near[j].second), std::max(p, near[j].second)});
    }
    // Every candidate pair's union is fitted (once: fits are cached until a part of the
    // pair is merged away). No pruning by the parts' own errors: "a union fits no worse
    // than its parts" holds for global optima, not for these short, screened LM fits, so
    // such a bound could skip the best pair.
    std::pair<std::size_t, std::size_t> best = *pairs.begin();
    double best_score = std::numeric_limits<double>::infinity();
    for (const auto& pq : pairs) {
      auto it = union_fits.find(pq);
      if (it == union_fits.end()) it = union_fits.emplace(pq, fitter.Fit(Union(parts[pq.first].idx, parts[pq.second].idx))).first;
      const double score = SquaredError(it->second, parts[pq.first].idx.size() + parts[pq.second].idx.size());
      if (score < best_score) {  // pairs ascend, so a tie keeps the smaller pair
        best_score = score;
        best = pq;
      }
    }
    const auto [a, b] = best;
    const std::size_t id = parts.size();
    parts.push_back(Part{Union(parts[a].idx, parts[b].idx), union_fits.at(best), true});
    parts[a].alive = parts[b].alive = false;
    --alive;
    for (auto& row : distance) row.push_back(0.0);
    distance.emplace_back(parts.size(), 0.0);
    for (std::size_t q = 0; q < id; ++q) distance[id][q] = distance[q][id] = std::min(distance[a][q], distance[b][q]);
    std::erase_if(union_fits, [&](const auto& entry) {
      const auto& [x, y] = entry.first;
      return x == a || x == b || y == a || y == b;
    });
    merges.push_back({id, a, b});
  }

  // The tree: the last n - 1 merges, undone from the top. The root is node 0; undoing
  // merge k (k = 1 .. n-1, from the last) gives nodes 2k - 1 and 2k (larger part first).
  const std::size_t n_nodes = 2 * n_leaves - 1;
  std::vector<std::size_t> part_of_node(n_nodes);
  std::vector<int> node_of(parts.size(), -1);
  part_of_node[0] = merges.empty() ? 0 : merges.back().merged;
  node_of[part_of_node[0]] = 0;
  tree.nodes.resize(n_nodes);
  for (std::size_t undo = 1; undo < n_leaves; ++undo) {
    const Merge& m = merges[merges.size() - undo];
    const bool a_first = parts[m.a].idx.size() >= parts[m.b].idx.size();
    const std::size_t children[2] = {a_first ? m.a : m.b, a_first ? m.b : m.a};
    const int parent = node_of[m.merged];
    for (int c = 0; c < 2; ++c) {
      const int id = static_cast<int>(2 * undo - 1) + c;
      part_of_node[static_cast<std::size_t>(id)] = children[c];
      node_of[children[c]] = id;
      tree.nodes[static_cast<std::size_t>(parent)].children[static_cast<std::size_t>(c)] = id;
      tree.nodes[static_cast<std::size_t>(id)].parent = parent;
      tree.nodes[static_cast<std::size_t>(id)].level = static_cast<int>(undo) + 1;
    }
  }
  // Each node's superquadric: refitted to (up to max_node_fit_points of) its points with
  // node_fit, error measured on all of them.
  Fitter node_fitter(points, config.node_fit, config.max_node_fit_points, tree.object_diagonal);
  for (std::size_t i = 0; i < n_nodes; ++i) {
    DecompositionNode& node = tree.nodes[i];
    Part& part = parts[part_of_node[i]];
    const PartFit fit = node_fitter.Fit(part.idx);
    node.id = static_cast<int>(i);
    node.superquadric = fit.superquadric;
    node.fit_error = fit.error;
    node.rms_distance = fit.rms;
    node.fit_status = fit.status;
    node.point_indices = std::move(part.idx);
  }
  tree.stats.fits = fitter.fits() + node_fitter.fits();
  tree.stats.fit_iterations = fitter.iterations() + node_fitter.iterations();
  tree.stats.fit_points = fitter.fit_points() + node_fitter.fit_points();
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
