#pragma once
// Obstacles for the simulation: the occupied space around the object as cubes (an
// occupancy map's voxels, axis-aligned in a world frame W), placed relative to the object
// by its pose X_WO. Evaluate (sim.h, EvalRequest::obstacles) stops the approach and each
// finger where the hand would meet one, as it does at the object; contacts with them are
// never object contacts.
//
// Hand shapes meet obstacles as their bounding boxes (hand::Shape::BoundingHalfExtents:
// exact for boxes, conservative for cylinders and spheres), grown by the margin on every
// side, tested exactly against each cube by separating axes. A shape that only touches a
// cube (zero overlap) does not meet it. The same test culls candidates
// (environment::Culler), so culling and simulation agree on what is blocked.
//
// Frames (common/math/NOTATION.md): W the obstacles' (world) frame, O the object's.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dtgrasp::sim {

/// An oriented box: centre, axes (columns of R), half extents, in the frame it is used in.
struct OrientedBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// Whether `box` moved by t·sweep for some t in [0, 1] overlaps the axis-aligned cube of
/// side 2·half_side centred at `cube` (separating axes of the swept box — a convex
/// polyhedron — and the cube; exact). sweep = 0 tests the box where it is. Touching
/// (zero overlap) is not overlapping.
bool SweptBoxMeetsCube(const OrientedBox& box, const Eigen::Vector3d& sweep, const Eigen::Vector3d& cube,
                       double half_side);

/// Occupied cubes in W, indexed for box queries; immutable, share it between threads.
class Obstacles {
 public:
  struct Cube {
    Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
    double half_side = 0.0;  ///< m, > 0
  };

  /// `cubes` in W (any sizes: an octree's pruned leaves are larger); X_WO the object's
  /// pose; `margin` (m, [0, 0.05]) grows every hand box tested (the clearance the hand
  /// keeps); `region_W` the space the cubes were taken from (every cube of the scene that
  /// meets it is in `cubes`): a hand reaching outside it cannot be answered, and
  /// Evaluate refuses a start pose from which it could (empty: the cubes are all there
  /// is). Throws std::invalid_argument for a non-finite or non-rigid pose, a margin out
  /// of range, a cube with a non-finite centre or a side <= 0, cubes that overlap so
  /// much that the grid would hold more than 2^32 - 1 entries.
  Obstacles(std::vector<Cube> cubes, const Eigen::Isometry3d& X_WO, double margin,
            const Eigen::AlignedBox3d& region_W = Eigen::AlignedBox3d());

  /// Whether the box (in O: centre, axes, half extents before the margin) meets a cube.
  bool Meets(const OrientedBox& box_O) const;
  /// Whether the ball of `radius` (m) about p_O (in O), grown by the margin, lies inside
  /// region_W (always when the region is empty).
  bool Covers(const Eigen::Vector3d& p_O, double radius) const;

  const std::vector<Cube>& cubes() const { return cubes_; }
  std::size_t size() const { return cubes_.size(); }
  const Eigen::Isometry3d& X_WO() const { return X_WO_; }
  double margin() const { return margin_; }
  const Eigen::AlignedBox3d& region_W() const { return region_W_; }

 private:
  Eigen::Vector3i CellOf(const Eigen::Vector3d& p_W) const;  // clamped into the grid
  OrientedBox InW(const OrientedBox& box_O) const;           // grown by the margin

  std::vector<Cube> cubes_;
  Eigen::Isometry3d X_WO_;
  double margin_;
  Eigen::AlignedBox3d region_W_;
  // A uniform grid over the cubes' bounds (at most about 2^21 cells): per cell, the cubes
  // that overlap it, cells in x-fastest order, as offsets into items_.
  Eigen::AlignedBox3d bounds_W_;
  double cell_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> items_;
};

}  // namespace dtgrasp::sim
