#include "objects/procedural.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geometry/mass_properties.h"
#include "geometry/topology.h"

namespace dtgrasp::objects {
namespace {

using geometry::TriangleMesh;
using ::testing::HasSubstr;

constexpr double kPi = 3.141592653589793238462643383280;

// Each default object is built once per test binary.
const TriangleMesh& Object(const std::string& name) {
  static std::map<std::string, TriangleMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, MakeObject(name)).first;
  return it->second;
}

// V - E + F: 2 for a sphere-like closed surface, 0 for a torus-like one.
long EulerCharacteristic(const TriangleMesh& mesh) {
  const geometry::Topology topo = geometry::AnalyzeTopology(mesh);
  return static_cast<long>(mesh.vertices.size()) - static_cast<long>(topo.edges) +
         static_cast<long>(mesh.triangles.size());
}

// Segment pq crosses triangle abc strictly inside both. Orientation tests; a segment
// (nearly) in the triangle's plane counts as not crossing, so coplanar overlaps are not
// found, but no rounding noise is reported either.
bool SegmentCrossesTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const auto orient = [](const Eigen::Vector3d& w, const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                         const Eigen::Vector3d& z) { return (x - w).cross(y - w).dot(z - w); };
  const double scale = std::max({(q - p).norm(), (b - a).norm(), (c - a).norm(), (c - b).norm()});
  const double eps = 1e-9 * scale * scale * scale;
  const double op = orient(a, b, c, p), oq = orient(a, b, c, q);
  if (!((op > eps && oq < -eps) || (op < -eps && oq > eps))) return false;
  const double s0 = orient(p, q, a, b), s1 = orient(p, q, b, c), s2 = orient(p, q, c, a);
  return (s0 > eps && s1 > eps && s2 > eps) || (s0 < -eps && s1 < -eps && s2 < -eps);
}

bool SegmentHitsMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  for (const auto& t : mesh.triangles) {
    if (SegmentCrossesTriangle(p, q, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]])) return true;
  }
  return false;
}

// Pairs of triangles without a common vertex where an edge of one crosses the other
// (pairs near each other found through a uniform grid; a pair may count more than once).
std::size_t SelfIntersections(const TriangleMesh& mesh) {
  double edge = 0.0;
  for (const auto& t : mesh.triangles) edge += (mesh.vertices[t[0]] - mesh.vertices[t[1]]).norm();
  const double cell = 2.0 * edge / static_cast<double>(mesh.triangles.size());
  const Eigen::Vector3d lo = mesh.Bounds().min();
  struct Key {
    long x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(k.x * 73856093L ^ k.y * 19349663L ^ k.z * 83492791L);
    }
  };
  std::unordered_map<Key, std::vector<std::uint32_t>, Hash> grid;
  for (std::uint32_t i = 0; i < mesh.triangles.size(); ++i) {
    Eigen::AlignedBox3d box;
    for (auto v : mesh.triangles[i]) box.extend(mesh.vertices[v]);
    const Eigen::Vector3d a = ((box.min() - lo) / cell).array().floor(), b = ((box.max() - lo) / cell).array().floor();
    for (long x = static_cast<long>(a.x()); x <= static_cast<long>(b.x()); ++x)
      for (long y = static_cast<long>(a.y()); y <= static_cast<long>(b.y()); ++y)
        for (long z = static_cast<long>(a.z()); z <= static_cast<long>(b.z()); ++z) grid[{x, y, z}].push_back(i);
  }
  const auto crosses = [&](const geometry::Triangle& s, const geometry::Triangle& t) {
    for (int k = 0; k < 3; ++k) {
      if (SegmentCrossesTriangle(mesh.vertices[s[k]], mesh.vertices[s[(k + 1) % 3]], mesh.vertices[t[0]],
                                 mesh.vertices[t[1]], mesh.vertices[t[2]])) {
        return true;
      }
    }
    return false;
  };
  std::size_t found = 0;
  for (const auto& [key, tris] : grid) {
    for (std::size_t i = 0; i < tris.size(); ++i) {
      for (std::size_t j = i + 1; j < tris.size(); ++j) {
        const auto& s = mesh.triangles[tris[i]];
        const auto& t = mesh.triangles[tris[j]];
        bool shared = false;
        for (auto a : s)
          for (auto b : t) shared = shared || a == b;
        if (!shared && (crosses(s, t) || crosses(t, s))) ++found;
      }
    }
  }
  return found;
}

