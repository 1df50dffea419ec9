#pragma once
// The tree family (idl/tree.idl): a job's decomposition tree. Conventions:
// messages/messages.h.

#include <cstdint>
#include <string>
#include <vector>

#include "dtgrasp.h"
#include "messages/messages.h"
#include "superquadric/decomposition.h"

namespace dtgrasp::messages {

struct TreeMessage {
  std::string job_id;
  std::string mesh_hash;  ///< cache::MeshHash of the job's mesh
  bool from_cache = false;
  superquadric::DecompositionTree tree;
  double decompose_seconds = 0.0;
};

/// A DecompositionTree sample borrowing copies of the tree's points, nodes and indices.
/// Throws std::length_error for a string or sequence over its bound.
class TreeOut {
 public:
  explicit TreeOut(const TreeMessage& message);
  TreeOut(const TreeOut&) = delete;
  TreeOut& operator=(const TreeOut&) = delete;
  const dtgrasp_msg_DecompositionTree& sample() const { return sample_; }

 private:
  std::vector<double> points_;
  std::vector<dtgrasp_msg_DecompositionNode> nodes_;
  std::vector<std::vector<std::uint32_t>> indices_;
  dtgrasp_msg_DecompositionTree sample_{};
};

/// Throws BadSample: an empty job_id, a non-finite value, a bad pose or superquadric, an
/// enum out of range, a tree that fails DecompositionTree::Validate (the message quotes
/// Validate's).
TreeMessage DecodeTree(const dtgrasp_msg_DecompositionTree& sample);

}  // namespace dtgrasp::messages
