// The environment's octree: voxelising known shapes occupies the expected cells, octree
// files and bytes round-trip, and malformed or corrupt bytes give EnvironmentError, never
// a crash.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "environment/octree_io.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"

namespace dtgrasp::environment {
namespace {

using Cell = std::tuple<long, long, long>;

// Occupied voxels as integer cells (centre / resolution, floored), pruned leaves expanded.
std::set<Cell> OccupiedCells(const octomap::OcTree& tree) {
  std::set<Cell> cells;
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double half = 0.5 * it.getSize();
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    const auto lo = [&](double c) { return static_cast<long>(std::lround((c - half) / res)); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) cells.insert({lo(it.getX()) + i, lo(it.getY()) + j, lo(it.getZ()) + k});
  }
  return cells;
}

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(InsertMesh, ABoxOccupiesExactlyTheCellsItSpans) {
  // A box from (0.25, 0.25, 0.25) mm... inside cells [0,10) x [0,6) x [0,4) of 1 cm: its
  // faces lie inside the outer cells, so it spans exactly 10 x 6 x 4 = 240 of them.
  octomap::OcTree tree(0.01);
  const VoxelCount n = InsertMesh(tree, objects::MakeBox(0.095, 0.055, 0.035, 3), At(0.05, 0.03, 0.02));
  std::set<Cell> expected;
  for (long i = 0; i < 10; ++i)
    for (long j = 0; j < 6; ++j)
      for (long k = 0; k < 4; ++k) expected.insert({i, j, k});
  EXPECT_EQ(OccupiedCells(tree), expected);
  EXPECT_EQ(OccupiedVoxels(tree), 240u);
  // The inner cells are interior, 8 x 4 x 2 of them; the rest are the surface shell.
  EXPECT_EQ(n.interior, 64u);
  EXPECT_EQ(n.surface, 240u - 64u);
}

TEST(OccupiedMesh, ShowsTheOutsideFacesOfTheVoxelsOutwardWound) {
  octomap::OcTree tree(0.01);
  InsertMesh(tree, objects::MakeBox(0.095, 0.055, 0.035, 3), At(0.05, 0.03, 0.02));
  // In O, 1 m above W: the same cubes, moved.
  const geometry::TriangleMesh mesh =
      OccupiedMesh(tree, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1)), At(0, 0, 1));
  // The 10 x 6 x 4 cells' outside faces only: 2 (60 + 40 + 24) squares.
  EXPECT_EQ(mesh.triangles.size(), 2u * 248u);
  // Outward wound: the divergence theorem gives the cells' volume, positive.
  double volume = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    volume += mesh.vertices[tri[0]].dot(mesh.vertices[tri[1]].cross(mesh.vertices[tri[2]])) / 6.0;
  }
  EXPECT_NEAR(volume, 240 * 1e-6, 1e-9);
  EXPECT_NEAR(mesh.Bounds().min().z(), -1.0, 1e-6);
  bool truncated = false;
  OccupiedMesh(tree, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1)), At(0, 0, 0), 10,
               &truncated);
  EXPECT_TRUE(truncated);
}

TEST(InsertMesh, ARotatedBoxIsSolidAndStaysInsideItsGrownBounds) {
  octomap::OcTree tree(0.005);
  Eigen::Isometry3d X = At(0.1, -0.05, 0.2);
  X.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const geometry::TriangleMesh box = objects::MakeBox(0.08, 0.05, 0.03, 4);
  InsertMesh(tree, box, X);
  const Eigen::Isometry3d X_BW = X.inverse();
  std::size_t inside = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const Eigen::Vector3d p_B = X_BW * Eigen::Vector3d(it.getX(), it.getY(), it.getZ());
    // A voxel's centre is at most half a voxel diagonal outside the box.
    const double slack = 0.5 * std::sqrt(3.0) * 0.005 + 1e-9;
    EXPECT_LE(std::abs(p_B.x()), 0.04 + slack);
    EXPECT_LE(std::abs(p_B.y()), 0.025 + slack);
    EXPECT_LE(std::abs(p_B.z()), 0.015 + slack);
    if (std::abs(p_B.x()) < 0.04 && std::abs(p_B.y()) < 0.025 && std::abs(p_B.z()) < 0.015) ++inside;
  }
  // Solid: every voxel centre inside the box is occupied (box volume / voxel volume).
  EXPECT_GE(inside, static_cast<std::size_t>(0.8 * 0.08 * 0.05 * 0.03 / std::pow(0.005, 3)));
  const octomap::OcTreeNode* centre = tree.search(0.1, -0.05, 0.2);
  ASSERT_NE(centre, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(centre));
}

