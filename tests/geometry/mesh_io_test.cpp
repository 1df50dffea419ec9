#include "geometry/mesh_io.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <set>

#include <gtest/gtest.h>

#include "fixture/fixture.h"
#include "geometry/mass_properties.h"
#include "geometry/summary.h"
#include "geometry/test_meshes.h"
#include "geometry/topology.h"
#include "objects/procedural.h"

namespace dtgrasp::geometry {
namespace {

namespace fs = std::filesystem;
using testing::AssimpModels;
using testing::TempDir;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST(MeshIoTest, EveryWellFormedTestModelLoadsOrFailsClearly) {
  ASSERT_TRUE(fs::is_directory(AssimpModels())) << "install assimp-testmodels (scripts/bootstrap)";
  int loaded = 0, refused = 0;
  std::set<std::string> loaded_names;
  for (const char* folder : {"OBJ", "STL", "PLY", "OFF"}) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(AssimpModels() / folder)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      const std::string ext = Lower(file.extension().string());
      if (ext != ".obj" && ext != ".stl" && ext != ".ply" && ext != ".off") continue;
      if (file.filename() == "invalid.off") continue;  // deliberately broken; see below
      try {
        const LoadedMesh m = LoadMesh(file);
        EXPECT_FALSE(m.mesh.triangles.empty()) << file;
        EXPECT_NO_THROW(m.mesh.Validate(file.string()));
        EXPECT_TRUE(m.mesh.Bounds().sizes().allFinite()) << file;
        const MeshSummary s = Summarize(m, file.string(), LengthUnit::kMetre);
        EXPECT_TRUE(std::isfinite(s.mass.volume) && s.mass.p_OCm.allFinite() && s.mass.I_Cm_unit.allFinite())
            << file;
        ++loaded;
        loaded_names.insert(file.filename().string());
        std::cout << "  loaded  " << file.filename().string() << ": " << m.mesh.triangles.size() << " triangles, "
                  << (s.topology.Watertight() ? "closed" : "open") << "\n";
      } catch (const MeshError& e) {
        ++refused;
        const std::string what = e.what();
        EXPECT_NE(what.find(file.string()), std::string::npos) << "error must name the file: " << what;
        EXPECT_GT(what.size(), file.string().size() + 10) << "error must say why: " << what;
        std::cout << "  refused " << what << "\n";
      }
    }
  }
  std::cout << loaded << " loaded, " << refused << " refused with a message\n";
  for (const char* must : {"WusonOBJ.obj", "Wuson.stl", "Wuson.ply", "Wuson.off", "spider.obj", "Spider_binary.stl",
                           "Spider_ascii.stl", "box.obj", "cube.ply", "cube_binary.ply", "Cube.off"}) {
    EXPECT_TRUE(loaded_names.count(must)) << must << " should load";
  }
  EXPECT_GE(loaded, 25);
}

TEST(MeshIoTest, EveryInvalidTestModelFailsClearly) {
  std::vector<fs::path> files{AssimpModels() / "OFF" / "invalid.off"};
  for (const auto& entry : fs::directory_iterator(AssimpModels() / "invalid")) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 10u);
  for (const fs::path& file : files) {
    try {
      LoadMesh(file);
      ADD_FAILURE() << file << " loaded but is invalid";
    } catch (const MeshError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      std::cout << "  refused " << e.what() << "\n";
    }
  }
}

TEST(MeshIoTest, TheSameObjectInFourFormatsLoadsTheSame) {
  // Wuson ships as OBJ, STL (unwelded triangle soup), PLY and OFF.
  const LoadedMesh ref = LoadMesh(AssimpModels() / "OFF" / "Wuson.off");
  const double ref_area = ref.mesh.SurfaceArea();
  for (const char* rel : {"OBJ/WusonOBJ.obj", "STL/Wuson.stl", "PLY/Wuson.ply"}) {
    const LoadedMesh m = LoadMesh(AssimpModels() / rel);
    EXPECT_EQ(m.mesh.triangles.size(), ref.mesh.triangles.size()) << rel;
    EXPECT_EQ(m.mesh.vertices.size(), ref.mesh.vertices.size()) << rel;
    EXPECT_NEAR(m.mesh.SurfaceArea(), ref_area, 1e-5 * ref_area) << rel;
    EXPECT_TRUE(m.mesh.Bounds().isApprox(ref.mesh.Bounds(), 1e-5)) << rel;
  }
  // Wuson is open (412 boundary edges) and wound inside out: it must be reported, so the
  // simulation flips it and contact normals point out of the object.
  EXPECT_TRUE(Summarize(ref, "Wuson.off", LengthUnit::kMetre).mass.inverted);
  // The STL stores three vertices per triangle; welding restores the shared ones.
  const LoadedMesh stl = LoadMesh(AssimpModels() / "STL" / "Wuson.stl");
  EXPECT_EQ(stl.report.input_vertices, 3 * stl.report.input_triangles);
  EXPECT_GT(stl.report.clean.vertices_welded, 0u);
}

