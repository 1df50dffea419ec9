#include "cache/decomposition_cache.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "archive.pb.h"
#include "archive/tree.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"
#include "superquadric/small_config.h"

namespace dtgrasp::cache {
namespace {

using testing::SmallDecompositionConfig;

// The tree's archive form as bytes: equal bytes, equal trees (points, nodes, fits, stats).
std::string Bytes(const superquadric::DecompositionTree& tree) {
  return archive::ToProto(tree, "", SmallDecompositionConfig()).SerializeAsString();
}

TEST(DecompositionCacheTest, CacheHitGivesTheSameTreeAndParametersChangeTheKey) {
  testing::TempDir dir;
  const Cache cache(dir / "cache");
  const geometry::TriangleMesh mesh = objects::MakeObject("mug");
  auto config = SmallDecompositionConfig();
  const auto first = DecomposeCached(mesh, config, &cache);
  EXPECT_FALSE(first.from_cache);
  const auto second = DecomposeCached(mesh, config, &cache);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(first.key, second.key);
  // The hit is the fresh tree bit for bit: the poses too (the archive keeps each rotation
  // exactly, not only as a rounded quaternion), so a plan from the cache is the fresh plan.
  EXPECT_EQ(Bytes(first.tree), Bytes(second.tree));
  ASSERT_EQ(first.tree.nodes.size(), second.tree.nodes.size());
  for (std::size_t n = 0; n < first.tree.nodes.size(); ++n) {
    EXPECT_EQ(first.tree.nodes[n].superquadric.X_OS.matrix(), second.tree.nodes[n].superquadric.X_OS.matrix()) << n;
  }
  config.seed = 2;
  EXPECT_NE(DecompositionKey(mesh, config), first.key);
  config = SmallDecompositionConfig();
  config.leaves = 5;
  EXPECT_NE(DecompositionKey(mesh, config), first.key);
  EXPECT_FALSE(DecomposeCached(mesh, config, nullptr).from_cache);
}

// An unwritable cache used to fail the command after the decomposition was done: the
// tree is the result, the cache only a convenience.
TEST(DecompositionCacheTest, ACacheThatCannotBeWrittenStillGivesTheTree) {
  testing::TempDir dir;
  std::ofstream(dir / "file") << "not a directory";
  const Cache cache(dir / "file" / "cache");  // even root cannot create a directory under a file
  ASSERT_TRUE(cache.WriteProblem().has_value());
  EXPECT_NE(cache.WriteProblem()->find("cannot create the directory"), std::string::npos)
      << *cache.WriteProblem();
  const geometry::TriangleMesh mesh = objects::MakeObject("mug");
  CachedDecomposition result;
  ASSERT_NO_THROW(result = DecomposeCached(mesh, SmallDecompositionConfig(), &cache));
  EXPECT_FALSE(result.from_cache);
  EXPECT_EQ(result.tree.leaves, SmallDecompositionConfig().leaves);
  EXPECT_NE(result.store_error.find((dir / "file" / "cache").string()), std::string::npos)
      << result.store_error;
  // A writable cache stores it and says nothing.
  const Cache good(dir / "good");
  EXPECT_FALSE(good.WriteProblem().has_value());
  EXPECT_TRUE(DecomposeCached(mesh, SmallDecompositionConfig(), &good).store_error.empty());
}

}  // namespace
}  // namespace dtgrasp::cache
