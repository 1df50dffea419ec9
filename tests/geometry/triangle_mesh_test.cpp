#include "geometry/triangle_mesh.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/test_meshes.h"
#include "geometry/topology.h"

namespace dtgrasp::geometry {
namespace {

using testing::BoxMesh;

TEST(TriangleMeshTest, BoxIsWatertightAndOriented) {
  const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 2, 3});
  const Topology topo = AnalyzeTopology(box);
  EXPECT_TRUE(topo.Watertight());
  EXPECT_TRUE(topo.ConsistentlyOriented());
  EXPECT_EQ(topo.edges, 18u);
  EXPECT_EQ(topo.components, 1u);
  EXPECT_NEAR(box.SurfaceArea(), 2 * (1 * 2 + 2 * 3 + 1 * 3), 1e-12);
}

TEST(TriangleMeshTest, TopologyCountsBoundaryNonManifoldAndMisoriented) {
  TriangleMesh open = BoxMesh({0, 0, 0}, {1, 1, 1});
  open.triangles.pop_back();  // a hole: three edges now have one triangle
  Topology topo = AnalyzeTopology(open);
  EXPECT_EQ(topo.boundary_edges, 3u);
  EXPECT_FALSE(topo.Watertight());

  TriangleMesh flipped = BoxMesh({0, 0, 0}, {1, 1, 1});
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  topo = AnalyzeTopology(flipped);
  EXPECT_TRUE(topo.Watertight());
  EXPECT_EQ(topo.misoriented_edges, 3u);

  TriangleMesh fin = BoxMesh({0, 0, 0}, {1, 1, 1});
  fin.vertices.emplace_back(0.5, 0.5, 2.0);  // a fin on the edge (0,1): three triangles there
  fin.triangles.push_back({0, 1, 8});
  topo = AnalyzeTopology(fin);
  EXPECT_EQ(topo.non_manifold_edges, 1u);
  EXPECT_EQ(topo.boundary_edges, 2u);

  TriangleMesh two = BoxMesh({0, 0, 0}, {1, 1, 1});
  Append(two, BoxMesh({3, 0, 0}, {4, 1, 1}));
  EXPECT_EQ(AnalyzeTopology(two).components, 2u);
}

TEST(TriangleMeshTest, CleanWeldsDuplicatesAndDropsDegenerates) {
  // A box as an STL stores it: three fresh vertices per triangle.
  const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 1, 1});
  TriangleMesh soup;
  for (const Triangle& t : box.triangles) {
    const auto base = static_cast<std::uint32_t>(soup.vertices.size());
    for (std::uint32_t i : t) soup.vertices.push_back(box.vertices[i] + Eigen::Vector3d::Constant(1e-12));
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  soup.triangles.push_back({0, 0, 1});                     // repeated index
  soup.vertices.push_back(soup.vertices[0] * 0.5 + soup.vertices[1] * 0.5);  // collinear point
  soup.triangles.push_back({0, 1, static_cast<std::uint32_t>(soup.vertices.size() - 1)});
  soup.triangles.push_back(soup.triangles[3]);             // exact duplicate
  const CleanReport report = CleanMesh(soup, 1e-9);
  EXPECT_EQ(soup.vertices.size(), 8u);
  EXPECT_EQ(soup.triangles.size(), 12u);
  EXPECT_EQ(report.degenerate_dropped, 2u);
  EXPECT_EQ(report.duplicate_dropped, 1u);
  EXPECT_EQ(report.vertices_welded, 36u - 8u);
  EXPECT_EQ(report.unused_vertices_dropped, 1u);
  EXPECT_TRUE(AnalyzeTopology(soup).Watertight());
  EXPECT_TRUE(AnalyzeTopology(soup).ConsistentlyOriented());
}

TEST(TriangleMeshTest, CleanWithZeroToleranceWeldsOnlyExactCopies) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1e-15, 0, 0}, {-0.0, 0, 0}};
  m.triangles = {{0, 1, 2}, {3, 1, 2}, {4, 2, 1}};
  const CleanReport report = CleanMesh(m, 0.0);
  EXPECT_EQ(report.vertices_welded, 1u);  // -0.0 welds to 0.0, 1e-15 does not
  EXPECT_EQ(m.vertices.size(), 4u);
}

TEST(TriangleMeshTest, ValidateNamesTheBadValue) {
  TriangleMesh m = BoxMesh({0, 0, 0}, {1, 1, 1});
  m.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  DTGRASP_EXPECT_THROWS_MESSAGE(m.Validate("cube.obj"), MeshError, "cube.obj: vertex 3 has a non-finite");
  m = BoxMesh({0, 0, 0}, {1, 1, 1});
  m.triangles[5][2] = 99;
  DTGRASP_EXPECT_THROWS_MESSAGE(m.Validate("cube.obj"), MeshError, "triangle 5 refers to vertex 99");
}

TEST(TriangleMeshTest, MirrorTransformKeepsNormalsOutward) {
  TriangleMesh m = BoxMesh({0, 0, 0}, {1, 1, 1});
  Eigen::Affine3d mirror = Eigen::Affine3d::Identity();
  mirror.linear()(0, 0) = -1.0;
  const Eigen::Vector3d n0 = m.AreaNormal(0);
  const Eigen::Vector3d c0 = (m.vertices[m.triangles[0][0]] + m.vertices[m.triangles[0][1]] +
                              m.vertices[m.triangles[0][2]]) / 3.0 - Eigen::Vector3d(0.5, 0.5, 0.5);
  ASSERT_GT(n0.dot(c0), 0.0);
  Transform(m, mirror);
  const Eigen::Vector3d n1 = m.AreaNormal(0);
  const Eigen::Vector3d c1 = (m.vertices[m.triangles[0][0]] + m.vertices[m.triangles[0][1]] +
                              m.vertices[m.triangles[0][2]]) / 3.0 - Eigen::Vector3d(-0.5, 0.5, 0.5);
  EXPECT_GT(n1.dot(c1), 0.0);
  EXPECT_TRUE(AnalyzeTopology(m).ConsistentlyOriented());
}

}  // namespace
}  // namespace dtgrasp::geometry
