#include "archive/tree.h"

#include <cmath>
#include <stdexcept>

#include "archive/convert.h"

namespace dtgrasp::archive {

void ToProto(const superquadric::Superquadric& sq, Superquadric* out) {
  ToProto(sq.a, out->mutable_semi_axes());
  out->set_e1(sq.e1);
  out->set_e2(sq.e2);
  ToProto(sq.X_OS, out->mutable_x_os());
}

superquadric::Superquadric FromProto(const Superquadric& sq) {
  superquadric::Superquadric out;
  out.a = FromProto(sq.semi_axes());
  out.e1 = sq.e1();
  out.e2 = sq.e2();
  out.X_OS = FromProto(sq.x_os());
  out.Validate();
  return out;
}

namespace {

const char* FitStatusName(superquadric::FitStatus status) {
  switch (status) {
    case superquadric::FitStatus::kConverged: return "converged";
    case superquadric::FitStatus::kIterationLimit: return "iteration_limit";
    case superquadric::FitStatus::kFlat: return "flat";
  }
  return "unknown";
}

void ToProto(const superquadric::FitConfig& c, FitParams* p) {
  p->set_max_iterations(static_cast<std::uint32_t>(c.max_iterations));
  p->set_function_tolerance(c.function_tolerance);
  p->set_step_tolerance(c.step_tolerance);
  p->set_rms_tolerance(c.rms_tolerance);
  p->set_initial_damping(c.initial_damping);
  p->set_try_all_axes(c.try_all_axes);
  p->set_screening_iterations(static_cast<std::uint32_t>(c.screening_iterations));
}

superquadric::FitConfig FromProto(const FitParams& p) {
  superquadric::FitConfig c;
  c.max_iterations = static_cast<int>(p.max_iterations());
  c.function_tolerance = p.function_tolerance();
  c.step_tolerance = p.step_tolerance();
  c.rms_tolerance = p.rms_tolerance();
  c.initial_damping = p.initial_damping();
  c.try_all_axes = p.try_all_axes();
  c.screening_iterations = static_cast<int>(p.screening_iterations());
  return c;
}

}  // namespace

DecompositionParams ToProto(const superquadric::DecompositionConfig& c) {
  DecompositionParams p;
  p.set_leaves(static_cast<std::uint32_t>(c.leaves));
  p.set_neighbours(static_cast<std::uint32_t>(c.neighbours));
  p.set_split_threshold(c.split_threshold);
  p.set_min_part_points(static_cast<std::uint32_t>(c.min_part_points));
  p.set_max_fit_points(static_cast<std::uint32_t>(c.max_fit_points));
  p.set_sample_points(static_cast<std::uint32_t>(c.sample_points));
  p.set_seed(c.seed);
  ToProto(c.fit, p.mutable_fit());
  ToProto(c.node_fit, p.mutable_node_fit());
  p.set_max_node_fit_points(static_cast<std::uint32_t>(c.max_node_fit_points));
  return p;
}

superquadric::DecompositionConfig FromProto(const DecompositionParams& p) {
  superquadric::DecompositionConfig c;
  c.leaves = static_cast<int>(p.leaves());
  c.neighbours = static_cast<int>(p.neighbours());
  c.split_threshold = p.split_threshold();
  c.min_part_points = p.min_part_points();
  c.max_fit_points = p.max_fit_points();
  c.sample_points = p.sample_points();
  c.seed = p.seed();
  c.fit = FromProto(p.fit());
  c.node_fit = FromProto(p.node_fit());
  c.max_node_fit_points = p.max_node_fit_points();
  c.Validate();
  return c;
}

DecompositionTree ToProto(const superquadric::DecompositionTree& tree, const std::string& mesh_hash,
                          const superquadric::DecompositionConfig& config) {
  DecompositionTree out;
  out.set_mesh_hash(mesh_hash);
  *out.mutable_params() = ToProto(config);
  out.set_leaves(static_cast<std::uint32_t>(tree.leaves));
  out.set_object_diagonal(tree.object_diagonal);
  out.mutable_points()->Reserve(static_cast<int>(3 * tree.points.size()));
  for (const auto& p : tree.points) {
    out.add_points(p.x());
    out.add_points(p.y());
    out.add_points(p.z());
  }
  for (const auto& n : tree.nodes) {
    TreeNode* node = out.add_nodes();
    node->set_id(static_cast<std::uint32_t>(n.id));
    node->set_parent(n.parent);
    if (!n.IsLeaf()) {
      node->add_children(n.children[0]);
      node->add_children(n.children[1]);
    }
    node->set_level(static_cast<std::uint32_t>(n.level));
    ToProto(n.superquadric, node->mutable_superquadric());
    node->set_fit_error(n.fit_error);
    node->set_rms_distance(n.rms_distance);
    node->set_fit_status(FitStatusName(n.fit_status));
    node->set_point_count(static_cast<std::uint32_t>(n.point_indices.size()));
    node->mutable_point_indices()->Add(n.point_indices.begin(), n.point_indices.end());
  }
  out.set_split_parts(static_cast<std::uint32_t>(tree.stats.split_parts));
  out.set_extra_splits(static_cast<std::uint32_t>(tree.stats.extra_splits));
  out.set_fits(static_cast<std::uint32_t>(tree.stats.fits));
  out.set_fit_iterations(tree.stats.fit_iterations);
  out.set_fit_points(tree.stats.fit_points);
  return out;
}

superquadric::DecompositionTree FromProto(const DecompositionTree& in) {
  superquadric::DecompositionTree tree;
  if (in.points_size() % 3 != 0) throw std::invalid_argument("tree: point coordinates not a multiple of 3");
  for (double c : in.points())
    if (!std::isfinite(c)) throw std::invalid_argument("tree: a point has a non-finite coordinate");
  if (!std::isfinite(in.object_diagonal()) || !(in.object_diagonal() > 0.0)) {
    throw std::invalid_argument("tree: object_diagonal must be a positive number");
  }
  if (in.has_params() && in.params().leaves() != in.leaves()) {
    throw std::invalid_argument("tree: " + std::to_string(in.leaves()) + " leaves but made with leaves = " +
                                std::to_string(in.params().leaves()));
  }
  tree.leaves = static_cast<int>(in.leaves());
  tree.object_diagonal = in.object_diagonal();
  for (int i = 0; i < in.points_size(); i += 3) tree.points.emplace_back(in.points(i), in.points(i + 1), in.points(i + 2));
  for (const TreeNode& n : in.nodes()) {
    superquadric::DecompositionNode node;
    node.id = static_cast<int>(n.id());
    node.parent = n.parent();
    if (n.children_size() == 2) {
      node.children = {n.children(0), n.children(1)};
    } else if (n.children_size() != 0) {
      throw std::invalid_argument("tree: node " + std::to_string(n.id()) + " has " + std::to_string(n.children_size()) +
                                  " children (0 or 2 expected)");
    }
    node.level = static_cast<int>(n.level());
    node.superquadric = FromProto(n.superquadric());
    node.fit_error = n.fit_error();
    node.rms_distance = n.rms_distance();
    if (n.fit_status() == "converged") {
      node.fit_status = superquadric::FitStatus::kConverged;
    } else if (n.fit_status() == "iteration_limit") {
      node.fit_status = superquadric::FitStatus::kIterationLimit;
    } else if (n.fit_status() == "flat") {
      node.fit_status = superquadric::FitStatus::kFlat;
    } else {
      throw std::invalid_argument("tree: node " + std::to_string(n.id()) + " has an unknown fit_status '" +
                                  n.fit_status() + "'");
    }
    node.point_indices.assign(n.point_indices().begin(), n.point_indices().end());
    if (n.point_count() != node.point_indices.size()) {
      throw std::invalid_argument("tree: node " + std::to_string(n.id()) + " says " + std::to_string(n.point_count()) +
                                  " points but lists " + std::to_string(node.point_indices.size()));
    }
    tree.nodes.push_back(std::move(node));
  }
  tree.stats.split_parts = in.split_parts();
  tree.stats.extra_splits = in.extra_splits();
  tree.stats.fits = in.fits();
  tree.stats.fit_iterations = in.fit_iterations();
  tree.stats.fit_points = in.fit_points();
  tree.Validate();
  return tree;
}

}  // namespace dtgrasp::archive
