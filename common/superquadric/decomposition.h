#pragma once
// Split–merge decomposition of a point cloud into a binary tree of superquadrics
// (Chevalier, Jaillet & Baskurt 2003 as used by Goldfeder et al. 2007; docs/method.md §4).
//
// Split: fit one superquadric; while a part's relative fit error is above a threshold,
// cut it by the plane through its centroid orthogonal to its principal axis. Merge:
// each part considers its k nearest parts (by the distance between their point sets);
// repeatedly merge the neighbouring pair whose union fits best: the smallest sum of
// squared radial distances of the union's points to the union's superquadric (so small
// fragments are absorbed before large parts combine). The merge is stopped at exactly n
// parts (the split goes on, largest squared error first, if it produced fewer): those
// are the leaves. Merging continues pairwise to a single root: 2n - 1 nodes. Each
// node's superquadric is finally refitted to its points with the full-accuracy fit.
//
// Node ids and levels: the root is node 0, level 1. Undoing the merges from the last
// one back, the k-th undone merge (k = 1 .. n-1) replaces one node by its two children,
// nodes 2k - 1 and 2k, which are "the nodes of level k + 1". So the nodes of level L
// are 2L - 3 and 2L - 2, and the decomposition at level L (L superquadrics) is the
// nodes of levels <= L that are not yet split at L (PartsAtLevel).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "geometry/triangle_mesh.h"
#include "superquadric/fit.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::superquadric {

/// Parameters of the decomposition; units in the comments, defaults for a 5–30 cm object
/// and the Barrett hand (n = 6). Lengths are relative to the object's size, so the same
/// config serves any scale.
struct DecompositionConfig {
  /// n: leaves of the tree (the tree has 2n - 1 nodes); range math::kLeavesRange ([1, 64],
  /// math/ranges.h).
  int leaves = 6;
  /// k: each part considers its k nearest parts (by point-set distance) as merge
  /// neighbours; range [1, 64].
  int neighbours = 7;
  /// A part is split while its fit error (RMS radial distance over the object's
  /// bounding-box diagonal, dimensionless) is above this; range (0, 1).
  double split_threshold = 0.01;
  /// Parts with fewer points than this are never produced by a split; >= 11 (one per
  /// superquadric parameter).
  std::size_t min_part_points = 20;
  /// Each fit during split and merge uses at most this many of the part's points (an
  /// evenly strided subset; the fit error is measured on all of them); >= 11.
  std::size_t max_fit_points = 300;
  /// The tree's nodes are refitted at the end with at most this many points; >= 11.
  std::size_t max_node_fit_points = 2000;
  /// Points sampled from a mesh (DecomposeMesh), area-weighted; range [100, 1e6].
  std::size_t sample_points = 3000;
  /// Seed of the mesh sampling.
  std::uint64_t seed = 1;
  /// The fits that drive split and merge (hundreds per object): looser tolerances and
  /// screened initial guesses, since only their errors are compared.
  FitConfig fit = [] {
    FitConfig c;
    c.max_iterations = 30;
    c.function_tolerance = 1e-4;
    c.rms_tolerance = 1e-4;
    c.screening_iterations = 3;
    return c;
  }();
  /// The final fit of each of the 2n - 1 nodes (FitSuperquadric's defaults).
  FitConfig node_fit;

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

struct DecompositionNode {
  int id = 0;                          ///< index in DecompositionTree::nodes
  int parent = -1;                     ///< -1 for the root
  std::array<int, 2> children{-1, -1}; ///< both -1 for a leaf; the larger part first
  int level = 1;                       ///< the level at which the node appears (1 = root)
  Superquadric superquadric;           ///< fitted to the node's points, frame O
  /// RMS radial distance of the node's points to its superquadric over the object's
  /// bounding-box diagonal (dimensionless, scale-free).
  double fit_error = 0.0;
  double rms_distance = 0.0;           ///< the same in metres
  FitStatus fit_status = FitStatus::kConverged;
  /// Indices into DecompositionTree::points, ascending.
  std::vector<std::uint32_t> point_indices;

  bool IsLeaf() const { return children[0] < 0; }
};

/// What the decomposition did, for logs and benchmarks.
struct DecompositionStats {
  std::size_t split_parts = 0;  ///< parts after the split phase (before any merge)
  std::size_t extra_splits = 0; ///< splits made to reach n parts
  std::size_t fits = 0;         ///< superquadric fits in all
  std::size_t fit_iterations = 0;  ///< Levenberg–Marquardt iterations over all fits
  std::size_t fit_points = 0;      ///< points over all fits (each fit's subset size)
};

struct DecompositionTree {
  std::vector<Eigen::Vector3d> points;  ///< the cloud that was decomposed, p_O, m
  double object_diagonal = 0.0;         ///< bounding-box diagonal of the points, m
  int leaves = 0;                       ///< n
  std::vector<DecompositionNode> nodes; ///< 2n - 1 nodes; nodes[0] is the root
  DecompositionStats stats;

  const DecompositionNode& root() const { return nodes.front(); }
  /// Number of levels (= n).
  int levels() const { return leaves; }
  /// The two nodes new at level L (one, the root, at L = 1). Throws std::out_of_range
  /// for L outside [1, n].
  std::vector<int> NodesOfLevel(int level) const;
  /// The decomposition at level L: the L nodes whose point sets partition the cloud,
  /// ascending ids. Throws std::out_of_range for L outside [1, n].
  std::vector<int> PartsAtLevel(int level) const;
  /// Leaf ids, ascending (= PartsAtLevel(n)).
  std::vector<int> Leaves() const { return PartsAtLevel(leaves); }

  /// Checks every structural invariant: 2n - 1 nodes, ids, parent/child links, levels
  /// (nodes 2L-3 and 2L-2 at level L), children's points partitioning their parent's,
  /// the root holding every point, finite fits. Throws std::invalid_argument naming the
  /// first violation (for trees read back from a file or cache).
  void Validate() const;
};

/// Decomposes `points_O` (metres; at least n * min_part_points points, finite, spanning
/// three dimensions). Deterministic. Scale-free: the same cloud in millimetres gives the
/// same tree with sizes in millimetres.
/// Throws std::invalid_argument: bad config, too few points for n leaves, non-finite,
/// coincident, collinear or coplanar points.
DecompositionTree Decompose(std::span<const Eigen::Vector3d> points_O, const DecompositionConfig& config = {});

/// Samples config.sample_points area-weighted surface points of the mesh (seed
/// config.seed) and decomposes them. Throws geometry::MeshError for an invalid or
/// zero-area mesh, std::invalid_argument as Decompose.
DecompositionTree DecomposeMesh(const geometry::TriangleMesh& mesh, const DecompositionConfig& config = {});

}  // namespace dtgrasp::superquadric
