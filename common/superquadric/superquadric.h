#pragma once
// The superquadric (convex superellipsoid) model of docs/method.md §3: sizes, shape
// exponents, pose; inside-outside function, radial Euclidean distance, normals, volume,
// near-uniform surface samples and a mesh for pictures.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::superquadric {

/// Shape exponents are restricted to [kMinExponent, kMaxExponent]: convex, and below 0.1
/// the surface is numerically a box.
inline constexpr double kMinExponent = 0.1;
inline constexpr double kMaxExponent = 2.0;

/// A superquadric in the object frame O. In its own frame S (centre at the origin, axes
/// along x_S y_S z_S) the solid is F(p_S) <= 1 with the inside-outside function
///   F(x, y, z) = ((x/a1)^(2/e2) + (y/a2)^(2/e2))^(e2/e1) + (z/a3)^(2/e1)
/// (absolute values of x/a1 etc.; F < 1 inside, F > 1 outside).
/// e1 is the paper's ϵ (the z exponent), e2 its η (the xy exponent).
struct Superquadric {
  Eigen::Vector3d a{0.05, 0.05, 0.05};              ///< semi-axes a1 a2 a3 along x_S y_S z_S, m (> 0)
  double e1 = 1.0;                                   ///< z exponent, in [0.1, 2]
  double e2 = 1.0;                                   ///< xy exponent, in [0.1, 2]
  Eigen::Isometry3d X_OS = Eigen::Isometry3d::Identity();  ///< pose of S in O (rigid)

  /// Throws std::invalid_argument naming the first bad field: a non-finite or
  /// non-positive size, an exponent outside [0.1, 2], a non-finite or non-rigid pose.
  void Validate() const;

  /// F(p_S) at p_O (dimensionless; 1 on the surface). May be +inf far outside for
  /// small exponents; never NaN for finite input.
  double InsideOutside(const Eigen::Vector3d& p_O) const;

  /// Signed radial Euclidean distance |p_S| (1 - F(p_S)^(-e1/2)), m: the distance from p
  /// to the surface along the ray from the centre, positive outside, negative inside
  /// (-radius of the surface in p's direction at the centre). Computed in logarithms:
  /// finite for every finite p, including the centre and e -> 0.1.
  double SignedRadialDistance(const Eigen::Vector3d& p_O) const;

  /// |SignedRadialDistance(p_O)|: the paper's radial Euclidean distance d, m.
  double RadialDistance(const Eigen::Vector3d& p_O) const;

  /// The surface point on the ray from the centre through p_O, in O. The centre itself
  /// maps to the surface point along +x_S.
  Eigen::Vector3d RadialProjection(const Eigen::Vector3d& p_O) const;

  /// Outward unit normal, in O, of the level surface of F through p_O (the surface
  /// normal for a surface point). At the centre and on sharp edges where the gradient
  /// vanishes numerically, the direction from the centre.
  Eigen::Vector3d Normal(const Eigen::Vector3d& p_O) const;

  /// Volume of the solid, m^3: 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2).
  double Volume() const;

  /// Largest semi-axis, m.
  double MaxSemiAxis() const { return a.maxCoeff(); }
};

/// A point on a superquadric's surface with its outward unit normal, in O.
struct SurfaceSample {
  Eigen::Vector3d p_O;     ///< on the surface (radially projected, exact to rounding), m
  Eigen::Vector3d nhat_O;  ///< analytic outward unit normal at p_O
};

struct SurfaceSamplingOptions {
  /// Target distance between neighbouring samples, m (> 0). Candidate generation uses
  /// 25.4 mm. No two samples are closer than this (to within 2%: the samples are drawn
  /// on an inscribed mesh and projected out onto the surface), and no surface point is
  /// much farther than it from a sample (about one point per 1.4-1.7 spacing^2).
  double spacing = 0.0254;
  /// Dart-throwing candidates per spacing^2 of surface (more = closer to maximal packing).
  double candidates_per_cell = 20.0;
  std::uint64_t seed = 1;
};

/// Near-uniform (equal-distance, Poisson-disk) samples of the surface with analytic
/// normals: dart throwing over area-weighted candidates on a fine mesh of the
/// superquadric, each accepted point projected radially onto the exact surface. Unlike a
/// (η, ω) parameter grid this does not bunch points at the poles and edges.
/// Deterministic for a seed. Throws std::invalid_argument for a bad superquadric or
/// options, geometry::MeshError when the spacing is so small that the candidate count
/// would exceed 20 million.
std::vector<SurfaceSample> SampleSurface(const Superquadric& sq, const SurfaceSamplingOptions& options);

/// `count` random surface points, area-weighted (uniform density per m^2), with normals;
/// the cheap sampler for measurements. Deterministic for a seed.
std::vector<SurfaceSample> SampleSurfaceRandom(const Superquadric& sq, std::size_t count, std::uint64_t seed);

/// A closed, outward-wound triangle mesh of the surface in O (for export and pictures;
/// vertices exactly on the surface, inscribed). `resolution` is the number of vertices
/// around the equator (a multiple of 8, >= 16); latitude and longitude follow the
/// profile curves, so flat sides get no slivers. About 0.6-0.85 resolution^2 triangles.
/// Throws std::invalid_argument for a bad superquadric or resolution.
geometry::TriangleMesh MakeMesh(const Superquadric& sq, int resolution = 96);

/// The same mesh in the superquadric's own frame S (centred, axes x_S y_S z_S), for
/// semi-axes `a` (m) and exponents e1, e2. Throws std::invalid_argument as MakeMesh.
geometry::TriangleMesh MakeSurfaceMesh(const Eigen::Vector3d& a, double e1, double e2, int resolution = 96);

}  // namespace dtgrasp::superquadric