double MinAngleDeg(const TriangleMesh& mesh) {
  double worst = 180.0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = mesh.vertices[t[(k + 1) % 3]] - mesh.vertices[t[k]];
      const Eigen::Vector3d v = mesh.vertices[t[(k + 2) % 3]] - mesh.vertices[t[k]];
      worst = std::min(worst, std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / kPi);
    }
  }
  return worst;
}

geometry::MassProperties Mass(const TriangleMesh& mesh) {
  return geometry::ComputeMassProperties(mesh, geometry::AnalyzeTopology(mesh));
}

void ExpectMatches(const geometry::MassProperties& got, const AnalyticMassProperties& want, double size,
                   double tolerance) {
  EXPECT_NEAR(got.volume, want.volume, tolerance * want.volume);
  EXPECT_LE((got.p_OCm - want.p_OCm).norm(), tolerance * size) << got.p_OCm.transpose();
  const double scale = want.I_Cm_unit.norm();
  EXPECT_LE((got.I_Cm_unit - want.I_Cm_unit).cwiseAbs().maxCoeff(), tolerance * scale)
      << "got\n" << got.I_Cm_unit << "\nwant\n" << want.I_Cm_unit;
}

TEST(ProceduralTest, NamesAreTheDocumentedList) {
  EXPECT_EQ(ObjectNames(), (std::vector<std::string>{"box", "sphere", "cylinder", "superquadric", "glass", "bottle",
                                                     "flask", "hourglass", "mug", "dumbbell", "l_bracket"}));
}

TEST(ProceduralTest, EveryObjectIsAClosedOrientedConnectedSolid) {
  for (const std::string& name : ObjectNames()) {
    SCOPED_TRACE(name);
    const TriangleMesh& mesh = Object(name);
    EXPECT_NO_THROW(mesh.Validate(name));
    const geometry::Topology topo = geometry::AnalyzeTopology(mesh);
    EXPECT_TRUE(topo.Watertight()) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                                   << " non-manifold edges";
    EXPECT_TRUE(topo.ConsistentlyOriented()) << topo.misoriented_edges << " misoriented edges";
    EXPECT_EQ(topo.components, 1u);
    EXPECT_EQ(EulerCharacteristic(mesh), name == "mug" ? 0 : 2);
    const geometry::MassProperties mp = geometry::ComputeMassProperties(mesh, topo);
    EXPECT_EQ(mp.model, geometry::MassProperties::Model::kSolid);
    EXPECT_FALSE(mp.inverted) << "inward-facing winding";
    EXPECT_GT(mp.volume, 0.0);
  }
}

TEST(ProceduralTest, EveryObjectIsSizedLikeARealObject) {
  for (const std::string& name : ObjectNames()) {
    SCOPED_TRACE(name);
    const TriangleMesh& mesh = Object(name);
    const Eigen::Vector3d size = mesh.Bounds().sizes();
    EXPECT_GE(size.maxCoeff(), 0.05);
    EXPECT_LE(size.maxCoeff(), 0.25);
    EXPECT_GE(mesh.triangles.size(), 1000u);
    EXPECT_LE(mesh.triangles.size(), 40000u);
  }
}

TEST(ProceduralTest, EveryObjectIsCleanAndFreeOfSelfIntersections) {
  for (const std::string& name : ObjectNames()) {
    SCOPED_TRACE(name);
    TriangleMesh mesh = Object(name);
    const std::size_t vertices = mesh.vertices.size(), triangles = mesh.triangles.size();
    const geometry::CleanReport report = geometry::CleanMesh(mesh, 1e-7);
    EXPECT_EQ(report.vertices_welded, 0u);
    EXPECT_EQ(report.degenerate_dropped, 0u);
    EXPECT_EQ(report.duplicate_dropped, 0u);
    EXPECT_EQ(report.unused_vertices_dropped, 0u);
    EXPECT_EQ(mesh.vertices.size(), vertices);
    EXPECT_EQ(mesh.triangles.size(), triangles);
    EXPECT_GT(MinAngleDeg(mesh), 4.0) << "sliver triangles";
    EXPECT_EQ(SelfIntersections(mesh), 0u);
  }
}