TEST(MeshIoTest, SpecificBadInputsNameTheProblem) {
  TempDir dir;
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "nope.stl"), MeshError, "no such file");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir.path()), MeshError, "not a regular file");
  WriteText(dir / "empty.obj", "");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "empty.obj"), MeshError, "empty");
  WriteText(dir / "junk.xyz", "this is not a mesh\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "junk.xyz"), MeshError, "cannot read");
  WriteText(dir / "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "nan.obj"), MeshError, "non-finite coordinate");
  WriteText(dir / "inf.off", "OFF\n3 1 0\ninf 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "inf.off"), MeshError, "non-finite coordinate");
  WriteText(dir / "oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "oor.obj"), MeshError, "out of range");
  WriteText(dir / "oor.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "oor.ply"), MeshError, "out of range");
  WriteText(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\np 2\np 3\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "points.obj"), MeshError, "no triangles");
  WriteText(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(dir / "flat.obj"), MeshError, "degenerate");
}

TEST(MeshIoTest, DegenerateTrianglesAreDroppedAndCounted) {
  TempDir dir;
  WriteText(dir / "d.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 2 0 0\n"
            "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 1 2 5\nf 2 2 3\n");
  const LoadedMesh m = LoadMesh(dir / "d.obj");
  EXPECT_EQ(m.mesh.triangles.size(), 4u);
  EXPECT_EQ(m.report.clean.degenerate_dropped, 2u);
  EXPECT_TRUE(AnalyzeTopology(m.mesh).Watertight());
}

TEST(MeshIoTest, NodeTransformsAreAppliedAndAllMeshesMerged) {
  // A glTF scene: one triangle mesh used by two nodes, one translated by (10, 0, 0) and
  // one scaled by 2 under a parent translated by (0, 5, 0).
  TempDir dir;
  // positions (0,0,0) (1,0,0) (0,1,0) as float32, then indices 0 1 2 as uint16 (+2 pad)
  const std::string buffer_b64 = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA=";
  const std::string gltf = R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0, "translation": [10, 0, 0]},
              {"translation": [0, 5, 0], "children": [2]},
              {"mesh": 0, "scale": [2, 2, 2]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,)" + buffer_b64 + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]
  })";
  WriteText(dir / "two.gltf", gltf);
  const LoadedMesh m = LoadMesh(dir / "two.gltf");
  ASSERT_EQ(m.mesh.triangles.size(), 2u);
  EXPECT_EQ(m.report.meshes, 2u);
  const Eigen::AlignedBox3d box = m.mesh.Bounds();
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(11, 7, 0)));
  std::set<std::array<double, 3>> corners;
  for (const auto& v : m.mesh.vertices) corners.insert({v.x(), v.y(), v.z()});
  EXPECT_TRUE(corners.count({10, 0, 0}) && corners.count({11, 0, 0}) && corners.count({10, 1, 0}));
  EXPECT_TRUE(corners.count({0, 5, 0}) && corners.count({2, 5, 0}) && corners.count({0, 7, 0}));
}

TEST(MeshIoTest, MillimetreFileWithUnitsMmGivesTheSameResults) {
  TempDir dir;
  const TriangleMesh sphere = objects::MakeObject("mug");
  TriangleMesh in_mm = sphere;
  Transform(in_mm, Eigen::Affine3d(Eigen::Scaling(1000.0)));
  SaveMesh(sphere, dir / "m.ply");
  SaveMesh(in_mm, dir / "mm.ply");
  const LoadedMesh a = LoadMesh(dir / "m.ply");
  LoadOptions mm;
  mm.unit = LengthUnit::kMillimetre;
  const LoadedMesh b = LoadMesh(dir / "mm.ply", mm);
  ASSERT_EQ(a.mesh.triangles, b.mesh.triangles);
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  // Both files store 32-bit floats, so the coordinates agree to float precision.
  for (std::size_t i = 0; i < a.mesh.vertices.size(); ++i) {
    ASSERT_TRUE(a.mesh.vertices[i].isApprox(b.mesh.vertices[i], 2e-7)) << i;
  }
  const MeshSummary sa = Summarize(a, "m", LengthUnit::kMetre), sb = Summarize(b, "mm", LengthUnit::kMillimetre);
  EXPECT_NEAR(sa.mass.volume, sb.mass.volume, 1e-6 * sa.mass.volume);
  EXPECT_TRUE(sa.mass.p_OCm.isApprox(sb.mass.p_OCm, 1e-6));
  EXPECT_TRUE(sa.mass.I_Cm_unit.isApprox(sb.mass.I_Cm_unit, 1e-6));
  EXPECT_NEAR(sa.mass.max_radius, sb.mass.max_radius, 1e-6 * sa.mass.max_radius);
  EXPECT_EQ(sa.topology.Watertight(), sb.topology.Watertight());
  EXPECT_TRUE(sa.warnings.empty()) << sa.warnings.front();
  // Read as metres, the millimetre file is a 100 m mug: inspect says so.
  const MeshSummary wrong = Summarize(LoadMesh(dir / "mm.ply"), "mm.ply", LengthUnit::kMetre);
  ASSERT_FALSE(wrong.warnings.empty());
  EXPECT_NE(wrong.warnings.front().find("--units mm"), std::string::npos) << wrong.warnings.front();
}

