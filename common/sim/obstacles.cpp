#include "sim/obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dtgrasp::sim {

bool SweptBoxMeetsCube(const OrientedBox& box, const Eigen::Vector3d& sweep, const Eigen::Vector3d& cube,
                       double half_side) {
  // Candidate separating axes of two convex polyhedra: the face normals of each and the
  // cross products of their edge directions. The swept box's edges: the box's three
  // axes and the sweep; its faces: the box's and cross(sweep, axis). The cube's: x, y, z.
  // Without a sweep the axes made with it vanish and are skipped (15 remain).
  Eigen::Vector3d axes[3 + 3 + 4 * 3 + 3];
  int n = 0;
  const bool swept = !sweep.isZero(0.0);
  const Eigen::Vector3d e[4] = {box.R.col(0), box.R.col(1), box.R.col(2), sweep};
  for (int i = 0; i < 3; ++i) axes[n++] = Eigen::Vector3d::Unit(i);
  for (int i = 0; i < 3; ++i) axes[n++] = e[i];
  for (int i = 0; i < (swept ? 4 : 3); ++i) {
    for (int j = 0; j < 3; ++j) axes[n++] = e[i].cross(Eigen::Vector3d::Unit(j));
  }
  if (swept) {
    for (int i = 0; i < 3; ++i) axes[n++] = sweep.cross(e[i]);
  }
  const Eigen::Vector3d d = cube - box.centre;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& a = axes[k];
    if (a.squaredNorm() < 1e-24) continue;  // parallel edges: no axis
    // The box's projection radius, its swept interval [min(0, s), max(0, s)] around the
    // centre, the cube's radius; all on the unnormalised axis (same scale).
    const double r_box = box.half.x() * std::abs(e[0].dot(a)) + box.half.y() * std::abs(e[1].dot(a)) +
                         box.half.z() * std::abs(e[2].dot(a));
    const double r_cube = half_side * (std::abs(a.x()) + std::abs(a.y()) + std::abs(a.z()));
    const double s = sweep.dot(a), c = d.dot(a);
    const double lo = std::min(0.0, s) - r_box, hi = std::max(0.0, s) + r_box;
    // Separated (or only touching) on this axis.
    if (c - r_cube >= hi || c + r_cube <= lo) return false;
  }
  return true;
}

namespace {

// The grid has at most about this many cells (4 bytes each for the offsets).
constexpr double kMaxCells = 2097152.0;

}  // namespace

Obstacles::Obstacles(std::vector<Cube> cubes, const Eigen::Isometry3d& X_WO, double margin,
                     const Eigen::AlignedBox3d& region_W)
    : cubes_(std::move(cubes)), X_WO_(X_WO), margin_(margin), region_W_(region_W) {
  const Eigen::Matrix3d R = X_WO.linear();
  if (!X_WO.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0) {
    throw std::invalid_argument("Obstacles: the object's pose X_WO is not a finite rigid transform");
  }
  if (!std::isfinite(margin) || margin < 0.0 || margin > 0.05) {
    throw std::invalid_argument("Obstacles: margin " + std::to_string(margin) + " m is out of range [0, 0.05]");
  }
  double smallest = 0.0;
  for (std::size_t i = 0; i < cubes_.size(); ++i) {
    const Cube& c = cubes_[i];
    if (!c.centre_W.allFinite() || !std::isfinite(c.half_side) || c.half_side <= 0.0) {
      throw std::invalid_argument("Obstacles: cube " + std::to_string(i) + " has a non-finite centre or a side <= 0");
    }
    bounds_W_.extend(c.centre_W - Eigen::Vector3d::Constant(c.half_side));
    bounds_W_.extend(c.centre_W + Eigen::Vector3d::Constant(c.half_side));
    smallest = i == 0 ? c.half_side : std::min(smallest, c.half_side);
  }
  if (cubes_.empty()) return;
  // Cells of four of the smallest cubes' sides, coarser where that would be too many.
  const Eigen::Vector3d size = bounds_W_.sizes();
  cell_ = 8.0 * smallest;
  const auto dims_for = [&](double cell) { return ((size / cell).array().floor() + 1.0).matrix(); };
  while (dims_for(cell_).prod() > kMaxCells) cell_ *= 1.5;
  dims_ = dims_for(cell_).cast<int>();
  const std::size_t cells = static_cast<std::size_t>(dims_.prod());
  // Counting pass, then filling pass (CSR).
  const auto for_cells = [&](const Cube& c, auto&& f) {
    const Eigen::Vector3i lo = CellOf(c.centre_W - Eigen::Vector3d::Constant(c.half_side));
    const Eigen::Vector3i hi = CellOf(c.centre_W + Eigen::Vector3d::Constant(c.half_side));
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x)
          f(static_cast<std::size_t>(x) + static_cast<std::size_t>(dims_.x()) *
                                             (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_.y()) * z));
  };
  std::vector<std::size_t> count(cells + 1, 0);
  for (const Cube& c : cubes_) for_cells(c, [&](std::size_t k) { ++count[k + 1]; });
  for (std::size_t k = 0; k < cells; ++k) count[k + 1] += count[k];
  if (count[cells] > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("Obstacles: the cubes overlap so much that the grid would hold " +
                                std::to_string(count[cells]) + " entries (an octree's leaves never overlap)");
  }
  start_.assign(count.begin(), count.end());
  items_.resize(start_[cells]);
  std::vector<std::uint32_t> next(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < cubes_.size(); ++i)
    for_cells(cubes_[i], [&](std::size_t k) { items_[next[k]++] = static_cast<std::uint32_t>(i); });
}

Eigen::Vector3i Obstacles::CellOf(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d q = ((p_W - bounds_W_.min()) / cell_).array().floor();
  return q.cwiseMax(0.0).cwiseMin((dims_ - Eigen::Vector3i::Ones()).cast<double>()).cast<int>();
}

OrientedBox Obstacles::InW(const OrientedBox& box_O) const {
  OrientedBox b;
  b.centre = X_WO_ * box_O.centre;
  b.R = X_WO_.linear() * box_O.R;
  b.half = box_O.half.array() + margin_;
  return b;
}

bool Obstacles::Meets(const OrientedBox& box_O) const {
  if (cubes_.empty()) return false;
  const OrientedBox b = InW(box_O);
  const Eigen::Vector3d reach = b.R.cwiseAbs() * b.half;
  const Eigen::AlignedBox3d aabb(b.centre - reach, b.centre + reach);
  if (!aabb.intersects(bounds_W_)) return false;
  const Eigen::Vector3i lo = CellOf(aabb.min()), hi = CellOf(aabb.max());
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const std::size_t k = static_cast<std::size_t>(x) +
                              static_cast<std::size_t>(dims_.x()) *
                                  (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims_.y()) * z);
        for (std::uint32_t j = start_[k]; j < start_[k + 1]; ++j) {
          const Cube& c = cubes_[items_[j]];
          // Bounds first (most cubes of a cell are beside the box), then exactly.
          if (((c.centre_W - b.centre).cwiseAbs() - reach).maxCoeff() >= c.half_side) continue;
          if (SweptBoxMeetsCube(b, Eigen::Vector3d::Zero(), c.centre_W, c.half_side)) return true;
        }
      }
    }
  }
  return false;
}

bool Obstacles::Covers(const Eigen::Vector3d& p_O, double radius) const {
  if (region_W_.isEmpty()) return true;
  const Eigen::Vector3d p_W = X_WO_ * p_O;
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius + margin_);
  return region_W_.contains(p_W - r) && region_W_.contains(p_W + r);
}

}  // namespace dtgrasp::sim
