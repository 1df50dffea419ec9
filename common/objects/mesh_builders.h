#pragma once
// Private to dtgrasp_objects: the mesh builders the procedural objects share.

#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geometry/ring_stack.h"
#include "geometry/triangle_mesh.h"

namespace dtgrasp::objects::internal {

/// Throws std::invalid_argument "<what>: <name> = <value> must be <rule>".
[[noreturn]] void ThrowBadParameter(std::string_view what, std::string_view name, double value,
                                    std::string_view rule);
/// Throws unless value is finite and > 0.
void RequirePositive(std::string_view what, std::string_view name, double value);
/// Throws unless segments is a multiple of 8 and >= minimum.
void RequireSegments(std::string_view what, std::string_view name, int segments, int minimum);

/// Aborts with file:line when `ok` is false: a broken invariant of this library.
#define DTGRASP_OBJECTS_CHECK(ok) \
  ::dtgrasp::objects::internal::Check((ok), #ok, __FILE__, __LINE__)
void Check(bool ok, const char* condition, const char* file, int line);

/// Revolves a profile polyline (r, z) that starts and ends on the axis and has the solid
/// on its left (see RingStack). Preconditions checked by the caller (MakeRevolution).
geometry::RingStack Revolve(const std::vector<Eigen::Vector2d>& profile_rz, int segments,
                  const std::function<bool(int strip, int k)>& skip = {});

/// Removes vertices no triangle uses (keeping the others' order) and renumbers.
void DropUnusedVertices(geometry::TriangleMesh& mesh);

/// Builds a profile polyline from straight pieces, arcs and curves, each split into
/// pieces about `spacing` long.
class ProfileBuilder {
 public:
  ProfileBuilder(Eigen::Vector2d start, double spacing) : points_{start}, spacing_(spacing) {}

  /// Straight to p; `spacing` <= 0 uses the builder's.
  void LineTo(const Eigen::Vector2d& p, double spacing = 0.0);
  /// Circular arc about `centre` to `end` (on the circle), sweeping counter-clockwise in
  /// the (r, z) plane (r to the right, z up) when ccw. At least one piece per 30 degrees.
  void ArcTo(const Eigen::Vector2d& centre, const Eigen::Vector2d& end, bool ccw);
  /// A smooth curve f(t), t in [0, 1], f(0) = the current point, split into pieces of
  /// equal arc length about `spacing` long.
  void CurveTo(const std::function<Eigen::Vector2d(double t)>& f);
  /// A polygon corner sequence with fillets: corners[i] rounded with radius fillet[i]
  /// (0: sharp), from the current point to the last corner (neither rounded).
  void Corners(const std::vector<Eigen::Vector2d>& corners, const std::vector<double>& fillet);

  const std::vector<Eigen::Vector2d>& points() const { return points_; }

 private:
  void Push(const Eigen::Vector2d& p);
  std::vector<Eigen::Vector2d> points_;
  double spacing_;
};

/// Cross-section of an open-topped cup standing on z = 0 (the cup's material): outer
/// radius bottom_radius at z = 0 growing linearly to top_radius at `height`, horizontal
/// wall thickness `wall`, solid base `base` thick; outer base edge filleted with
/// `outer_fillet`, inner one with `inner_fillet`, the rim a round of two fillets that meet.
/// Runs from (0, 0) out, up the outside, over the rim, down the inside to (0, base).
std::vector<Eigen::Vector2d> CupProfile(double bottom_radius, double top_radius, double height,
                                        double wall, double base, double outer_fillet,
                                        double inner_fillet, double spacing);

/// The closed surface of a union of cells of a rectilinear grid (node coordinates xs,
/// ys, zs, increasing), each face between an inside and an outside cell split into two
/// triangles, vertices shared at grid nodes. Precondition: no two inside cells touch
/// along an edge or a corner only (the boundary is then a two-manifold).
geometry::TriangleMesh GridSolid(const std::vector<double>& xs, const std::vector<double>& ys,
                                 const std::vector<double>& zs,
                                 const std::function<bool(int i, int j, int k)>& inside);

/// Nodes from breakpoints b0 < b1 < ...: each interval split into equal parts at most
/// about `spacing` long (at least one).
std::vector<double> GridNodes(const std::vector<double>& breakpoints, double spacing);

}  // namespace dtgrasp::objects::internal
