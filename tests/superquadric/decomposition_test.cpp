#include "superquadric/decomposition.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mesh_io.h"
#include "objects/procedural.h"
#include "superquadric/fit.h"
#include "superquadric/radial_distance.h"

namespace dtgrasp::superquadric {
namespace {

using Indices = std::vector<std::uint32_t>;

// Fraction of points whose part (at `level`) has their label as its majority label;
// points labelled -1 (ambiguous, e.g. the corner of the L) count as right. `distinct`
// tells whether the parts' majority labels are all different.
double LabelAccuracy(const DecompositionTree& tree, int level, const std::vector<int>& label, int labels,
                     bool* distinct) {
  std::size_t right = 0;
  std::vector<int> majority;
  for (int id : tree.PartsAtLevel(level)) {
    std::vector<std::size_t> count(static_cast<std::size_t>(labels), 0);
    for (std::uint32_t i : tree.nodes[static_cast<std::size_t>(id)].point_indices) {
      if (label[i] < 0) ++right;
      else ++count[static_cast<std::size_t>(label[i])];
    }
    const auto best = std::max_element(count.begin(), count.end());
    right += *best;
    majority.push_back(static_cast<int>(best - count.begin()));
  }
  std::sort(majority.begin(), majority.end());
  *distinct = std::adjacent_find(majority.begin(), majority.end()) == majority.end();
  return static_cast<double>(right) / static_cast<double>(tree.points.size());
}

// Every structural property the issue lists, checked independently of Validate().
void ExpectTreeInvariants(const DecompositionTree& tree, int n, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_NO_THROW(tree.Validate());
  ASSERT_EQ(tree.nodes.size(), static_cast<std::size_t>(2 * n - 1));
  EXPECT_EQ(tree.levels(), n);
  EXPECT_EQ(tree.root().parent, -1);
  EXPECT_EQ(tree.root().point_indices.size(), tree.points.size());
  for (const DecompositionNode& node : tree.nodes) {
    if (node.IsLeaf()) continue;
    const Indices& a = tree.nodes[static_cast<std::size_t>(node.children[0])].point_indices;
    const Indices& b = tree.nodes[static_cast<std::size_t>(node.children[1])].point_indices;
    Indices u(a.size() + b.size());
    std::merge(a.begin(), a.end(), b.begin(), b.end(), u.begin());
    EXPECT_EQ(u, node.point_indices) << "node " << node.id << ": children do not partition it";
    EXPECT_GE(a.size(), b.size()) << "node " << node.id << ": larger child first";
  }
  // Level L is the decomposition into L superquadrics: the previous level with one node
  // replaced by its two children, the two nodes of level L.
  std::vector<int> previous;
  for (int level = 1; level <= n; ++level) {
    const std::vector<int> parts = tree.PartsAtLevel(level);
    ASSERT_EQ(parts.size(), static_cast<std::size_t>(level));
    std::vector<int> count(tree.points.size(), 0);
    for (int id : parts) {
      for (std::uint32_t i : tree.nodes[static_cast<std::size_t>(id)].point_indices) ++count[i];
    }
    EXPECT_TRUE(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; }))
        << "level " << level << " does not partition the cloud";
    const std::vector<int> fresh = tree.NodesOfLevel(level);
    for (int id : fresh) EXPECT_EQ(tree.nodes[static_cast<std::size_t>(id)].level, level);
    if (level == 1) {
      EXPECT_EQ(fresh, std::vector<int>{0});
    } else {
      ASSERT_EQ(fresh.size(), 2u);
      const int parent = tree.nodes[static_cast<std::size_t>(fresh[0])].parent;
      EXPECT_EQ(tree.nodes[static_cast<std::size_t>(fresh[1])].parent, parent);
      std::vector<int> expected = previous;
      std::erase(expected, parent);
      expected.insert(expected.end(), fresh.begin(), fresh.end());
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(parts, expected) << "level " << level;
    }
    previous = parts;
  }
  EXPECT_EQ(tree.Leaves(), tree.PartsAtLevel(n));
  for (int id : tree.Leaves()) EXPECT_TRUE(tree.nodes[static_cast<std::size_t>(id)].IsLeaf());
  for (const DecompositionNode& node : tree.nodes) {
    EXPECT_NO_THROW(node.superquadric.Validate());
    EXPECT_TRUE(std::isfinite(node.fit_error));
    EXPECT_NEAR(node.fit_error, node.rms_distance / tree.object_diagonal, 1e-12);
  }
}

DecompositionTree Timed(const geometry::TriangleMesh& mesh, const std::string& name, const DecompositionConfig& config = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  DecompositionTree tree = DecomposeMesh(mesh, config);
  const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%-14s %6.0f ms  %3zu split parts, %4zu fits, errors root %.4f leaves", name.c_str(), ms,
              tree.stats.split_parts, tree.stats.fits, tree.root().fit_error);
  for (int id : tree.Leaves()) std::printf(" %.4f", tree.nodes[static_cast<std::size_t>(id)].fit_error);
  std::printf("\n");
  return tree;
}

