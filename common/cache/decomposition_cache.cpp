#include "cache/decomposition_cache.h"

#include <stdexcept>
#include <string_view>

#include "archive.pb.h"
#include "archive/tree.h"

namespace dtgrasp::cache {

// Bumped whenever the decomposition algorithm changes what it computes for the same mesh
// and parameters, so that caches never serve a tree of an older algorithm (v4: every
// merge pair fitted, no pruning; flat parts have their own fit status; v5: rotations
// stored exactly, so a cached tree is the fresh one bit for bit).
constexpr const char* kDecompositionVersion = "decomposition/v5";

std::string DecompositionKey(const geometry::TriangleMesh& mesh, const superquadric::DecompositionConfig& config) {
  std::string params;
  archive::ToProto(config).SerializeToString(&params);  // proto3 scalars: deterministic bytes
  return ContentHasher().Add(std::string_view(kDecompositionVersion)).Add(mesh).Add(params).Hex();
}

CachedDecomposition DecomposeCached(const geometry::TriangleMesh& mesh, const superquadric::DecompositionConfig& config,
                                    const Cache* cache) {
  CachedDecomposition out;
  out.key = DecompositionKey(mesh, config);
  if (cache != nullptr) {
    archive::DecompositionTree stored;
    if (cache->Load("decomposition", out.key, &stored)) {
      try {
        out.tree = archive::FromProto(stored);
        out.from_cache = true;
        return out;
      } catch (const std::invalid_argument&) {
        // a malformed entry is a miss; it is overwritten below
      }
    }
  }
  out.tree = superquadric::DecomposeMesh(mesh, config);
  if (cache != nullptr) {
    try {
      cache->Store("decomposition", out.key, archive::ToProto(out.tree, MeshHash(mesh), config));
    } catch (const std::runtime_error& e) {  // Store's "cannot write" / "cannot create"
      out.store_error = e.what();
    }
  }
  return out;
}

}  // namespace dtgrasp::cache