TEST(ProceduralTest, ObjectsAreDeterministic) {
  for (const std::string& name : ObjectNames()) {
    SCOPED_TRACE(name);
    const TriangleMesh again = MakeObject(name);
    const TriangleMesh& first = Object(name);
    EXPECT_TRUE(again.vertices == first.vertices);
    EXPECT_TRUE(again.triangles == first.triangles);
  }
}

TEST(ProceduralTest, UnknownNameThrowsNamingIt) {
  try {
    MakeObject("teapot");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("teapot"));
    EXPECT_THAT(e.what(), HasSubstr("l_bracket"));  // lists the known names
  }
  EXPECT_THROW(ReferenceMassProperties("teapot"), std::invalid_argument);
}

TEST(ProceduralTest, BadDimensionsThrowNamingTheParameter) {
  const auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_THAT(message([] { MakeBox(-0.1, 0.1, 0.1); }), HasSubstr("sx"));
  EXPECT_THAT(message([] { MakeCylinder(0.03, 0.1, 100); }), HasSubstr("segments"));
  EXPECT_THAT(message([] { MakeSuperquadric(0.03, 0.03, 0.03, 3.0, 1.0); }), HasSubstr("e1"));
  EXPECT_THAT(message([] { MakeDumbbell(0.035, 0.034); }), HasSubstr("bar_radius"));
  EXPECT_THAT(message([] { MakeLBracket(0.1, 0.08, 0.09); }), HasSubstr("thickness"));
  MugParams mug;
  mug.handle_bend_radius = 0.005;
  EXPECT_THAT(message([&] { MakeMug(mug); }), HasSubstr("handle_bend_radius"));
  EXPECT_THAT(message([] { MakeRevolution({{0.0, 0.0}, {0.02, 0.0}, {0.02, 0.05}}); }), HasSubstr("axis"));
}

TEST(ProceduralTest, BoxSphereCylinderSuperquadricMatchAnalyticMassProperties) {
  for (const std::string name : {"box", "sphere", "cylinder", "superquadric"}) {
    SCOPED_TRACE(name);
    const std::optional<AnalyticMassProperties> want = ReferenceMassProperties(name);
    ASSERT_TRUE(want.has_value());
    const TriangleMesh& mesh = Object(name);
    ExpectMatches(Mass(mesh), *want, mesh.Bounds().sizes().maxCoeff(), 1e-3);
    // The documented deviations (procedural.h): box exact, sphere and cylinder within
    // 3e-4 in volume and 5e-4 in inertia, superquadric within 4.5e-4 and 7.5e-4.
    const geometry::MassProperties got = Mass(mesh);
    const bool sq = name == std::string("superquadric");
    EXPECT_NEAR(got.volume, want->volume, (sq ? 4.5e-4 : 3e-4) * want->volume);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got.I_Cm_unit(i, i), want->I_Cm_unit(i, i), (sq ? 7.5e-4 : 5e-4) * want->I_Cm_unit(i, i));
    }
  }
  for (const std::string name : {"glass", "bottle", "flask", "hourglass", "mug", "dumbbell", "l_bracket"}) {
    EXPECT_FALSE(ReferenceMassProperties(name).has_value()) << name;
  }
}

TEST(ProceduralTest, ExplicitPrimitivesMatchTheirAnalyticValues) {
  ExpectMatches(Mass(MakeBox(0.05, 0.11, 0.07, 3)), BoxMassProperties(0.05, 0.11, 0.07), 0.11, 1e-12);
  ExpectMatches(Mass(MakeCylinder(0.02, 0.2, 256)), CylinderMassProperties(0.02, 0.2), 0.2, 1e-3);
  // The icosphere at 5 subdivisions is inscribed: -5.4e-4 in volume, -9.0e-4 in inertia.
  const geometry::MassProperties ico = Mass(MakeSphere(0.04, 5));
  const AnalyticMassProperties ball = SphereMassProperties(0.04);
  EXPECT_NEAR(ico.volume / ball.volume - 1.0, -5.4e-4, 0.1e-4);
  EXPECT_NEAR(ico.I_Cm_unit(0, 0) / ball.I_Cm_unit(0, 0) - 1.0, -9.0e-4, 0.2e-4);
}

