#include "messages/tree.h"

#include "messages/internal.h"
#include "transport/sequence.h"

namespace dtgrasp::messages {

using internal::At;
using internal::Finite;
using transport::Borrow;

TreeOut::TreeOut(const TreeMessage& m) {
  const superquadric::DecompositionTree& tree = m.tree;
  points_.reserve(3 * tree.points.size());
  for (const Eigen::Vector3d& p : tree.points) points_.insert(points_.end(), {p.x(), p.y(), p.z()});
  indices_.reserve(tree.nodes.size());
  nodes_.resize(tree.nodes.size());
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const superquadric::DecompositionNode& n = tree.nodes[i];
    dtgrasp_msg_DecompositionNode& out = nodes_[i];
    out.id = static_cast<std::uint16_t>(n.id);
    out.parent = static_cast<std::int16_t>(n.parent);
    out.children[0] = static_cast<std::int16_t>(n.children[0]);
    out.children[1] = static_cast<std::int16_t>(n.children[1]);
    out.level = static_cast<std::uint16_t>(n.level);
    internal::SetVec3(n.superquadric.a, out.superquadric.a);
    out.superquadric.e1 = n.superquadric.e1;
    out.superquadric.e2 = n.superquadric.e2;
    internal::Encode(n.superquadric.X_OS, &out.superquadric.X_OS);
    out.fit_error = n.fit_error;
    out.rms_distance = n.rms_distance;
    out.fit_status = static_cast<dtgrasp_msg_FitStatus>(n.fit_status);
    indices_.push_back(n.point_indices);
    out.point_indices = Borrow<dds_sequence_unsigned_long>(indices_.back());
  }
  transport::SetString(sample_.job_id, m.job_id, "DecompositionTree.job_id");
  transport::SetString(sample_.mesh_hash, m.mesh_hash, "DecompositionTree.mesh_hash");
  sample_.from_cache = m.from_cache;
  sample_.leaves = static_cast<std::uint16_t>(tree.leaves);
  sample_.object_diagonal = tree.object_diagonal;
  sample_.points = Borrow<dds_sequence_double>(points_);
  sample_.nodes = Borrow<dds_sequence_dtgrasp_msg_DecompositionNode>(nodes_);
  sample_.split_parts = static_cast<std::uint32_t>(tree.stats.split_parts);
  sample_.extra_splits = static_cast<std::uint32_t>(tree.stats.extra_splits);
  sample_.fits = static_cast<std::uint32_t>(tree.stats.fits);
  sample_.fit_iterations = tree.stats.fit_iterations;
  sample_.fit_points = tree.stats.fit_points;
  sample_.decompose_seconds = m.decompose_seconds;
}

TreeMessage DecodeTree(const dtgrasp_msg_DecompositionTree& s) {
  const std::string kTree = "DecompositionTree";
  TreeMessage m;
  m.job_id = internal::String(s.job_id, kTree + ".job_id", true);
  m.mesh_hash = internal::String(s.mesh_hash, kTree + ".mesh_hash", false);
  m.from_cache = s.from_cache;
  superquadric::DecompositionTree& tree = m.tree;
  tree.leaves = static_cast<int>(internal::InRange(s.leaves, math::kLeavesRange, kTree + ".leaves"));
  tree.object_diagonal = Finite(s.object_diagonal, kTree + ".object_diagonal");
  if (s.points._length % 3 != 0) internal::Bad(kTree + ".points length", s.points._length, "is not a multiple of 3");
  tree.points.resize(s.points._length / 3);
  for (std::uint32_t i = 0; i < s.points._length; ++i) {
    tree.points[i / 3][i % 3] = Finite(s.points._buffer[i], At(kTree + ".points", i));
  }
  for (std::uint32_t i = 0; i < s.nodes._length; ++i) {
    const dtgrasp_msg_DecompositionNode& n = s.nodes._buffer[i];
    const std::string field = At(kTree + ".nodes", i);
    superquadric::DecompositionNode node;
    node.id = n.id;
    node.parent = n.parent;
    node.children = {n.children[0], n.children[1]};
    node.level = n.level;
    node.superquadric.a = internal::Vec3(n.superquadric.a, field + ".superquadric.a");
    node.superquadric.e1 = Finite(n.superquadric.e1, field + ".superquadric.e1");
    node.superquadric.e2 = Finite(n.superquadric.e2, field + ".superquadric.e2");
    node.superquadric.X_OS = internal::Decode(n.superquadric.X_OS, field + ".superquadric.X_OS");
    try {
      node.superquadric.Validate();
    } catch (const std::invalid_argument& e) {
      throw BadSample(field + ".superquadric: " + e.what());
    }
    node.fit_error = Finite(n.fit_error, field + ".fit_error");
    node.rms_distance = Finite(n.rms_distance, field + ".rms_distance");
    node.fit_status = internal::Enum<superquadric::FitStatus>(n.fit_status, 3, field + ".fit_status");
    node.point_indices = transport::ToVector(n.point_indices);
    for (std::size_t k = 0; k < node.point_indices.size(); ++k) {
      if (node.point_indices[k] >= tree.points.size()) {
        internal::Bad(At(field + ".point_indices", k), node.point_indices[k],
                      "is out of range for " + std::to_string(tree.points.size()) + " points");
      }
    }
    tree.nodes.push_back(std::move(node));
  }
  tree.stats.split_parts = s.split_parts;
  tree.stats.extra_splits = s.extra_splits;
  tree.stats.fits = s.fits;
  tree.stats.fit_iterations = s.fit_iterations;
  tree.stats.fit_points = s.fit_points;
  try {
    tree.Validate();
  } catch (const std::invalid_argument& e) {
    throw BadSample(kTree + ": " + e.what());
  }
  m.decompose_seconds = Finite(s.decompose_seconds, kTree + ".decompose_seconds");
  return m;
}

}  // namespace dtgrasp::messages