TEST(InsertMesh, AnOpenSheetGivesItsSurfaceOnly) {
  geometry::TriangleMesh sheet;
  sheet.vertices = {{0.001, 0.001, 0.0051}, {0.049, 0.001, 0.0051}, {0.049, 0.049, 0.0051}, {0.001, 0.049, 0.0051}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  octomap::OcTree tree(0.01);
  const VoxelCount n = InsertMesh(tree, sheet, Eigen::Isometry3d::Identity());
  EXPECT_EQ(n.interior, 0u);
  EXPECT_EQ(n.surface, 25u);
  std::set<Cell> expected;
  for (long i = 0; i < 5; ++i)
    for (long j = 0; j < 5; ++j) expected.insert({i, j, 0});
  EXPECT_EQ(OccupiedCells(tree), expected);
}

TEST(MakeScene, NoOccupiedVoxelRisesAboveTheTableTop) {
  Scene scene;
  Table table;
  table.top_z = 0.0123;  // not on a voxel boundary
  table.size_x = table.size_y = 0.2;
  scene.table = table;
  const auto tree = MakeScene(scene, 0.005);
  double highest = -1.0;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (tree->isNodeOccupied(*it)) highest = std::max(highest, it.getZ() + 0.5 * it.getSize());
  }
  EXPECT_LE(highest, 0.0123 + 1e-9);
  EXPECT_GT(highest, 0.0123 - 0.005);  // less than a voxel below
  const octomap::OcTreeNode* under = tree->search(0.0, 0.0, 0.0123 - 0.006);
  ASSERT_NE(under, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(under));
}

TEST(MakeScene, ABinHasAFloorAndFourWallsAndIsOpenInside) {
  Scene scene;
  Bin bin;
  bin.size_x = 0.2;
  bin.size_y = 0.1;
  bin.wall_height = 0.1;
  scene.bin = bin;
  const auto tree = MakeScene(scene, 0.005);
  const auto occupied = [&](double x, double y, double z) {
    const octomap::OcTreeNode* n = tree->search(x, y, z);
    return n != nullptr && tree->isNodeOccupied(n);
  };
  EXPECT_TRUE(occupied(0.0, 0.0, -0.004));     // floor
  EXPECT_TRUE(occupied(0.105, 0.0, 0.05));     // +x wall
  EXPECT_TRUE(occupied(-0.105, 0.0, 0.05));    // -x wall
  EXPECT_TRUE(occupied(0.0, 0.055, 0.05));     // +y wall
  EXPECT_TRUE(occupied(0.0, -0.055, 0.05));    // -y wall
  EXPECT_FALSE(occupied(0.0, 0.0, 0.05));      // inside
  EXPECT_FALSE(occupied(0.0, 0.0, 0.12));      // above the walls
  EXPECT_FALSE(occupied(0.0, 0.08, 0.05));     // outside
}