TEST(ProceduralTest, SuperquadricVolumeMatchesClosedForm) {
  // 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2), written out here independently.
  const auto closed_form = [](double a1, double a2, double a3, double e1, double e2) {
    return 2.0 * a1 * a2 * a3 * e1 * e2 * std::beta(e1 / 2.0 + 1.0, e1) * std::beta(e2 / 2.0, e2 / 2.0);
  };
  EXPECT_NEAR(SuperquadricMassProperties(0.03, 0.03, 0.03, 1.0, 1.0).volume, SphereMassProperties(0.03).volume,
              1e-15);
  const AnalyticMassProperties ellipsoid = SuperquadricMassProperties(0.02, 0.03, 0.05, 1.0, 1.0);
  EXPECT_NEAR(ellipsoid.I_Cm_unit(0, 0), ellipsoid.volume * (0.03 * 0.03 + 0.05 * 0.05) / 5.0, 1e-15);
  EXPECT_NEAR(ellipsoid.I_Cm_unit(2, 2), ellipsoid.volume * (0.02 * 0.02 + 0.03 * 0.03) / 5.0, 1e-15);
  struct Case {
    double a1, a2, a3, e1, e2;
  };
  for (const Case& c : {Case{0.03, 0.04, 0.05, 0.5, 1.0}, Case{0.04, 0.03, 0.05, 0.3, 0.7},
                        Case{0.05, 0.04, 0.03, 1.5, 0.4}}) {
    SCOPED_TRACE(testing::Message() << c.a1 << " " << c.a2 << " " << c.a3 << " " << c.e1 << " " << c.e2);
    const TriangleMesh mesh = MakeSuperquadric(c.a1, c.a2, c.a3, c.e1, c.e2);
    const geometry::MassProperties got = Mass(mesh);
    EXPECT_NEAR(got.volume, closed_form(c.a1, c.a2, c.a3, c.e1, c.e2),
                1e-3 * closed_form(c.a1, c.a2, c.a3, c.e1, c.e2));
    ExpectMatches(got, SuperquadricMassProperties(c.a1, c.a2, c.a3, c.e1, c.e2), 0.1, 1e-3);
    EXPECT_TRUE(geometry::AnalyzeTopology(mesh).Watertight());
  }
}

TEST(ProceduralTest, MugHandleIsALoopAFingerFitsThrough) {
  const TriangleMesh& mug = Object("mug");
  EXPECT_EQ(EulerCharacteristic(mug), 0);  // genus 1: the cup and the handle are one surface
  const MugParams params;
  const Eigen::Vector2d opening = params.HandleOpeningSize();
  EXPECT_GE(opening.minCoeff(), 0.02);
  // Segments along y through a 2 cm circle about the opening's centre miss the mesh...
  const Eigen::Vector3d centre = params.HandleOpeningCentre();
  for (int i = 0; i < 16; ++i) {
    const double a = 2.0 * kPi * i / 16;
    const Eigen::Vector3d p = centre + 0.0099 * Eigen::Vector3d(std::cos(a), 0.0, std::sin(a));
    EXPECT_FALSE(SegmentHitsMesh(mug, p - 0.2 * Eigen::Vector3d::UnitY(), p + 0.2 * Eigen::Vector3d::UnitY()))
        << "direction " << i;
  }
  // ...while the handle's material around it is there: hit from the opening outwards
  // (off the planes x-z and z = handle_z, which hold mesh edges).
  const Eigen::Vector3d off = centre + Eigen::Vector3d(0.0007, 0.0011, 0.0009);
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1)}) {
    EXPECT_TRUE(SegmentHitsMesh(mug, off, off + 0.05 * dir)) << dir.transpose();
  }
  // Handle on +x: the mug reaches past the cup there only.
  const Eigen::AlignedBox3d box = mug.Bounds();
  EXPECT_NEAR(box.min().x(), -params.outer_radius, 1e-9);
  EXPECT_GT(box.max().x(), params.outer_radius + 0.03);
}

TEST(ProceduralTest, DumbbellIsOneSurfaceOfGenusZero) {
  const TriangleMesh& dumbbell = Object("dumbbell");
  EXPECT_EQ(EulerCharacteristic(dumbbell), 2);
  EXPECT_EQ(geometry::AnalyzeTopology(dumbbell).components, 1u);
  // Union of two balls and a bar: volume below the sum of the three, above the balls.
  const double ball = 4.0 / 3.0 * kPi * std::pow(0.035, 3);
  const double volume = Mass(dumbbell).volume;
  EXPECT_GT(volume, 2.0 * ball * 0.99);
  EXPECT_LT(volume, 2.0 * ball + kPi * 0.0125 * 0.0125 * 0.13);
}

