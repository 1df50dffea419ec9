#pragma once
// Mesh files in and out, through assimp (every format it reads; export by extension).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::geometry {

enum class LengthUnit { kMetre, kCentimetre, kMillimetre, kInch };

/// "m", "cm", "mm", "in" -> unit; throws std::invalid_argument naming the value.
LengthUnit ParseLengthUnit(std::string_view text);
std::string_view ToString(LengthUnit unit);
/// Metres per one unit (e.g. 0.001 for kMillimetre).
double MetresPer(LengthUnit unit);

/// Scales dtgrasp refuses at load (after the unit conversion), m: no vertex coordinate may
/// exceed kMaxCoordinate in magnitude (10 km: beyond it a metre-sized hand pose is lost in
/// the float precision of the collision tests, and at 1e19 their products overflow), and
/// the object's largest extent must be at least kMinObjectSize (1 µm: below it areas and
/// the collision tests' products underflow).
inline constexpr double kMaxCoordinate = 1e4;
inline constexpr double kMinObjectSize = 1e-6;

struct LoadOptions {
  LengthUnit unit = LengthUnit::kMetre;  ///< unit of the file's coordinates
  /// Vertices closer than this fraction of the bounding-box diagonal are welded
  /// (scale-free; 1e-7 welds float round-off, keeps real features). Range [0, 1e-3].
  double weld_tolerance_relative = 1e-7;
};

/// What LoadMesh found and changed.
struct LoadReport {
  std::size_t meshes = 0;             ///< meshes in the scene, after node instancing
  std::size_t input_vertices = 0;
  std::size_t input_triangles = 0;
  std::size_t skipped_primitives = 0; ///< points and lines (not part of a surface)
  /// assimp's own warnings and errors while reading (e.g. a missing material).
  std::vector<std::string> importer_messages;
  CleanReport clean;
};

struct LoadedMesh {
  TriangleMesh mesh;
  LoadReport report;
};

/// Loads every mesh of the file's scene into one TriangleMesh, node transforms applied,
/// converted to metres, vertices welded, degenerate triangles dropped.
/// Throws MeshError: missing file, unreadable or unsupported format, empty scene, no
/// triangles, non-finite coordinates, an absurd scale (a coordinate beyond
/// ±kMaxCoordinate or a largest extent below kMinObjectSize, in metres), index out of
/// range, or a file the importer could only read by dropping geometry (e.g. an empty OBJ
/// face). Thread-safe (imports are
/// serialised: assimp reports problems through one global logger).
LoadedMesh LoadMesh(const std::filesystem::path& path, const LoadOptions& options = {});

/// A named, coloured mesh of a scene to export.
struct SceneMesh {
  std::string name;
  const TriangleMesh* mesh = nullptr;      ///< not owned; must outlive the call
  Eigen::Vector4d rgba{0.7, 0.7, 0.7, 1.0};  ///< base colour, each in [0, 1]
};

/// Extensions SaveMesh/SaveScene accept: stl (binary), ply (ASCII, 9 digits: exact for
/// floats; assimp 5.2 misreads some small binary PLY files), obj, glb, gltf, dae.
const std::vector<std::string>& ExportExtensions();

/// Writes the mesh with assimp's exporter, the format chosen by the file extension
/// (see ExportExtensions; assimp 5.2 cannot write OFF). Coordinates are written as
/// 32-bit floats (assimp's ai_real). Throws MeshError naming the extension or the file.
void SaveMesh(const TriangleMesh& mesh, const std::filesystem::path& path);

/// Writes several meshes as separate, coloured meshes of one scene (for glTF viewers).
void SaveScene(const std::vector<SceneMesh>& meshes, const std::filesystem::path& path);

}  // namespace dtgrasp::geometry