TEST(DecompositionTest, DumbbellSplitsIntoTwoBallsAndABar) {
  const DecompositionTree tree = Timed(objects::MakeObject("dumbbell"), "dumbbell");
  // Balls of r 35 mm centred at z = +-65 mm meet the bar (r 12.5 mm) at |z| = 32.3 mm.
  const double junction = 0.065 - std::sqrt(0.035 * 0.035 - 0.0125 * 0.0125);
  std::vector<int> label;
  for (const Eigen::Vector3d& p : tree.points) label.push_back(p.z() > junction ? 0 : p.z() < -junction ? 1 : 2);
  bool distinct = false;
  const double accuracy = LabelAccuracy(tree, 3, label, 3, &distinct);
  std::printf("dumbbell level 3: %.1f%% of the points in the right part\n", 100 * accuracy);
  EXPECT_TRUE(distinct) << "level 3 is not {ball, ball, bar}";
  EXPECT_GE(accuracy, 0.90);
}

TEST(DecompositionTest, LBracketSplitsIntoItsArmsAtLevelTwo) {
  const DecompositionTree tree = Timed(objects::MakeObject("l_bracket"), "l_bracket");
  // Horizontal arm x > thickness, vertical arm z > thickness; the corner block is either.
  constexpr double kThickness = 0.012 + 1e-6;
  std::vector<int> label;
  for (const Eigen::Vector3d& p : tree.points) label.push_back(p.x() > kThickness ? 0 : p.z() > kThickness ? 1 : -1);
  bool distinct = false;
  const double accuracy = LabelAccuracy(tree, 2, label, 2, &distinct);
  std::printf("l_bracket level 2: %.1f%% of the points in the right arm\n", 100 * accuracy);
  EXPECT_TRUE(distinct);
  EXPECT_GE(accuracy, 0.95);
}

// The handle's leaf holds (nearly) all of the handle and little of the cup. The points of
// the cup wall just behind the handle may join it (planar cuts cannot separate them).
TEST(DecompositionTest, MugHandleIsItsOwnLeaf) {
  const objects::MugParams mug;
  const DecompositionTree tree = Timed(objects::MakeMug(mug), "mug");
  std::vector<bool> handle;
  std::size_t handle_points = 0;
  for (const Eigen::Vector3d& p : tree.points) {
    handle.push_back(std::hypot(p.x(), p.y()) > mug.outer_radius + 5e-4);
    handle_points += handle.back();
  }
  ASSERT_GT(handle_points, 50u);
  double best_recall = 0.0, cup_share = 1.0;
  int best_leaf = -1;
  for (int id : tree.Leaves()) {
    const Indices& idx = tree.nodes[static_cast<std::size_t>(id)].point_indices;
    const auto h = static_cast<std::size_t>(std::count_if(idx.begin(), idx.end(), [&](std::uint32_t i) { return handle[i]; }));
    const double recall = static_cast<double>(h) / static_cast<double>(handle_points);
    if (recall > best_recall) {
      best_recall = recall;
      best_leaf = id;
      cup_share = static_cast<double>(idx.size() - h) / static_cast<double>(tree.points.size() - handle_points);
    }
  }
  std::printf("mug: leaf %d holds %.1f%% of the handle and %.1f%% of the cup\n", best_leaf, 100 * best_recall,
              100 * cup_share);
  EXPECT_GE(best_recall, 0.90);
  EXPECT_LE(cup_share, 0.10);
}

TEST(DecompositionTest, TreeInvariantsHoldOnEveryObject) {
  for (const std::string& name : objects::ObjectNames()) {
    ExpectTreeInvariants(Timed(objects::MakeObject(name), name), 6, name);
  }
  for (const char* file : {"OFF/Wuson.off", "OBJ/spider.obj"}) {
    const geometry::LoadedMesh loaded = geometry::LoadMesh(dtgrasp::testing::AssimpModels() / file);
    ExpectTreeInvariants(Timed(loaded.mesh, file), 6, file);
  }
}

