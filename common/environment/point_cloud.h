#pragma once
// Point clouds of sensor scans read from files, for InsertPoints.
//
// Formats: ".xyz" (text: one point "x y z" per line, extra columns ignored, blank lines
// and lines starting with '#' skipped) and ".ply" (ascii, binary_little_endian or
// binary_big_endian; the x, y, z properties of element "vertex", of any scalar type;
// elements before "vertex" must have no list properties). Coordinates in the file's
// unit, converted to metres by `metres_per_unit`.

#include <filesystem>
#include <vector>

#include <Eigen/Core>

namespace dtgrasp::environment {

/// Points at most read from one file.
inline constexpr std::size_t kMaxPoints = 50'000'000;

/// The points of `file`, in metres. Throws EnvironmentError naming the file and line or
/// element: unknown extension, unreadable file, malformed header or number, a non-finite
/// coordinate, no points, more than kMaxPoints, a file shorter than its header says.
std::vector<Eigen::Vector3d> ReadPointCloud(const std::filesystem::path& file, double metres_per_unit = 1.0);

}  // namespace dtgrasp::environment
