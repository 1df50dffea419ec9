#pragma once
// What `dtgrasp inspect` reports about a mesh, and the warnings a user should see.

#include <optional>
#include <string>
#include <vector>

#include "geometry/mass_properties.h"
#include "geometry/mesh_io.h"
#include "geometry/topology.h"

namespace dtgrasp::geometry {

struct MeshSummary {
  std::string source;                 ///< file name (or object name)
  LengthUnit unit = LengthUnit::kMetre;  ///< unit the file was read in
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  Eigen::AlignedBox3d bounds;         ///< in O, metres
  Topology topology;
  MassProperties mass;
  LoadReport load;
  std::vector<std::string> warnings;  ///< plain sentences, most important first
};

/// Largest extent (metres) a hand-sized object plausibly has; beyond it inspect warns
/// that the file is probably in millimetres (or centimetres).
inline constexpr double kPlausibleMaxSize = 0.6;
/// Smallest largest-extent (metres) worth grasping with a hand; below it inspect warns.
inline constexpr double kPlausibleMinSize = 0.005;

/// The warning inspect (and plan) give for an object whose largest extent (m) is outside
/// [kPlausibleMinSize, kPlausibleMaxSize], with the --units that would fix a file read
/// in the wrong unit; nothing for a plausible size.
std::optional<std::string> SizeWarning(double largest_extent, LengthUnit unit);

/// Computes topology, mass properties and warnings (implausible size for a hand, open or
/// inconsistently oriented mesh, several components, inverted winding, dropped triangles).
MeshSummary Summarize(const LoadedMesh& loaded, const std::string& source, LengthUnit unit);

}  // namespace dtgrasp::geometry
