#pragma once
// The decomposition tree in the archive schema (its cache: cache/decomposition_cache.h).

#include <string>

#include "archive.pb.h"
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

}  // namespace dtgrasp::archive
