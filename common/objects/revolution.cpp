// Surfaces of revolution: the generic revolver and the glass, bottle, flask, hourglass
// and dumbbell profiles.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "objects/mesh_builders.h"
#include "objects/procedural.h"

namespace dtgrasp::objects {

using geometry::TriangleMesh;
using internal::ProfileBuilder;
using internal::RequirePositive;
using internal::ThrowBadParameter;

namespace {

constexpr double kPi = 3.141592653589793238462643383280;

double Spacing(double r_max, int segments) { return 2.0 * kPi * r_max / segments; }

// Turning angle at b of the polyline a -> b -> c, radians in [0, π].
double TurnAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = (b - a).normalized(), v = (c - b).normalized();
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

}  // namespace

namespace internal {

std::vector<Eigen::Vector2d> CupProfile(double bottom_radius, double top_radius, double height,
                                        double wall, double base, double outer_fillet,
                                        double inner_fillet, double spacing) {
  const auto outer = [&](double z) { return bottom_radius + (top_radius - bottom_radius) * z / height; };
  const Eigen::Vector2d p0(0.0, 0.0), p1(bottom_radius, 0.0), p2(top_radius, height),
      p3(top_radius - wall, height), p4(outer(base) - wall, base), p5(0.0, base);
  // The rim: two fillets of one radius whose tangent points meet on the rim's top.
  const double rim = wall / (std::tan(0.5 * TurnAngle(p1, p2, p3)) + std::tan(0.5 * TurnAngle(p2, p3, p4)));
  ProfileBuilder profile(p0, spacing);
  profile.Corners({p1, p2, p3, p4, p5}, {outer_fillet, rim, rim, inner_fillet, 0.0});
  return profile.points();
}

}  // namespace internal

TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile_rz, int segments) {
  constexpr std::string_view kWhat = "MakeRevolution";
  internal::RequireSegments(kWhat, "segments", segments, 16);
  const std::size_t n = profile_rz.size();
  const auto bad = [&](std::size_t i, std::string_view why) {
    std::ostringstream msg;
    msg << kWhat << ": profile point " << i;
    if (i < n) msg << " (" << profile_rz[i].x() << ", " << profile_rz[i].y() << ")";
    msg << " " << why;
    throw std::invalid_argument(msg.str());
  };
  if (n < 3) bad(n, "missing: a profile needs at least 3 points");
  for (std::size_t i = 0; i < n; ++i) {
    if (!profile_rz[i].allFinite()) bad(i, "is not finite");
    const bool end = i == 0 || i + 1 == n;
    if (end && profile_rz[i].x() != 0.0) bad(i, "must be on the axis (r = 0)");
    if (!end && !(profile_rz[i].x() > 0.0)) bad(i, "must be off the axis (r > 0)");
    if (i > 0 && profile_rz[i] == profile_rz[i - 1]) bad(i, "repeats the previous point");
  }
  double area2 = 0.0;  // twice the signed area of the profile closed along the axis
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = profile_rz[i];
    const Eigen::Vector2d& b = profile_rz[(i + 1) % n];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  if (area2 == 0.0) bad(0, "starts a profile that encloses no area");
  if (area2 > 0.0) return internal::Revolve(profile_rz, segments).mesh;
  return internal::Revolve(std::vector<Eigen::Vector2d>(profile_rz.rbegin(), profile_rz.rend()), segments).mesh;
}

TriangleMesh MakeGlass(double bottom_radius, double top_radius, double height, double wall,
                       double base, int segments) {
  constexpr std::string_view kWhat = "MakeGlass";
  RequirePositive(kWhat, "bottom_radius", bottom_radius);
  RequirePositive(kWhat, "top_radius", top_radius);
  RequirePositive(kWhat, "height", height);
  RequirePositive(kWhat, "wall", wall);
  RequirePositive(kWhat, "base", base);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  const double r_min = std::min(bottom_radius, top_radius);
  if (wall > 0.25 * r_min) ThrowBadParameter(kWhat, "wall", wall, "<= a quarter of the smaller radius");
  if (base > 0.5 * height) ThrowBadParameter(kWhat, "base", base, "<= half the height");
  if (height < r_min) ThrowBadParameter(kWhat, "height", height, ">= the smaller radius");
  const double s = Spacing(std::max(bottom_radius, top_radius), segments);
  return internal::Revolve(internal::CupProfile(bottom_radius, top_radius, height, wall, base,
                                                0.12 * r_min, std::min(0.15 * r_min, 0.5 * (height - base)), s),
                           segments)
      .mesh;
}

