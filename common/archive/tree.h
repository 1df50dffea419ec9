#pragma once
// The decomposition tree in the archive schema, and its cache: the decomposition of a
// mesh depends only on the mesh and the parameters, so it is keyed by a hash of both.

#include <string>

#include "archive.pb.h"
#include "archive/cache.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::archive {

void ToProto(const superquadric::Superquadric& sq, Superquadric* out);
/// Throws std::invalid_argument for a malformed superquadric (superquadric::Validate).
superquadric::Superquadric FromProto(const Superquadric& sq);

DecompositionParams ToProto(const superquadric::DecompositionConfig& config);
superquadric::DecompositionConfig FromProto(const DecompositionParams& params);

DecompositionTree ToProto(const superquadric::DecompositionTree& tree, const std::string& mesh_hash,
                          const superquadric::DecompositionConfig& config);
/// Throws std::invalid_argument for a malformed tree (DecompositionTree::Validate).
superquadric::DecompositionTree FromProto(const DecompositionTree& tree);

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

}  // namespace dtgrasp::archive
