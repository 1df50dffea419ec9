#pragma once
// A content-addressed cache of protobuf messages on disk (e.g. the decomposition of a
// mesh, which depends only on the mesh and the parameters).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "geometry/triangle_mesh.h"

namespace google::protobuf {
class Message;
}

namespace dtgrasp::cache {

/// 128-bit content hash (two independent 64-bit FNV-1a streams) as 32 hex digits.
class ContentHasher {
 public:
  ContentHasher& Add(std::string_view bytes);
  ContentHasher& Add(double value);          ///< by its bit pattern (+0 and −0 differ)
  ContentHasher& Add(std::uint64_t value);
  ContentHasher& Add(const geometry::TriangleMesh& mesh);  ///< vertices and triangles
  std::string Hex() const;

 private:
  std::uint64_t a_ = 0xcbf29ce484222325ULL;  // FNV-1a 64 offset basis
  std::uint64_t b_ = 0x84222325cbf29ce4ULL;  // a second, independent stream
};

/// The hash of a mesh alone: its identity in archives ("input hash").
std::string MeshHash(const geometry::TriangleMesh& mesh);

/// The default cache directory: $DTGRASP_CACHE_DIR, else $XDG_CACHE_HOME/dtgrasp, else
/// $HOME/.cache/dtgrasp, else ./.dtgrasp-cache.
std::filesystem::path DefaultCacheDir();

/// Files `<dir>/<kind>/<key>.pb`. Writes are atomic (temporary file + rename), so
/// concurrent writers of the same key are harmless; an unreadable entry is a miss.
class Cache {
 public:
  explicit Cache(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// Fills *message and returns true when the entry exists and parses.
  bool Load(std::string_view kind, std::string_view key, google::protobuf::Message* message) const;
  /// Stores the message; throws std::runtime_error naming the file when it cannot.
  void Store(std::string_view kind, std::string_view key, const google::protobuf::Message& message) const;
  std::filesystem::path PathOf(std::string_view kind, std::string_view key) const;
  const std::filesystem::path& dir() const { return dir_; }
  /// Creates the cache directory when missing; returns why entries cannot be stored in
  /// it (MakeWritableDirectory), nothing when they can.
  std::optional<std::string> WriteProblem() const;

 private:
  std::filesystem::path dir_;
};

}  // namespace dtgrasp::cache
