#include "archive/tree.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "archive/archive.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"

namespace dtgrasp::archive {
namespace {

superquadric::DecompositionConfig SmallConfig() {
  superquadric::DecompositionConfig c;
  c.sample_points = 1200;
  c.leaves = 4;
  return c;
}

void ExpectSameTree(const superquadric::DecompositionTree& a, const superquadric::DecompositionTree& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.leaves, b.leaves);
  EXPECT_EQ(a.stats.fit_iterations, b.stats.fit_iterations);
  EXPECT_EQ(a.stats.fit_points, b.stats.fit_points);
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const auto &x = a.nodes[i], &y = b.nodes[i];
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.children, y.children);
    EXPECT_EQ(x.level, y.level);
    EXPECT_EQ(x.point_indices, y.point_indices);
    EXPECT_EQ(x.fit_error, y.fit_error);
    EXPECT_EQ(x.fit_status, y.fit_status);
    EXPECT_EQ(x.superquadric.a, y.superquadric.a);
    EXPECT_EQ(x.superquadric.e1, y.superquadric.e1);
    EXPECT_TRUE(x.superquadric.X_OS.isApprox(y.superquadric.X_OS, 1e-14));
  }
}

TEST(TreeArchiveTest, ProtoAndJsonRoundTrip) {
  const geometry::TriangleMesh mesh = objects::MakeObject("l_bracket");
  const auto config = SmallConfig();
  const auto tree = superquadric::DecomposeMesh(mesh, config);
  const DecompositionTree proto = ToProto(tree, MeshHash(mesh), config);
  EXPECT_EQ(proto.nodes_size(), 2 * config.leaves - 1);
  EXPECT_EQ(proto.mesh_hash(), MeshHash(mesh));
  ExpectSameTree(tree, FromProto(proto));
  DecompositionTree parsed;
  FromJson(ToJson(proto), &parsed);
  ExpectSameTree(tree, FromProto(parsed));
  // Every parameter survives the archive: the key of the read-back config is the same,
  // and changing any nested fit setting changes the key.
  const auto back = FromProto(proto.params());
  EXPECT_EQ(DecompositionKey(mesh, back), DecompositionKey(mesh, config));
  auto changed = config;
  changed.node_fit.max_iterations += 1;
  EXPECT_NE(DecompositionKey(mesh, changed), DecompositionKey(mesh, config));
  changed = config;
  changed.fit.rms_tolerance *= 2;
  EXPECT_NE(DecompositionKey(mesh, changed), DecompositionKey(mesh, config));
  changed = config;
  changed.max_node_fit_points += 1;
  EXPECT_NE(DecompositionKey(mesh, changed), DecompositionKey(mesh, config));
}

TEST(TreeArchiveTest, MalformedTreesAreRejected) {
  const geometry::TriangleMesh mesh = objects::MakeObject("box");
  const auto config = SmallConfig();
  DecompositionTree proto = ToProto(superquadric::DecomposeMesh(mesh, config), MeshHash(mesh), config);
  DecompositionTree bad = proto;
  bad.mutable_nodes(0)->add_children(5);  // three children
  EXPECT_THROW(FromProto(bad), std::invalid_argument);
  bad = proto;
  bad.mutable_nodes(1)->mutable_superquadric()->set_e1(7.0);
  EXPECT_THROW(FromProto(bad), std::invalid_argument);
  bad = proto;
  bad.mutable_nodes(2)->mutable_point_indices()->RemoveLast();  // children no longer partition
  bad.mutable_nodes(2)->set_point_count(bad.nodes(2).point_indices_size());
  EXPECT_THROW(FromProto(bad), std::invalid_argument);
  bad = proto;
  bad.mutable_nodes(3)->set_fit_status("convergd");
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(bad), std::invalid_argument, "unknown fit_status 'convergd'");
  bad = proto;
  bad.mutable_nodes(1)->set_point_count(7);
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(bad), std::invalid_argument, "says 7 points");
  bad = proto;
  bad.set_points(5, std::nan(""));
  DTGRASP_EXPECT_THROWS_MESSAGE(FromProto(bad), std::invalid_argument, "non-finite");
  bad = proto;
  bad.mutable_nodes(4)->mutable_point_indices()->Set(0, 1u << 30);  // out of range
  EXPECT_THROW(FromProto(bad), std::invalid_argument);
}

TEST(TreeArchiveTest, CacheHitGivesTheSameTreeAndParametersChangeTheKey) {
  testing::TempDir dir;
  const Cache cache(dir / "cache");
  const geometry::TriangleMesh mesh = objects::MakeObject("mug");
  auto config = SmallConfig();
  const auto first = DecomposeCached(mesh, config, &cache);
  EXPECT_FALSE(first.from_cache);
  const auto second = DecomposeCached(mesh, config, &cache);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(first.key, second.key);
  ExpectSameTree(first.tree, second.tree);
  config.seed = 2;
  EXPECT_NE(DecompositionKey(mesh, config), first.key);
  config = SmallConfig();
  config.leaves = 5;
  EXPECT_NE(DecompositionKey(mesh, config), first.key);
  EXPECT_FALSE(DecomposeCached(mesh, config, nullptr).from_cache);
}

// An unwritable cache used to fail the command after the decomposition was done: the
// tree is the result, the cache only a convenience.
TEST(TreeArchiveTest, ACacheThatCannotBeWrittenStillGivesTheTree) {
  testing::TempDir dir;
  std::ofstream(dir / "file") << "not a directory";
  const Cache cache(dir / "file" / "cache");  // even root cannot create a directory under a file
  ASSERT_TRUE(cache.WriteProblem().has_value());
  EXPECT_NE(cache.WriteProblem()->find("cannot create the directory"), std::string::npos)
      << *cache.WriteProblem();
  const geometry::TriangleMesh mesh = objects::MakeObject("mug");
  CachedDecomposition result;
  ASSERT_NO_THROW(result = DecomposeCached(mesh, SmallConfig(), &cache));
  EXPECT_FALSE(result.from_cache);
  EXPECT_EQ(result.tree.leaves, SmallConfig().leaves);
  EXPECT_NE(result.store_error.find((dir / "file" / "cache").string()), std::string::npos)
      << result.store_error;
  // A writable cache stores it and says nothing.
  const Cache good(dir / "good");
  EXPECT_FALSE(good.WriteProblem().has_value());
  EXPECT_TRUE(DecomposeCached(mesh, SmallConfig(), &good).store_error.empty());
}

}  // namespace
}  // namespace dtgrasp::archive
