#include "cache/cache.h"

#include <cstdlib>
#include <cstring>
#include <system_error>

#include "archive/archive.h"

namespace dtgrasp::cache {

namespace {
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;
}

ContentHasher& ContentHasher::Add(std::string_view bytes) {
  for (unsigned char c : bytes) {
    a_ = (a_ ^ c) * kFnvPrime;
    b_ = (b_ ^ static_cast<unsigned char>(c ^ 0x5a)) * kFnvPrime;
    b_ ^= b_ >> 29;  // extra mixing keeps the two streams independent
  }
  return *this;
}

ContentHasher& ContentHasher::Add(std::uint64_t value) {
  char bytes[8];
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<char>((value >> (8 * i)) & 0xff);  // little endian always
  return Add(std::string_view(bytes, 8));
}

ContentHasher& ContentHasher::Add(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return Add(bits);
}

ContentHasher& ContentHasher::Add(const geometry::TriangleMesh& mesh) {
  Add(static_cast<std::uint64_t>(mesh.vertices.size()));
  for (const auto& v : mesh.vertices) Add(v.x()).Add(v.y()).Add(v.z());
  Add(static_cast<std::uint64_t>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles)
    for (std::uint32_t i : t) Add(static_cast<std::uint64_t>(i));
  return *this;
}

std::string ContentHasher::Hex() const {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (std::uint64_t word : {a_, b_})
    for (int i = 15; i >= 0; --i) out += kDigits[(word >> (4 * i)) & 0xf];
  return out;
}

std::string MeshHash(const geometry::TriangleMesh& mesh) { return ContentHasher().Add(mesh).Hex(); }

std::filesystem::path DefaultCacheDir() {
  if (const char* d = std::getenv("DTGRASP_CACHE_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') return std::filesystem::path(x) / "dtgrasp";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') return std::filesystem::path(h) / ".cache" / "dtgrasp";
  return ".dtgrasp-cache";
}

std::filesystem::path Cache::PathOf(std::string_view kind, std::string_view key) const {
  return dir_ / std::string(kind) / (std::string(key) + ".pb");
}

bool Cache::Load(std::string_view kind, std::string_view key, google::protobuf::Message* message) const {
  const auto path = PathOf(kind, key);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  try {
    archive::ReadBinary(path, message);
    return true;
  } catch (const std::exception&) {
    return false;  // a damaged entry is a miss; Store overwrites it
  }
}

std::optional<std::string> Cache::WriteProblem() const { return archive::MakeWritableDirectory(dir_); }

void Cache::Store(std::string_view kind, std::string_view key, const google::protobuf::Message& message) const {
  const auto path = PathOf(kind, key);
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw std::runtime_error(path.parent_path().string() + ": cannot create cache directory: " + ec.message());
  archive::WriteBinary(path, message);
}

}  // namespace dtgrasp::cache
