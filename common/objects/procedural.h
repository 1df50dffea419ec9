#pragma once
// Procedural test objects: watertight, outward-oriented meshes sized like real objects
// (5–25 cm), in metres, in the object frame O. Every later test uses these.
//
// Every mesh made here is a closed two-manifold (each edge shared by exactly two
// triangles), consistently wound counter-clockwise seen from outside, one connected
// component, free of self-intersections and degenerate triangles (geometry::CleanMesh
// changes nothing), and deterministic (the same call gives the same bits). Composite
// objects (mug with handle, dumbbell, L bracket) are true unions, so the divergence-theorem
// volume is the volume of the solid.
//
// Bad dimensions throw std::invalid_argument naming the parameter and its value.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::objects {

/// The names `dtgrasp make-object` accepts, in a fixed order:
/// box, sphere, cylinder, superquadric, glass, bottle, flask, hourglass, mug, dumbbell,
/// l_bracket.
const std::vector<std::string>& ObjectNames();

/// The named object with its default dimensions. Throws std::invalid_argument naming
/// the unknown name (and listing the known ones).
///
/// Defaults (axis of revolution +z_O; objects with a base stand on z = 0, the others are
/// centred at the origin):
///   box           6 x 9 x 14 cm, centred, MakeBox(0.06, 0.09, 0.14, 24)
///   sphere        r 4 cm, centred, MakeGeodesicSphere(0.04, 44)
///   cylinder      r 3.5 cm, h 12 cm, centred, MakeCylinder(0.035, 0.12, 192)
///   superquadric  MakeSuperquadric(0.03, 0.04, 0.05, 0.5, 1.0, 192): 6 x 8 x 10 cm
///   glass         MakeGlass(): tumbler Ø 6–7 cm x 12 cm, open, 2.5 mm wall
///   bottle        MakeBottle(): Ø 7 cm x 22 cm, solid
///   flask         MakeFlask(): Erlenmeyer, Ø 8 cm (rounded base) x 15.5 cm, solid
///   hourglass     MakeHourglass(): ends Ø 8 cm, waist Ø 3 cm, 15 cm, solid
///   mug           MakeMug(MugParams{}): Ø 8 cm x 9.5 cm cup + loop handle along +x_O
///   dumbbell      MakeDumbbell(): two r 3.5 cm balls on a Ø 2.5 cm bar, 20 cm along z,
///                 centred
///   l_bracket     MakeLBracket(): arms 12 cm (x) and 8 cm (z), 1.2 cm thick, 5 cm wide,
///                 outer corner at the origin
geometry::TriangleMesh MakeObject(std::string_view name);

// --- primitives -------------------------------------------------------------------------

/// Box centred at the origin, edge lengths sx, sy, sz; each face split into a grid of
/// about `cells` squares per edge of the longest face so later samplers see no slivers.
/// Exact: its polyhedral volume, centre of mass and inertia are those of the box.
geometry::TriangleMesh MakeBox(double sx, double sy, double sz, int cells = 8);

/// Sphere of radius r at the origin; `subdivisions` of an icosahedron (20·4^s triangles),
/// every vertex on the sphere. Inscribed, so it is smaller than the sphere: volume
/// -5.4e-4 and inertia -9.0e-4 relative at s = 5, -1.4e-4 and -2.3e-4 at s = 6 (81920
/// triangles). For reference values at a moderate triangle count use
/// MakeGeodesicSphere.
geometry::TriangleMesh MakeSphere(double r, int subdivisions = 5);

/// Geodesic sphere of radius r at the origin: each icosahedron face split into
/// frequency² triangles (20·frequency² in all), vertices projected onto the sphere.
/// Relative deviation of the inscribed polyhedron is about -11/N in volume and -18/N in
/// inertia for N triangles: at frequency 44 (38720 triangles) -2.9e-4 and -4.8e-4.
geometry::TriangleMesh MakeGeodesicSphere(double r, int frequency = 44);

/// Cylinder along z, radius r, height h, centred at the origin, `segments` around
/// (a multiple of 8, >= 16). The caps are concentric rings whose vertex count halves
/// towards the axis (no fan slivers); the side is split into rows about three segment
/// widths tall. Relative deviation of the inscribed polygon prism: volume -(2π/n)²/6,
/// I_zz -(2π/n)²/3: at 192 segments -1.8e-4 and -3.6e-4.
geometry::TriangleMesh MakeCylinder(double r, double h, int segments = 192);