TEST(MakeScene, RefusesBadPartsNamingThem) {
  Scene scene;
  Table table;
  table.size_x = 0.0;
  scene.table = table;
  try {
    MakeScene(scene, 0.01);
    FAIL() << "no error";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("table size_x"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MakeScene(Scene{}, 0.0), EnvironmentError);
  EXPECT_THROW(MakeScene(Scene{}, std::nan("")), EnvironmentError);
}

TEST(InsertOccupied, ExpandsPrunedLeaves) {
  // A pruned table (large leaves inside) copied into an empty tree: the same cells.
  Scene scene;
  Table table;
  table.size_x = table.size_y = 0.16;
  table.thickness = 0.04;
  scene.table = table;
  const auto pruned = MakeScene(scene, 0.005);
  ASSERT_LT(pruned->getNumLeafNodes(), OccupiedVoxels(*pruned));  // some leaves are pruned
  octomap::OcTree copy(0.005);
  EXPECT_EQ(InsertOccupied(copy, *pruned), OccupiedVoxels(*pruned));
  EXPECT_EQ(OccupiedCells(copy), OccupiedCells(*pruned));
  // Into a coarser tree: exactly the 1 cm voxels whose centre the table's voxels cover.
  octomap::OcTree coarse(0.01);
  InsertOccupied(coarse, *pruned);
  std::size_t covered = 0;
  for (int i = -12; i < 12; ++i)
    for (int j = -12; j < 12; ++j)
      for (int k = -8; k < 4; ++k) {
        const double x = (i + 0.5) * 0.01, y = (j + 0.5) * 0.01, z = (k + 0.5) * 0.01;
        const octomap::OcTreeNode* from = pruned->search(x, y, z);
        const octomap::OcTreeNode* to = coarse.search(x, y, z);
        const bool in_from = from != nullptr && pruned->isNodeOccupied(from);
        const bool in_to = to != nullptr && coarse.isNodeOccupied(to);
        EXPECT_EQ(in_from, in_to) << x << " " << y << " " << z;
        covered += in_from ? 1 : 0;
      }
  EXPECT_EQ(OccupiedVoxels(coarse), covered);
  EXPECT_GE(covered, 16u * 16u * 4u);
}

TEST(CropObject, ClearsTheObjectFromAScanAndKeepsTheRest) {
  // A scan of a mug standing on a table: both voxelised, then the mug cropped out.
  const geometry::TriangleMesh mug = objects::MakeObject("mug");
  Scene scene;
  scene.table = TableUnder(mug, 0.1);
  scene.clutter.push_back({"mug", mug, Eigen::Isometry3d::Identity()});
  const auto tree = MakeScene(scene, 0.005);
  const std::size_t before = OccupiedVoxels(*tree);
  const std::size_t cleared = CropObject(*tree, mug, Eigen::Isometry3d::Identity(), 0.005);
  EXPECT_GT(cleared, 0u);
  const Eigen::AlignedBox3d box = mug.Bounds();
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    // Nothing is left above the table top within the mug's footprint.
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    if (box.contains(c)) ADD_FAILURE() << "an occupied voxel inside the mug's bounds at " << c.transpose();
  }
  // The table far from the mug stays.
  const octomap::OcTreeNode* far = tree->search(box.max().x() + 0.05, 0.0, box.min().z() - 0.01);
  ASSERT_NE(far, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(far));
  EXPECT_LT(OccupiedVoxels(*tree), before);
}

TEST(InsertPoints, RayCastingFreesTheWayAndOccupiesTheEnd) {
  octomap::OcTree tree(0.01);
  InsertPoints(tree, {{0.5, 0.0, 0.0}}, Eigen::Vector3d(0.0, 0.0, 0.0));
  const octomap::OcTreeNode* end = tree.search(0.5, 0.0, 0.0);
  ASSERT_NE(end, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(end));
  const octomap::OcTreeNode* middle = tree.search(0.25, 0.0, 0.0);
  ASSERT_NE(middle, nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(middle));
  EXPECT_THROW(InsertPoints(tree, {{std::nan(""), 0.0, 0.0}}), EnvironmentError);
}

// --- files and bytes ---

octomap::OcTree SampleTree() {
  octomap::OcTree tree(0.01);
  InsertMesh(tree, objects::MakeBox(0.05, 0.03, 0.02, 2), At(0.1, 0.2, -0.1));
  return tree;
}

TEST(OctreeIo, BinaryBytesRoundTrip) {
  const octomap::OcTree tree = SampleTree();
  const auto back = ReadOctree(BinaryBytes(tree), "bytes");
  EXPECT_DOUBLE_EQ(back->getResolution(), 0.01);
  EXPECT_EQ(OccupiedCells(*back), OccupiedCells(tree));
}

