#pragma once
// OctoMap octrees in and out, checked: OctoMap's own readers trust their input (a corrupt
// stream makes them recurse without bound, read past the end, or build nodes below the
// tree's 16 levels), so every byte string is validated here before OctoMap parses it.
//
// Formats (OctoMap 1.9's own serialisation, which robots and octovis read and write):
// - binary (".bt", OcTree::writeBinary): a text header — the line
//   "# Octomap OcTree binary file", comment lines starting with '#', then "id OcTree",
//   "size N", "res R" in any order, then "data" — followed by the tree depth first: each
//   inner node two bytes, two bits per child (00 unknown, 01 occupied leaf, 10 free leaf,
//   11 inner node), then the inner children in child order. Occupied or free only.
// - full (".ot", OcTree::write): the header with the line "# Octomap OcTree file", then
//   per node depth first: its log-odds occupancy (float32) and one byte of child-exists
//   bits, then its children in child order.
// Only trees of id OcTree are read (not ColorOcTree, OcTreeStamped, ...). Headers are
// read and written here and only OctoMap's data readers and writers are used, so nothing
// is printed (Debian's liboctomap prints progress from readBinary, writeBinary, read).

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include <octomap/OcTree.h>

namespace dtgrasp::environment {

/// Bad environment input: unreadable file, a header or data that is not a valid octree of
/// id OcTree, an absurd resolution. The message names the source and what is wrong.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Resolutions accepted, metres: [1e-4, 1] (0.1 mm voxels to 1 m voxels).
inline constexpr double kMinResolution = 1e-4;
inline constexpr double kMaxResolution = 1.0;

/// Parses `bytes` in either format (told apart by the first line), validated first.
/// `what` names the source in messages (a file name, "Environment sample env-3").
/// Throws EnvironmentError.
std::unique_ptr<octomap::OcTree> ReadOctree(std::string_view bytes, const std::string& what);

/// Reads a .bt or .ot file (either format, whatever the extension). Throws
/// EnvironmentError (also for a missing or unreadable file).
std::unique_ptr<octomap::OcTree> LoadOctree(const std::filesystem::path& file);

/// The binary serialisation of `tree` (its maximum-likelihood occupancy: occupied or
/// free), as OcTree::writeBinary writes it. `tree` is not changed.
std::string BinaryBytes(const octomap::OcTree& tree);

/// Writes `tree` to `file`: binary for ".bt", full for ".ot". Throws EnvironmentError
/// for another extension or when the file cannot be written.
void SaveOctree(const octomap::OcTree& tree, const std::filesystem::path& file);

}  // namespace dtgrasp::environment
