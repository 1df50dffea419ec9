#pragma once
// The decomposition of a mesh depends only on the mesh and the parameters, so it is
// cached on disk under a hash of both (the archive's DecompositionTree in a cache::Cache).

#include <string>

#include "cache/cache.h"
#include "geometry/triangle_mesh.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::cache {

/// The cache key of a mesh's decomposition: a hash of the mesh and of the parameters.
std::string DecompositionKey(const geometry::TriangleMesh& mesh, const superquadric::DecompositionConfig& config);

struct CachedDecomposition {
  superquadric::DecompositionTree tree;
  std::string key;        ///< DecompositionKey
  bool from_cache = false;
  /// Why the decomposition could not be stored in the cache (e.g. "cannot write
  /// '<file>': No space left on device"); empty when it was, or when nothing was to store.
  std::string store_error;
};

/// The mesh's decomposition from `cache` when present (and valid), else decomposed and
/// stored there. `cache` may be null (no caching). A cache that cannot be written is not
/// an error: the tree is returned with store_error set. Throws as
/// superquadric::DecomposeMesh.
CachedDecomposition DecomposeCached(const geometry::TriangleMesh& mesh, const superquadric::DecompositionConfig& config,
                                    const Cache* cache);

}  // namespace dtgrasp::cache