TEST(MeshIoTest, UnitsScaleAtTheEdge) {
  EXPECT_EQ(ParseLengthUnit("mm"), LengthUnit::kMillimetre);
  EXPECT_DOUBLE_EQ(MetresPer(LengthUnit::kInch), 0.0254);
  EXPECT_DOUBLE_EQ(MetresPer(LengthUnit::kCentimetre), 0.01);
  DTGRASP_EXPECT_THROWS_MESSAGE(ParseLengthUnit("furlong"), std::invalid_argument, "furlong");
  const LoadedMesh in = LoadMesh(AssimpModels() / "OBJ" / "box.obj", {LengthUnit::kInch});
  EXPECT_NEAR(in.mesh.Bounds().sizes().x(), 0.0254, 1e-9);
}

// A box at 1e30 m (or 1e-8 m) is no object to grasp, and the collision tests (OPCODE,
// single precision) overflow or underflow on it: a hand pose inside it came out "missed".
TEST(MeshIoTest, AbsurdScalesAreRefusedAtLoad) {
  TempDir dir;
  const auto write = [&](const std::string& name, double scale, const Eigen::Vector3d& at) {
    const fs::path file = dir / name;
    SaveMesh(testing::BoxMesh(at * scale, (at + Eigen::Vector3d(0.06, 0.09, 0.14)) * scale), file);
    return file;
  };
  const fs::path huge = write("huge.ply", 1e30, Eigen::Vector3d(-0.03, -0.045, -0.07));
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(huge), MeshError, huge.string() + ": a vertex is at (");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(huge), MeshError, "beyond 10000 m are an absurd scale");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(huge, {LengthUnit::kMillimetre}), MeshError, "absurd scale");
  // 140 km in metres, but 140 m in millimetres: the message says so, and the unit fixes it.
  const fs::path in_mm = write("in_mm.ply", 1e6, Eigen::Vector3d(-0.03, -0.045, -0.07));
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(in_mm), MeshError, "use --units mm");
  EXPECT_NEAR(LoadMesh(in_mm, {LengthUnit::kMillimetre}).mesh.Bounds().sizes().z(), 140.0, 1e-3);
  // A small object far from the origin is as lost as a large one.
  const fs::path far = write("far.ply", 1.0, Eigen::Vector3d(2e4, 0.0, 0.0));
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(far), MeshError, "absurd scale");
  // Just inside the limit loads.
  const fs::path edge = write("edge.ply", 1.0, Eigen::Vector3d(kMaxCoordinate - 1.0, 0.0, 0.0));
  EXPECT_NO_THROW(LoadMesh(edge));
  const fs::path tiny = write("tiny.ply", 1e-7, Eigen::Vector3d(-0.03, -0.045, -0.07));
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(tiny), MeshError, tiny.string() + ": the object is ");
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(tiny), MeshError, "below 1e-06 m is an absurd scale");
  const fs::path micro = write("micro.ply", 1e-4, Eigen::Vector3d(-0.03, -0.045, -0.07));  // 14 µm in m
  EXPECT_NO_THROW(LoadMesh(micro));
  DTGRASP_EXPECT_THROWS_MESSAGE(LoadMesh(micro, {LengthUnit::kMillimetre}), MeshError, "use --units m");
}

TEST(MeshIoTest, SaveAndLoadRoundTripEveryExportFormat) {
  TempDir dir;
  const TriangleMesh box = testing::BoxMesh({0.01, 0.02, 0.03}, {0.05, 0.07, 0.13});
  for (const std::string& ext : ExportExtensions()) {
    const fs::path file = dir / ("box." + ext);
    SaveMesh(box, file);
    const LoadedMesh m = LoadMesh(file);
    EXPECT_EQ(m.mesh.triangles.size(), 12u) << ext;
    EXPECT_EQ(m.mesh.vertices.size(), 8u) << ext;
    EXPECT_TRUE(AnalyzeTopology(m.mesh).Watertight()) << ext;
    const MassProperties mp = ComputeMassProperties(m.mesh, AnalyzeTopology(m.mesh));
    EXPECT_NEAR(mp.volume, 0.04 * 0.05 * 0.1, 1e-9) << ext;
    EXPECT_FALSE(mp.inverted) << ext << ": winding must survive the round trip";
  }
  DTGRASP_EXPECT_THROWS_MESSAGE(SaveMesh(box, dir / "box.off"), MeshError, "cannot write '.off'");
  DTGRASP_EXPECT_THROWS_MESSAGE(SaveMesh(box, dir / "no" / "such" / "dir.stl"), MeshError, "cannot write");
}

}  // namespace
}  // namespace dtgrasp::geometry
