// Box, spheres, cylinder, superquadric, L bracket.

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <utility>

#include "objects/mesh_builders.h"
#include "objects/procedural.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::objects {

using geometry::TriangleMesh;
using internal::RequirePositive;
using internal::ThrowBadParameter;

namespace {

constexpr double kPi = 3.141592653589793238462643383280;

// Unit icosahedron, counter-clockwise seen from outside.
void Icosahedron(std::vector<Eigen::Vector3d>& v, std::vector<geometry::Triangle>& t) {
  const double p = 0.5 * (1.0 + std::sqrt(5.0));
  v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
       {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
}

}  // namespace

TriangleMesh MakeBox(double sx, double sy, double sz, int cells) {
  constexpr std::string_view kWhat = "MakeBox";
  RequirePositive(kWhat, "sx", sx);
  RequirePositive(kWhat, "sy", sy);
  RequirePositive(kWhat, "sz", sz);
  if (cells < 1 || cells > 1000) ThrowBadParameter(kWhat, "cells", cells, "in [1, 1000]");
  const double h = std::max({sx, sy, sz}) / cells;
  return internal::GridSolid(internal::GridNodes({-0.5 * sx, 0.5 * sx}, h),
                             internal::GridNodes({-0.5 * sy, 0.5 * sy}, h),
                             internal::GridNodes({-0.5 * sz, 0.5 * sz}, h),
                             [](int, int, int) { return true; });
}

TriangleMesh MakeSphere(double r, int subdivisions) {
  constexpr std::string_view kWhat = "MakeSphere";
  RequirePositive(kWhat, "r", r);
  if (subdivisions < 0 || subdivisions > 8) ThrowBadParameter(kWhat, "subdivisions", subdivisions, "in [0, 8]");
  TriangleMesh mesh;
  Icosahedron(mesh.vertices, mesh.triangles);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    const auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto [it, inserted] = midpoint.try_emplace(key, static_cast<std::uint32_t>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back((mesh.vertices[key.first] + mesh.vertices[key.second]).normalized());
      return it->second;
    };
    std::vector<geometry::Triangle> finer;
    finer.reserve(4 * mesh.triangles.size());
    for (const auto& f : mesh.triangles) {
      const std::uint32_t ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    mesh.triangles = std::move(finer);
  }
  for (auto& v : mesh.vertices) v *= r;
  return mesh;
}

TriangleMesh MakeGeodesicSphere(double r, int frequency) {
  constexpr std::string_view kWhat = "MakeGeodesicSphere";
  RequirePositive(kWhat, "r", r);
  if (frequency < 1 || frequency > 256) ThrowBadParameter(kWhat, "frequency", frequency, "in [1, 256]");
  const int F = frequency;
  std::vector<Eigen::Vector3d> corner;
  std::vector<geometry::Triangle> face;
  Icosahedron(corner, face);
  TriangleMesh mesh;
  mesh.vertices = corner;
  // Interior vertices of each icosahedron edge, ordered from the lower corner index.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge;
  const auto on_edge = [&](std::uint32_t p, std::uint32_t q, int step) -> std::uint32_t {
    const auto key = std::minmax(p, q);
    auto [it, inserted] = edge.try_emplace(key);
    if (inserted) {
      const Eigen::Vector3d& lo = corner[key.first];
      const Eigen::Vector3d& hi = corner[key.second];
      for (int t = 1; t < F; ++t) {
        it->second.push_back(static_cast<std::uint32_t>(mesh.vertices.size()));
        mesh.vertices.push_back((lo + (hi - lo) * (static_cast<double>(t) / F)).normalized());
      }
    }
    return p == key.first ? it->second[step - 1] : it->second[F - step - 1];
  };
  std::vector<std::uint32_t> grid;
  for (const auto& f : face) {
    const std::uint32_t A = f[0], B = f[1], C = f[2];
    // grid[(i, j)]: the point A + i/F (B - A) + j/F (C - A), i + j <= F.
    grid.assign(static_cast<std::size_t>(F + 1) * (F + 1), 0);
    const auto at = [&](int i, int j) -> std::uint32_t& { return grid[static_cast<std::size_t>(i) * (F + 1) + j]; };
    for (int i = 0; i <= F; ++i) {
      for (int j = 0; i + j <= F; ++j) {
        std::uint32_t id;
        if (i == 0 && j == 0) id = A;
        else if (i == F) id = B;
        else if (j == F) id = C;
        else if (j == 0) id = on_edge(A, B, i);
        else if (i == 0) id = on_edge(A, C, j);
        else if (i + j == F) id = on_edge(B, C, j);
        else {
          id = static_cast<std::uint32_t>(mesh.vertices.size());
          mesh.vertices.push_back(((F - i - j) * corner[A] + i * corner[B] + j * corner[C]).normalized());
        }
        at(i, j) = id;
      }
    }
    for (int i = 0; i < F; ++i) {
      for (int j = 0; i + j < F; ++j) {
        mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        if (i + j + 1 < F) mesh.triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  }
  for (auto& v : mesh.vertices) v *= r;
  return mesh;
}

TriangleMesh MakeCylinder(double r, double h, int segments) {
  constexpr std::string_view kWhat = "MakeCylinder";
  RequirePositive(kWhat, "r", r);
  RequirePositive(kWhat, "h", h);
  internal::RequireSegments(kWhat, "segments", segments, 16);
  const double s = 2.0 * kPi * r / segments;
  internal::ProfileBuilder profile({0.0, -0.5 * h}, s);
  profile.LineTo({r, -0.5 * h}, 2.0 * s);
  profile.LineTo({r, 0.5 * h}, 3.0 * s);
  profile.LineTo({0.0, 0.5 * h}, 2.0 * s);
  return internal::Revolve(profile.points(), segments).mesh;
}

TriangleMesh MakeSuperquadric(double a1, double a2, double a3, double e1, double e2, int resolution) {
  constexpr std::string_view kWhat = "MakeSuperquadric";
  RequirePositive(kWhat, "a1", a1);
  RequirePositive(kWhat, "a2", a2);
  RequirePositive(kWhat, "a3", a3);
  if (!(e1 >= 0.1 && e1 <= 2.0)) ThrowBadParameter(kWhat, "e1", e1, "in [0.1, 2]");
  if (!(e2 >= 0.1 && e2 <= 2.0)) ThrowBadParameter(kWhat, "e2", e2, "in [0.1, 2]");
  internal::RequireSegments(kWhat, "resolution", resolution, 16);
  return superquadric::MakeSurfaceMesh(Eigen::Vector3d(a1, a2, a3), e1, e2, resolution);
}

TriangleMesh MakeLBracket(double arm_x, double arm_z, double thickness, double width, double cell) {
  constexpr std::string_view kWhat = "MakeLBracket";
  RequirePositive(kWhat, "arm_x", arm_x);
  RequirePositive(kWhat, "arm_z", arm_z);
  RequirePositive(kWhat, "thickness", thickness);
  RequirePositive(kWhat, "width", width);
  RequirePositive(kWhat, "cell", cell);
  if (thickness >= std::min(arm_x, arm_z)) {
    ThrowBadParameter(kWhat, "thickness", thickness, "< arm_x and < arm_z");
  }
  if (std::max({arm_x, arm_z, width}) / cell > 1000.0) ThrowBadParameter(kWhat, "cell", cell, "larger (over 1000 cells per side)");
  const std::vector<double> xs = internal::GridNodes({0.0, thickness, arm_x}, cell);
  const std::vector<double> zs = internal::GridNodes({0.0, thickness, arm_z}, cell);
  const int ix = static_cast<int>(std::find(xs.begin(), xs.end(), thickness) - xs.begin());
  const int iz = static_cast<int>(std::find(zs.begin(), zs.end(), thickness) - zs.begin());
  return internal::GridSolid(xs, internal::GridNodes({-0.5 * width, 0.5 * width}, cell), zs,
                             [&](int i, int, int k) { return i < ix || k < iz; });
}

}  // namespace dtgrasp::objects
