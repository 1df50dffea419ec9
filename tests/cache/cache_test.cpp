#include "cache/cache.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "archive.pb.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"

namespace dtgrasp::cache {
namespace {

TEST(CacheTest, MeshHashIsStableAndSensitive) {
  const geometry::TriangleMesh a = objects::MakeObject("mug");
  geometry::TriangleMesh b = objects::MakeObject("mug");
  EXPECT_EQ(MeshHash(a), MeshHash(b));
  EXPECT_EQ(MeshHash(a).size(), 32u);
  b.vertices[100].x() = std::nextafter(b.vertices[100].x(), 1.0);  // one ulp
  EXPECT_NE(MeshHash(a), MeshHash(b));
  geometry::TriangleMesh c = a;
  std::swap(c.triangles[0][1], c.triangles[0][2]);  // winding matters
  EXPECT_NE(MeshHash(a), MeshHash(c));
  EXPECT_NE(ContentHasher().Add(1.0).Hex(), ContentHasher().Add(std::uint64_t{1}).Hex());
  // The first stream is standard FNV-1a 64 (value checked with an independent Python
  // implementation); pinning it keeps cache keys stable across platforms and releases.
  EXPECT_EQ(ContentHasher().Add(std::string_view("dtgrasp")).Hex().substr(0, 16), "a00bfc9d6277a0c4");
}

TEST(CacheTest, StoreLoadAndDamagedEntries) {
  testing::TempDir dir;
  const Cache cache(dir / "cache");
  archive::MeshSummary in, out;
  in.set_source("x.stl");
  in.set_volume(0.25);
  EXPECT_FALSE(cache.Load("summary", "k1", &out));
  cache.Store("summary", "k1", in);
  ASSERT_TRUE(cache.Load("summary", "k1", &out));
  EXPECT_EQ(out.source(), "x.stl");
  EXPECT_EQ(out.volume(), 0.25);
  std::ofstream(cache.PathOf("summary", "k1"), std::ios::trunc) << "garbage that is not a protobuf \xff\xff\xff";
  EXPECT_FALSE(cache.Load("summary", "k1", &out));
  cache.Store("summary", "k1", in);  // overwrites the damaged entry
  EXPECT_TRUE(cache.Load("summary", "k1", &out));
}

}  // namespace
}  // namespace dtgrasp::cache