// The merge phase merges the neighbouring pair whose union fits best. For the last n - 1
// merges (the tree's levels) every pair of the parts alive is a candidate (n - 1 <= k),
// so each can be checked against every alternative: the union scores are recomputed
// here from the public fit (the merge's subset of at most max_fit_points, squared radial
// distances of all the union's points over the object's diagonal squared). A bound that
// skips pairs (the old "a union fits no better than its parts") fails this on the sphere
// (seed 1 at levels 3-6, seed 2 at level 4).
double UnionScore(const DecompositionTree& tree, const std::vector<std::uint32_t>& idx,
                  const DecompositionConfig& config) {
  const std::size_t m = std::min(idx.size(), config.max_fit_points);
  std::vector<Eigen::Vector3d> subset(m);
  for (std::size_t i = 0; i < m; ++i) subset[i] = tree.points[idx[i * idx.size() / m]];
  const Superquadric sq = FitSuperquadric(subset, config.fit).superquadric;
  const Eigen::Isometry3d X_SO = sq.X_OS.inverse(Eigen::Isometry);
  double sum = 0.0;
  for (std::uint32_t i : idx) {
    const double r = internal::EvaluateRadial(X_SO * tree.points[i], sq.a, sq.e1, sq.e2).r;
    sum += r * r;
  }
  return sum / (tree.object_diagonal * tree.object_diagonal);
}

TEST(DecompositionTest, EachMergeOfTheTreeIsTheBestPairOfItsLevel) {
  for (const char* name : {"mug", "sphere", "superquadric", "bottle"}) {
    for (std::uint64_t seed : {1, 2}) {
      DecompositionConfig config;
      config.seed = seed;
      ASSERT_GE(config.neighbours, config.leaves - 1);
      const DecompositionTree tree = DecomposeMesh(objects::MakeObject(name), config);
      for (int level = 3; level <= tree.levels(); ++level) {
        // The parts alive before the merge that made level - 1 out of level.
        const std::vector<int> parts = tree.PartsAtLevel(level);
        const std::vector<int> merged = tree.NodesOfLevel(level);
        double chosen = 0.0, best_other = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < parts.size(); ++i) {
          for (std::size_t j = i + 1; j < parts.size(); ++j) {
            std::vector<std::uint32_t> idx;
            const auto& a = tree.nodes[static_cast<std::size_t>(parts[i])].point_indices;
            const auto& b = tree.nodes[static_cast<std::size_t>(parts[j])].point_indices;
            std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(idx));
            const double score = UnionScore(tree, idx, config);
            const bool is_merged = (parts[i] == merged[0] && parts[j] == merged[1]) ||
                                   (parts[i] == merged[1] && parts[j] == merged[0]);
            if (is_merged) {
              chosen = score;
            } else {
              best_other = std::min(best_other, score);
            }
          }
        }
        EXPECT_LE(chosen, best_other * (1.0 + 1e-9)) << name << " seed " << seed << " level " << level;
      }
    }
  }
}

TEST(DecompositionTest, OtherLeafCounts) {
  const geometry::TriangleMesh mesh = objects::MakeObject("hourglass");
  for (int n : {1, 2, 3, 9}) {
    DecompositionConfig config;
    config.leaves = n;
    ExpectTreeInvariants(DecomposeMesh(mesh, config), n, "hourglass n = " + std::to_string(n));
  }
}

// A sphere fits in one piece: the split phase yields one part and is continued to n.
TEST(DecompositionTest, SplitsFurtherWhenTheSplitYieldsFewerThanNParts) {
  const DecompositionTree tree = DecomposeMesh(objects::MakeObject("sphere"));
  EXPECT_EQ(tree.stats.split_parts, 1u);
  EXPECT_EQ(tree.stats.extra_splits, 5u);
  ExpectTreeInvariants(tree, 6, "sphere");
  for (const DecompositionNode& node : tree.nodes) EXPECT_LT(node.fit_error, 1e-3);
}

void ExpectSameTree(const DecompositionTree& a, const DecompositionTree& b, double length_scale, double tolerance) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const DecompositionNode& x = a.nodes[i];
    const DecompositionNode& y = b.nodes[i];
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.children, y.children);
    EXPECT_EQ(x.level, y.level);
    EXPECT_EQ(x.point_indices, y.point_indices) << "node " << i;
    EXPECT_NEAR(x.fit_error, y.fit_error, tolerance * std::max(x.fit_error, 1e-6)) << "node " << i;
    EXPECT_NEAR((length_scale * x.superquadric.a - y.superquadric.a).norm() / y.superquadric.a.norm(), 0.0, tolerance)
        << "node " << i;
    EXPECT_NEAR(x.superquadric.e1, y.superquadric.e1, tolerance) << "node " << i;
  }
}

TEST(DecompositionTest, IsDeterministicForASeed) {
  const geometry::TriangleMesh mesh = objects::MakeObject("mug");
  const DecompositionTree a = DecomposeMesh(mesh), b = DecomposeMesh(mesh);
  ExpectSameTree(a, b, 1.0, 0.0);
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].superquadric.X_OS.matrix(), b.nodes[i].superquadric.X_OS.matrix());
  }
  DecompositionConfig other;
  other.seed = 2;
  EXPECT_NE(DecomposeMesh(mesh, other).points, a.points);
}

