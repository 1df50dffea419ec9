#include "archive/archive.h"

#include <gtest/gtest.h>
#include <google/protobuf/util/message_differencer.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "archive.pb.h"

namespace dtgrasp::archive {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::MessageDifferencer;

void Set(Vector3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

// A summary of a 0.1 x 0.2 x 0.3 m box with every field set to something non-default.
MeshSummary BoxSummary() {
  MeshSummary s;
  s.set_source("/tmp/box.stl");
  s.set_file_units("mm");
  s.set_vertex_count(8);
  s.set_triangle_count(12);
  Set(s.mutable_bounds_min(), -0.05, -0.1, -0.15);
  Set(s.mutable_bounds_max(), 0.05, 0.1, 0.15);
  Set(s.mutable_size(), 0.1, 0.2, 0.3);
  s.set_volume(0.006);
  s.set_surface_area(0.22);
  Set(s.mutable_center_of_mass(), 1e-17, -2.5e-18, 0.1 / 3.0);
  const double m = 0.006;  // mass at unit density
  const double ixx = m / 12 * (0.2 * 0.2 + 0.3 * 0.3), iyy = m / 12 * (0.1 * 0.1 + 0.3 * 0.3),
               izz = m / 12 * (0.1 * 0.1 + 0.2 * 0.2);
  for (double v : {ixx, 0.0, 0.0, 0.0, iyy, 0.0, 0.0, 0.0, izz}) s.add_inertia_unit_density(v);
  s.set_max_radius(0.18708286933869708);
  s.set_mass_model("solid");
  s.set_watertight(true);
  s.set_boundary_edges(1);
  s.set_non_manifold_edges(2);
  s.set_misoriented_edges(3);
  s.set_components(4);
  s.set_welded_vertices(16);
  s.set_degenerate_triangles_dropped(5);
  s.set_skipped_primitives(6);
  s.add_warnings("3 point primitives skipped");
  s.add_warnings("unicode: µ, ε");
  return s;
}

class ArchiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dtgrasp_archive_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
};

TEST_F(ArchiveTest, BinaryRoundTripIsEqual) {
  const MeshSummary written = BoxSummary();
  const fs::path path = dir_ / "summary.pb";
  WriteBinary(path, written);
  EXPECT_TRUE(fs::exists(path));
  // No temporary left behind next to the file.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);

  MeshSummary read;
  read.set_source("stale contents are replaced");
  ReadBinary(path, &read);
  EXPECT_TRUE(MessageDifferencer::Equals(written, read)) << read.DebugString();
}

TEST_F(ArchiveTest, WriteBinaryReplacesAnExistingFile) {
  const fs::path path = dir_ / "summary.pb";
  MeshSummary first;
  first.set_source("first");
  WriteBinary(path, first);
  const MeshSummary second = BoxSummary();
  WriteBinary(path, second);
  MeshSummary read;
  ReadBinary(path, &read);
  EXPECT_TRUE(MessageDifferencer::Equals(second, read));
}

TEST_F(ArchiveTest, JsonRoundTripIsEqual) {
  const MeshSummary written = BoxSummary();
  const std::string json = ToJson(written);
  MeshSummary read;
  FromJson(json, &read);
  EXPECT_TRUE(MessageDifferencer::Equals(written, read)) << json;
}

TEST_F(ArchiveTest, JsonUsesProtoNamesAndPrintsEveryPrimitiveField) {
  MeshSummary s;
  s.set_source("x.obj");
  const std::string json = ToJson(s);
  // Proto field names, not lowerCamelCase.
  EXPECT_NE(json.find("\"vertex_count\": 0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"degenerate_triangles_dropped\": 0"), std::string::npos) << json;
  EXPECT_EQ(json.find("vertexCount"), std::string::npos) << json;
  // Zero, false and empty primitives are printed too.
  EXPECT_NE(json.find("\"watertight\": false"), std::string::npos) << json;
  EXPECT_NE(json.find("\"mass_model\": \"\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"volume\": 0"), std::string::npos) << json;
  // Pretty-printed: one field per line.
  EXPECT_NE(json.find("{\n"), std::string::npos) << json;
  // Counts are JSON numbers (uint32), not strings as 64-bit integers would be.
  EXPECT_EQ(json.find("\"vertex_count\": \""), std::string::npos) << json;
}

TEST_F(ArchiveTest, FromJsonRejectsAnUnknownFieldNamingIt) {
  MeshSummary s;
  try {
    FromJson(R"({"vertex_cuont": 3})", &s);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dtgrasp.archive.MeshSummary"), std::string::npos) << what;
    EXPECT_NE(what.find("vertex_cuont"), std::string::npos) << what;
  }
}

TEST_F(ArchiveTest, FromJsonRejectsMalformedJson) {
  MeshSummary s;
  EXPECT_THROW(FromJson("{\"source\": ", &s), std::runtime_error);
}

TEST_F(ArchiveTest, ReadBinaryOfAMissingFileNamesIt) {
  const fs::path path = dir_ / "does_not_exist.pb";
  MeshSummary s;
  try {
    ReadBinary(path, &s);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

TEST_F(ArchiveTest, ReadBinaryOfGarbageNamesTheFileAndType) {
  const fs::path path = dir_ / "garbage.pb";
  {
    std::ofstream out(path, std::ios::binary);
    out << "\xff\xff\xff\xff not a protobuf";
  }
  MeshSummary s;
  try {
    ReadBinary(path, &s);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("not a valid dtgrasp.archive.MeshSummary"), std::string::npos) << what;
  }
}

TEST_F(ArchiveTest, ReadBinaryOfADirectoryNamesIt) {
  MeshSummary s;
  try {
    ReadBinary(dir_, &s);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
  }
}

TEST_F(ArchiveTest, WriteBinaryIntoAMissingDirectoryNamesTheFile) {
  const fs::path path = dir_ / "no" / "such" / "dir" / "summary.pb";
  try {
    WriteBinary(path, BoxSummary());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

TEST_F(ArchiveTest, MakeWritableDirectoryCreatesOrSaysWhyNot) {
  const std::filesystem::path nested = dir_ / "a" / "b";
  EXPECT_FALSE(MakeWritableDirectory(nested).has_value());
  EXPECT_TRUE(std::filesystem::is_directory(nested));
  EXPECT_TRUE(std::filesystem::is_empty(nested));           // the probe file is gone
  EXPECT_FALSE(MakeWritableDirectory(nested).has_value());  // existing is fine
  std::ofstream(dir_ / "file") << "x";
  const auto under_file = MakeWritableDirectory(dir_ / "file" / "out");
  ASSERT_TRUE(under_file.has_value());
  EXPECT_NE(under_file->find("'" + (dir_ / "file" / "out").string() + "': cannot create the directory: "),
            std::string::npos)
      << *under_file;
  const auto is_file = MakeWritableDirectory(dir_ / "file");
  ASSERT_TRUE(is_file.has_value());
  EXPECT_NE(is_file->find((dir_ / "file").string()), std::string::npos) << *is_file;
}

}  // namespace
}  // namespace dtgrasp::archive