TEST(OctreeIo, BtAndOtFilesRoundTrip) {
  const testing::TempDir dir;
  const octomap::OcTree tree = SampleTree();
  for (const char* name : {"scene.bt", "scene.ot"}) {
    SaveOctree(tree, dir / name);
    const auto back = LoadOctree(dir / name);
    EXPECT_EQ(OccupiedCells(*back), OccupiedCells(tree)) << name;
  }
  EXPECT_THROW(SaveOctree(tree, dir / "scene.txt"), EnvironmentError);
  EXPECT_THROW(LoadOctree(dir / "missing.bt"), EnvironmentError);
}

TEST(OctreeIo, TheBytesAreOctoMapsOwnSerialisation) {
  // What OctoMap's own writers give (they also print progress on stderr).
  octomap::OcTree tree = SampleTree();
  const std::string ours = BinaryBytes(tree);
  std::ostringstream theirs;
  octomap::OcTree copy(tree);
  ASSERT_TRUE(copy.writeBinary(theirs));
  EXPECT_EQ(ours, theirs.str());
  const testing::TempDir dir;
  SaveOctree(tree, dir / "scene.ot");
  std::ifstream in(dir / "scene.ot", std::ios::binary);
  std::ostringstream file, full;
  file << in.rdbuf();
  ASSERT_TRUE(tree.write(full));
  EXPECT_EQ(file.str(), full.str());
}

void ExpectRefused(const std::string& bytes, const std::string& says) {
  try {
    ReadOctree(bytes, "input");
    ADD_FAILURE() << "accepted; expected an error saying \"" << says << "\"";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("input: ", 0), 0u) << e.what();
  }
}

TEST(OctreeIo, MalformedBytesAreRefusedWithTheReason) {
  const std::string good = BinaryBytes(SampleTree());
  const std::size_t data = good.find("\ndata\n") + 6;
  ExpectRefused("", "not an OctoMap octree");
  ExpectRefused("solid cube\nfacet normal 0 0 1\n", "not an OctoMap octree");
  ExpectRefused(good.substr(0, data - 6), "ends before its \"data\" line");
  ExpectRefused(good.substr(0, good.size() - 1), "truncated");
  ExpectRefused(good + "xx", "bytes after the octree's data");
  std::string colour = good;
  colour.replace(colour.find("id OcTree"), 9, "id ColorOcTree");
  ExpectRefused(colour, "only octrees of id OcTree");
  std::string size = good;
  size.replace(size.find("size "), 5, "size 1");  // "size 1NN": another count
  ExpectRefused(size, "nodes, the data has");
  std::string res = good;
  res.replace(res.find("res 0.01"), 8, "res 1e300");
  ExpectRefused(res, "is not a resolution");
  // Every child an inner node, all the way down: OctoMap itself would recurse past the
  // tree's 16 levels and off the end of the data.
  const std::string header = good.substr(0, data);
  ExpectRefused(header + std::string(4000, '\xff'), "below the tree's 16 levels");
  std::string unknown = good;
  unknown.insert(good.find("id OcTree"), "colour red\n");
  ExpectRefused(unknown, "unknown header line");
}

TEST(OctreeIo, CorruptedBytesNeverCrash) {
  const std::string good = BinaryBytes(SampleTree());
  const std::size_t data = good.find("\ndata\n") + 6;
  std::mt19937 rng(7);
  std::size_t refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = data + rng() % (bad.size() - data);
      bad[at] = static_cast<char>(rng() & 0xff);
    }
    try {
      const auto tree = ReadOctree(bad, "corrupt");
      EXPECT_GT(tree->size(), 0u);
    } catch (const EnvironmentError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0u);  // most flips change the node count
}

TEST(TableUnder, ItsTopIsTheObjectsLowestPoint) {
  const geometry::TriangleMesh mug = objects::MakeObject("mug");
  const Table t = TableUnder(mug, 0.2);
  EXPECT_DOUBLE_EQ(t.top_z, mug.Bounds().min().z());
  EXPECT_DOUBLE_EQ(t.size_x, mug.Bounds().sizes().x() + 0.4);
}

}  // namespace
}  // namespace dtgrasp::environment