TEST(ProceduralTest, ParametricMakersStayClosedSolidsAwayFromTheDefaults) {
  MugParams big_mug;
  big_mug.outer_radius = 0.05;
  big_mug.height = 0.12;
  big_mug.handle_z = 0.06;
  big_mug.handle_bend_radius = 0.025;
  big_mug.segments = 128;
  big_mug.handle_segments = 16;
  MugParams thin_handle;
  thin_handle.handle_thickness = 0.005;
  thin_handle.handle_width = 0.007;
  thin_handle.handle_reach = 0.004;
  thin_handle.segments = 64;
  const std::vector<std::pair<std::string, TriangleMesh>> meshes = {
      {"box 1 cell", MakeBox(0.05, 0.1, 0.2, 1)},
      {"icosphere s=3", MakeSphere(0.05, 3)},
      {"geodesic f=7", MakeGeodesicSphere(0.05, 7)},
      {"short cylinder", MakeCylinder(0.05, 0.01, 64)},
      {"superquadric 0.1", MakeSuperquadric(0.03, 0.04, 0.05, 0.1, 0.1, 64)},
      {"superquadric 2", MakeSuperquadric(0.03, 0.04, 0.05, 2.0, 2.0, 64)},
      {"wide glass", MakeGlass(0.04, 0.03, 0.08, 0.004, 0.01, 64)},
      {"short bottle", MakeBottle(0.03, 0.12, 0.01, 48)},
      {"flask", MakeFlask(0.05, 0.1, 0.01, 64)},
      {"hourglass", MakeHourglass(0.03, 0.01, 0.08, 48)},
      {"long dumbbell", MakeDumbbell(0.03, 0.02, 0.25, 64)},
      {"big mug", MakeMug(big_mug)},
      {"thin handle", MakeMug(thin_handle)},
      {"thin bracket", MakeLBracket(0.1, 0.1, 0.003, 0.03, 0.005)},
  };
  for (const auto& [what, mesh] : meshes) {
    SCOPED_TRACE(what);
    const geometry::Topology topo = geometry::AnalyzeTopology(mesh);
    EXPECT_TRUE(topo.Watertight());
    EXPECT_TRUE(topo.ConsistentlyOriented());
    EXPECT_EQ(topo.components, 1u);
    EXPECT_EQ(EulerCharacteristic(mesh), what.find("mug") != std::string::npos ||
                                                 what.find("handle") != std::string::npos
                                             ? 0
                                             : 2);
    const geometry::MassProperties mp = geometry::ComputeMassProperties(mesh, topo);
    EXPECT_GT(mp.volume, 0.0);
    EXPECT_FALSE(mp.inverted);
    TriangleMesh copy = mesh;
    const geometry::CleanReport report = geometry::CleanMesh(copy, 1e-7);
    EXPECT_EQ(report.vertices_welded + report.degenerate_dropped + report.duplicate_dropped +
                  report.unused_vertices_dropped,
              0u);
    EXPECT_EQ(SelfIntersections(mesh), 0u);
  }
}

TEST(ProceduralTest, RevolutionAcceptsEitherProfileDirection) {
  const std::vector<Eigen::Vector2d> cone = {{0.0, 0.0}, {0.01, 0.0}, {0.02, 0.0}, {0.03, 0.0}, {0.015, 0.05}, {0.0, 0.1}};
  const std::vector<Eigen::Vector2d> reversed(cone.rbegin(), cone.rend());
  const TriangleMesh a = MakeRevolution(cone, 64), b = MakeRevolution(reversed, 64);
  EXPECT_GT(Mass(a).volume, 0.0);
  EXPECT_FALSE(Mass(a).inverted);
  EXPECT_FALSE(Mass(b).inverted);
  EXPECT_NEAR(Mass(a).volume, Mass(b).volume, 1e-12);
  EXPECT_TRUE(geometry::AnalyzeTopology(a).Watertight());
}

}  // namespace
}  // namespace dtgrasp::objects