TriangleMesh MakeBottle(double radius, double height, double neck_radius, int segments) {
  constexpr std::string_view kWhat = "MakeBottle";
  RequirePositive(kWhat, "radius", radius);
  RequirePositive(kWhat, "height", height);
  RequirePositive(kWhat, "neck_radius", neck_radius);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  if (neck_radius > 0.6 * radius) ThrowBadParameter(kWhat, "neck_radius", neck_radius, "<= 0.6 radius");
  if (height < 4.0 * radius) ThrowBadParameter(kWhat, "height", height, ">= 4 radius");
  const double lip = neck_radius + 0.16 * neck_radius;  // lip ring just wider than the neck
  ProfileBuilder profile({0.0, 0.0}, Spacing(radius, segments));
  profile.Corners({{radius, 0.0}, {radius, 0.6 * height}, {neck_radius, 0.78 * height},
                   {neck_radius, 0.91 * height}, {lip, 0.91 * height}, {lip, height}, {0.0, height}},
                  {0.17 * radius, 0.85 * radius, neck_radius, 0.0, 0.0, 0.12 * neck_radius, 0.0});
  return internal::Revolve(profile.points(), segments).mesh;
}

TriangleMesh MakeFlask(double base_radius, double height, double neck_radius, int segments) {
  constexpr std::string_view kWhat = "MakeFlask";
  RequirePositive(kWhat, "base_radius", base_radius);
  RequirePositive(kWhat, "height", height);
  RequirePositive(kWhat, "neck_radius", neck_radius);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  if (neck_radius > 0.5 * base_radius) ThrowBadParameter(kWhat, "neck_radius", neck_radius, "<= 0.5 base_radius");
  if (height < 2.0 * base_radius) ThrowBadParameter(kWhat, "height", height, ">= 2 base_radius");
  const double lip = neck_radius * 1.2;
  ProfileBuilder profile({0.0, 0.0}, Spacing(base_radius, segments));
  profile.Corners({{base_radius, 0.0}, {neck_radius, 0.68 * height}, {neck_radius, 0.935 * height},
                   {lip, 0.935 * height}, {lip, height}, {0.0, height}},
                  {0.14 * base_radius, 0.9 * neck_radius, 0.0, 0.1 * neck_radius, 0.1 * neck_radius, 0.0});
  return internal::Revolve(profile.points(), segments).mesh;
}

TriangleMesh MakeHourglass(double end_radius, double waist_radius, double height, int segments) {
  constexpr std::string_view kWhat = "MakeHourglass";
  RequirePositive(kWhat, "end_radius", end_radius);
  RequirePositive(kWhat, "waist_radius", waist_radius);
  RequirePositive(kWhat, "height", height);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  if (waist_radius >= end_radius) ThrowBadParameter(kWhat, "waist_radius", waist_radius, "< end_radius");
  const double s = Spacing(end_radius, segments);
  ProfileBuilder profile({0.0, 0.0}, s);
  profile.LineTo({end_radius, 0.0});
  profile.CurveTo([&](double t) -> Eigen::Vector2d {
    const double u = 2.0 * t - 1.0;
    return {waist_radius + (end_radius - waist_radius) * u * u, height * t};
  });
  profile.LineTo({0.0, height});
  return internal::Revolve(profile.points(), segments).mesh;
}

TriangleMesh MakeDumbbell(double ball_radius, double bar_radius, double length, int segments) {
  constexpr std::string_view kWhat = "MakeDumbbell";
  RequirePositive(kWhat, "ball_radius", ball_radius);
  RequirePositive(kWhat, "bar_radius", bar_radius);
  RequirePositive(kWhat, "length", length);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  if (bar_radius > 0.8 * ball_radius) ThrowBadParameter(kWhat, "bar_radius", bar_radius, "<= 0.8 ball_radius");
  const double c = 0.5 * length - ball_radius;                  // ball centres at z = ±c
  const double zj = c - std::sqrt(ball_radius * ball_radius - bar_radius * bar_radius);  // bar meets ball
  const double s = Spacing(ball_radius, segments);
  if (zj < s) ThrowBadParameter(kWhat, "length", length, "long enough for a bar between the balls");
  ProfileBuilder profile({0.0, -0.5 * length}, s);
  profile.ArcTo({0.0, -c}, {bar_radius, -zj}, true);
  profile.LineTo({bar_radius, zj});
  profile.ArcTo({0.0, c}, {0.0, 0.5 * length}, true);
  return internal::Revolve(profile.points(), segments).mesh;
}

}  // namespace dtgrasp::objects