TEST(DecompositionTest, IsScaleInvariant) {
  for (const char* name : {"dumbbell", "mug", "l_bracket"}) {
    SCOPED_TRACE(name);
    const geometry::TriangleMesh metres = objects::MakeObject(name);
    geometry::TriangleMesh millimetres = metres;
    geometry::Transform(millimetres, Eigen::Affine3d(Eigen::Scaling(1000.0)));
    const DecompositionTree m = DecomposeMesh(metres), mm = DecomposeMesh(millimetres);
    EXPECT_NEAR(mm.object_diagonal / m.object_diagonal, 1000.0, 1e-9);
    ExpectSameTree(m, mm, 1000.0, 1e-4);
  }
}

TEST(DecompositionTest, RejectsBadInput) {
  std::vector<Eigen::Vector3d> points;
  DTGRASP_EXPECT_THROWS_MESSAGE(Decompose(points), std::invalid_argument, "got 0");
  points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  DTGRASP_EXPECT_THROWS_MESSAGE(Decompose(points), std::invalid_argument, "got 3");
  points.clear();
  for (int i = 0; i < 400; ++i) points.emplace_back(0.001 * (i % 20), 0.001 * (i / 20), 0.05);
  DTGRASP_EXPECT_THROWS_MESSAGE(Decompose(points), std::invalid_argument, "coplanar");
  const DecompositionTree good = DecomposeMesh(objects::MakeObject("box"));
  points = good.points;
  points[17].x() = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(Decompose(points), std::invalid_argument, "point 17 is not finite");
  DecompositionConfig config;
  config.leaves = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(Decompose(good.points, config), std::invalid_argument, "leaves");
  config = DecompositionConfig{};
  config.neighbours = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "neighbours");
  config = DecompositionConfig{};
  config.split_threshold = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "split_threshold");
  config = DecompositionConfig{};
  config.min_part_points = 5;
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "min_part_points");
  config = DecompositionConfig{};
  config.fit.max_iterations = 0;
  DTGRASP_EXPECT_THROWS_MESSAGE(config.Validate(), std::invalid_argument, "max_iterations");
  DTGRASP_EXPECT_THROWS_MESSAGE(good.PartsAtLevel(7), std::out_of_range, "level 7");
  DTGRASP_EXPECT_THROWS_MESSAGE(good.NodesOfLevel(0), std::out_of_range, "level 0");
  DTGRASP_EXPECT_THROWS_MESSAGE(DecomposeMesh(geometry::TriangleMesh{}), geometry::MeshError, "no surface area");
}

// Two perpendicular sheets without thickness: parts that lie exactly in a plane, which
// FitSuperquadric rejects, get a thin box instead, and the tree is still complete.
TEST(DecompositionTest, HandlesExactlyFlatParts) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) {
      points.emplace_back(0.004 + 0.1 * i / 30.0, 0.05 * j / 30.0, 0.0);
      points.emplace_back(0.0, 0.05 * j / 30.0, 0.004 + 0.1 * i / 30.0);
    }
  }
  for (int n : {2, 6}) {
    DecompositionConfig config;
    config.leaves = n;
    const DecompositionTree tree = Decompose(points, config);
    ExpectTreeInvariants(tree, n, "open book");
    // A node is reported flat exactly when its points lie in a plane (smallest principal
    // extent zero), never as "converged".
    int flat = 0;
    for (const DecompositionNode& node : tree.nodes) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::uint32_t i : node.point_indices) mean += tree.points[i];
      mean /= static_cast<double>(node.point_indices.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (std::uint32_t i : node.point_indices) scatter += (tree.points[i] - mean) * (tree.points[i] - mean).transpose();
      const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues()(0);
      const bool coplanar = smallest < 1e-20 * static_cast<double>(node.point_indices.size());
      EXPECT_EQ(node.fit_status == FitStatus::kFlat, coplanar) << "n " << n << " node " << node.id;
      flat += coplanar;
    }
    if (n == 6) {
      EXPECT_GE(flat, 2);  // the leaves lie in one sheet or the other
    }
  }
}

TEST(DecompositionTest, ValidateCatchesABrokenTree) {
  const DecompositionTree good = DecomposeMesh(objects::MakeObject("dumbbell"));
  DecompositionTree bad = good;
  bad.nodes[3].point_indices.pop_back();
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument, "partition");
  bad = good;
  bad.nodes[4].level = 2;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument, "level");
  bad = good;
  bad.nodes.pop_back();
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument, "nodes");
  bad = good;
  bad.nodes[5].superquadric.e1 = 3.0;
  DTGRASP_EXPECT_THROWS_MESSAGE(bad.Validate(), std::invalid_argument, "e1");
}

}  // namespace
}  // namespace dtgrasp::superquadric