/// Superquadric a1 a2 a3 (semi-axes, m), e1 (z exponent), e2 (xy exponent), centred at
/// the origin in its own frame S (= O here):
///   (|x/a1|^(2/e2) + |y/a2|^(2/e2))^(e2/e1) + |z/a3|^(2/e1) = 1.
/// Parametric latitude–longitude grid with signed powers, `resolution` (a multiple of 8,
/// >= 16) points around the equator and resolution/2 latitude steps, poles as single
/// vertices; rings near the poles carry fewer points. The latitude and longitude angles
/// are spaced along the profile curves (denser where they bend), not uniformly, so flat
/// sides get no long thin triangles. Exponents in [0.1, 2] (towards 0.1 the edges get
/// sharp and the triangles there thin).
/// Inscribed, so slightly small: about -12/N in volume and -20/N in inertia for N
/// triangles; at resolution 192 (22k–31k triangles for exponents 0.3–1.5) about -4e-4
/// in volume and -7e-4 in inertia (at 96, four times that).
geometry::TriangleMesh MakeSuperquadric(double a1, double a2, double a3, double e1, double e2,
                                        int resolution = 192);

// --- surfaces of revolution -------------------------------------------------------------

/// Revolves a profile about the z axis. `profile_rz` holds points (r, z), r >= 0, as a
/// polyline that starts and ends on the axis (r = 0, those two points become pole
/// vertices) and is strictly off the axis in between, without repeated points or
/// self-intersections. Together with the axis it bounds the cross-section of the solid;
/// either direction is accepted (the winding is chosen for outward normals). The points
/// are used as given (no resampling): space them about 2π r_max / segments apart.
/// Rings get `segments` vertices (a multiple of 8, >= 16) at r_max, fewer (halving)
/// towards the axis. Throws std::invalid_argument for a malformed profile.
geometry::TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile_rz,
                                      int segments = 96);

/// Open-topped drinking glass standing on z = 0: outer radius `bottom_radius` at the
/// base growing linearly to `top_radius` at `height`, horizontal wall thickness `wall`,
/// solid base `base` thick, rounded rim and fillets. A closed solid (the glass material).
geometry::TriangleMesh MakeGlass(double bottom_radius = 0.030, double top_radius = 0.035,
                                 double height = 0.12, double wall = 0.0025,
                                 double base = 0.008, int segments = 96);

/// Closed (solid) bottle standing on z = 0: cylindrical body of `radius`, a shoulder,
/// a neck of `neck_radius` and a lip, total `height`.
geometry::TriangleMesh MakeBottle(double radius = 0.035, double height = 0.22,
                                  double neck_radius = 0.0125, int segments = 96);

/// Closed (solid) Erlenmeyer flask standing on z = 0: conical body from `base_radius`
/// to a neck of `neck_radius`, with a lip, total `height`.
geometry::TriangleMesh MakeFlask(double base_radius = 0.042, double height = 0.155,
                                 double neck_radius = 0.013, int segments = 96);

/// Closed (solid) hourglass standing on z = 0: flat ends of `end_radius`, radius
/// r(z) = waist + (end - waist)·(2z/height - 1)², narrowest at mid-height.
geometry::TriangleMesh MakeHourglass(double end_radius = 0.04, double waist_radius = 0.015,
                                     double height = 0.15, int segments = 96);

/// Dumbbell along z centred at the origin: two balls of `ball_radius` whose far poles
/// are at z = ±length/2, joined by a bar of `bar_radius` (< ball_radius). The exact
/// union, itself a surface of revolution (genus 0, Euler characteristic 2).
geometry::TriangleMesh MakeDumbbell(double ball_radius = 0.035, double bar_radius = 0.0125,
                                    double length = 0.20, int segments = 96);

// --- composites -------------------------------------------------------------------------

