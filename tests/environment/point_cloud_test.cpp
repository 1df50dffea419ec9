// Point clouds from .xyz and .ply files (ascii and both binary byte orders), and the
// errors for files that are not point clouds.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "environment/octree_io.h"
#include "environment/point_cloud.h"
#include "fixture/fixture.h"

namespace dtgrasp::environment {
namespace {

const std::vector<Eigen::Vector3d> kPoints = {{0.1, 0.2, 0.3}, {-1.5, 0.0, 2.25}, {0.0, -0.125, 0.5}};

void Write(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out << bytes;
}

template <class T>
std::string Bytes(T value, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big_endian == (std::endian::native == std::endian::little)) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  return std::string(b, sizeof(T));
}

void ExpectPoints(const std::vector<Eigen::Vector3d>& got, double scale = 1.0) {
  ASSERT_EQ(got.size(), kPoints.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i].isApprox(kPoints[i] * scale, 1e-7)) << i;
}

TEST(ReadPointCloud, Xyz) {
  const testing::TempDir dir;
  Write(dir / "scan.xyz", "# a scan\n0.1 0.2 0.3 255 0 0\n\n-1.5 0 2.25\n0 -0.125 0.5\n");
  ExpectPoints(ReadPointCloud(dir / "scan.xyz"));
  ExpectPoints(ReadPointCloud(dir / "scan.xyz", 0.001), 0.001);
}

TEST(ReadPointCloud, PlyAsciiAndBinary) {
  const testing::TempDir dir;
  std::string ascii = "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty float x\nproperty float y\n"
                      "property float z\nproperty uchar red\nelement face 0\nproperty list uchar int vertex_indices\n"
                      "end_header\n";
  for (const auto& p : kPoints) ascii += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + " 7\n";
  Write(dir / "a.ply", ascii);
  ExpectPoints(ReadPointCloud(dir / "a.ply"));
  for (const bool big : {false, true}) {
    std::string bin = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 3\nproperty uchar red\nproperty double x\nproperty double y\n"
                      "property float z\nend_header\n";
    for (const auto& p : kPoints) {
      bin += Bytes<std::uint8_t>(9, big) + Bytes(p.x(), big) + Bytes(p.y(), big) + Bytes(static_cast<float>(p.z()), big);
    }
    Write(dir / "b.ply", bin);
    ExpectPoints(ReadPointCloud(dir / "b.ply"));
    // A NaN coordinate.
    std::string nan = bin;
    nan.replace(nan.size() - 4, 4, Bytes(std::nanf(""), big));
    Write(dir / "n.ply", nan);
    EXPECT_THROW(ReadPointCloud(dir / "n.ply"), EnvironmentError);
    // Truncated: the last vertex cut short.
    Write(dir / "t.ply", bin.substr(0, bin.size() - 3));
    EXPECT_THROW(ReadPointCloud(dir / "t.ply"), EnvironmentError);
  }
}

void ExpectRefused(const std::filesystem::path& file, const std::string& says) {
  try {
    ReadPointCloud(file);
    ADD_FAILURE() << file << " accepted; expected \"" << says << "\"";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
  }
}

TEST(ReadPointCloud, RefusesWhatIsNotAPointCloud) {
  const testing::TempDir dir;
  Write(dir / "empty.xyz", "# nothing\n");
  ExpectRefused(dir / "empty.xyz", "no points");
  Write(dir / "two.xyz", "1 2\n");
  ExpectRefused(dir / "two.xyz", "line 1: not three numbers");
  Write(dir / "nan.xyz", "1 2 3\nnan 0 0\n");
  ExpectRefused(dir / "nan.xyz", "line 2: not three numbers");  // iostreams read no "nan"
  Write(dir / "scan.pcd", "VERSION .7\n");
  ExpectRefused(dir / "scan.pcd", ".xyz or .ply");
  ExpectRefused(dir / "missing.xyz", "cannot open");
  Write(dir / "stl.ply", "solid x\n");
  ExpectRefused(dir / "stl.ply", "not a PLY file");
  Write(dir / "noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float u\nend_header\n1\n");
  ExpectRefused(dir / "noxyz.ply", "no x, y and z");
  Write(dir / "short.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n");
  ExpectRefused(dir / "short.ply", "ends after 1 of its vertices");
  Write(dir / "fmt.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n");
  ExpectRefused(dir / "fmt.ply", "unknown format");
  EXPECT_THROW(ReadPointCloud(dir / "two.xyz", 0.0), EnvironmentError);
}

}  // namespace
}  // namespace dtgrasp::environment
