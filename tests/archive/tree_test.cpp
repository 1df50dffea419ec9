#include "archive/tree.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "archive/archive.h"
#include "fixture/fixture.h"
#include "objects/procedural.h"
#include "superquadric/small_config.h"

namespace dtgrasp::archive {
namespace {

using testing::SmallDecompositionConfig;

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

std::string Params(const superquadric::DecompositionConfig& config) { return ToProto(config).SerializeAsString(); }

TEST(TreeArchiveTest, ProtoAndJsonRoundTrip) {
  const geometry::TriangleMesh mesh = objects::MakeObject("l_bracket");
  const auto config = SmallDecompositionConfig();
  const auto tree = superquadric::DecomposeMesh(mesh, config);
  const DecompositionTree proto = ToProto(tree, "0123456789abcdef0123456789abcdef", config);
  EXPECT_EQ(proto.nodes_size(), 2 * config.leaves - 1);
  EXPECT_EQ(proto.mesh_hash(), "0123456789abcdef0123456789abcdef");
  ExpectSameTree(tree, FromProto(proto));
  DecompositionTree parsed;
  FromJson(ToJson(proto), &parsed);
  ExpectSameTree(tree, FromProto(parsed));
  // Every parameter survives the archive: the read-back config serialises to the same
  // bytes, and changing any nested fit setting changes them.
  const auto back = FromProto(proto.params());
  EXPECT_EQ(Params(back), Params(config));
  auto changed = config;
  changed.node_fit.max_iterations += 1;
  EXPECT_NE(Params(changed), Params(config));
  changed = config;
  changed.fit.rms_tolerance *= 2;
  EXPECT_NE(Params(changed), Params(config));
  changed = config;
  changed.max_node_fit_points += 1;
  EXPECT_NE(Params(changed), Params(config));
}

TEST(TreeArchiveTest, MalformedTreesAreRejected) {
  const geometry::TriangleMesh mesh = objects::MakeObject("box");
  const auto config = SmallDecompositionConfig();
  DecompositionTree proto = ToProto(superquadric::DecomposeMesh(mesh, config), "0123456789abcdef0123456789abcdef", config);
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

}  // namespace
}  // namespace dtgrasp::archive