/// Dimensions of MakeMug, metres. The cup stands on z = 0 around the z axis; the handle
/// lies in the x–z plane on the +x side: a tube of elliptic cross-section (`handle_thickness`
/// in the plane, `handle_width` along y) leaving the wall radially at
/// z = handle_z ± handle_bend_radius, running `handle_reach` straight out and closing in
/// a half circle of radius `handle_bend_radius` about (outer_radius + handle_reach,
/// handle_z).
struct MugParams {
  double outer_radius = 0.04;
  double height = 0.095;
  double wall = 0.004;              ///< horizontal wall thickness
  double base = 0.006;              ///< thickness of the bottom
  double handle_z = 0.05;           ///< height of the handle's centre line midpoint
  double handle_reach = 0.010;      ///< straight part of each arm, from the wall outwards
  double handle_bend_radius = 0.02; ///< radius of the handle's centre line bend
  double handle_thickness = 0.008;  ///< in-plane thickness of the handle tube
  double handle_width = 0.013;      ///< thickness of the handle tube along y
  int segments = 96;                ///< around the cup (a multiple of 8, >= 32)
  int handle_segments = 20;         ///< around the handle tube (even, >= 8)

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
  /// p_OA: centre A of the handle's opening (the hole a finger goes through), in O.
  Eigen::Vector3d HandleOpeningCentre() const;
  /// Clear opening of the handle, metres: along x (wall to the inside of the bend) and
  /// along z (between the arms). Defaults: 2.6 cm x 3.2 cm.
  Eigen::Vector2d HandleOpeningSize() const;
};

/// Mug: the cup (open top, rounded rim, solid base) as a surface of revolution with two
/// holes cut in the outer wall, and the handle tube stitched into them, sharing the
/// holes' vertices: one closed surface of genus 1 (Euler characteristic 0).
/// Throws std::invalid_argument via params.Validate().
geometry::TriangleMesh MakeMug(const MugParams& params = {});

/// L bracket: an L polygon in the x–z plane extruded along y, the outer corner at the
/// origin, the horizontal arm `arm_x` long along +x, the vertical arm `arm_z` tall
/// along +z, both `thickness` thick, `width` along y (centred on y = 0). All faces are
/// square-ish grids about `cell` apart sharing vertices along every edge.
geometry::TriangleMesh MakeLBracket(double arm_x = 0.12, double arm_z = 0.08,
                                    double thickness = 0.012, double width = 0.05,
                                    double cell = 0.004);

// --- analytic reference values ----------------------------------------------------------

/// Mass properties of the ideal solid, for tests against geometry::ComputeMassProperties:
/// the same quantities, for a density of 1.
struct AnalyticMassProperties {
  double volume = 0.0;                                  ///< m^3
  Eigen::Vector3d p_OCm = Eigen::Vector3d::Zero();      ///< centre of mass, in O
  Eigen::Matrix3d I_Cm_unit = Eigen::Matrix3d::Zero();  ///< inertia about Cm, axes of O
};

/// Solid box centred at the origin. Matches MakeBox to rounding.
AnalyticMassProperties BoxMassProperties(double sx, double sy, double sz);
/// Solid ball of radius r at the origin (MakeSphere / MakeGeodesicSphere are inscribed,
/// see their comments for the deviation).
AnalyticMassProperties SphereMassProperties(double r);
/// Solid cylinder along z, centred (see MakeCylinder for the deviation).
AnalyticMassProperties CylinderMassProperties(double r, double h);
/// Solid superquadric in its frame (centred, principal axes): volume
/// 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2) and the inertia closed forms of
/// Jaklič, Leonardis & Solina, "Segmentation and Recovery of Superquadrics" (2000), §2.
AnalyticMassProperties SuperquadricMassProperties(double a1, double a2, double a3, double e1,
                                                  double e2);

/// The analytic values of MakeObject(name) for the objects that have them: box, sphere,
/// cylinder, superquadric. The default meshes are inscribed, so slightly smaller; relative
/// deviation of the polyhedron's volume / inertia: box 0 / 0, sphere -2.9e-4 / -4.8e-4,
/// cylinder -1.8e-4 / -3.6e-4 (I_zz), superquadric -4.0e-4 / -6.9e-4. All within 1e-3.
/// std::nullopt for the other known names; throws std::invalid_argument for an unknown
/// name.
std::optional<AnalyticMassProperties> ReferenceMassProperties(std::string_view name);

}  // namespace dtgrasp::objects
