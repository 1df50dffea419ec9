// The mug: a revolved cup with two holes in its outer wall and a handle tube stitched
// into them.
//
// The handle's arms leave the wall radially. The end cross-section of a radial tube,
// projected along x onto the cylinder x² + y² = R², is exactly where the tube meets the
// wall, so the tube's end rings are put there and become the holes' boundaries. Each
// hole is a block of wall cells removed from the revolved grid; the ring of wall
// vertices around the block and the tube's end ring are zipped together in the wall's
// (u = R θ, z) chart, where the zip is checked to be a valid triangulation (every
// triangle counter-clockwise, areas summing to the block minus the hole). The union is
// then one closed, self-intersection-free surface of genus 1.

#include <algorithm>
#include <cmath>

#include "objects/mesh_builders.h"
#include "objects/procedural.h"

namespace dtgrasp::objects {

using geometry::TriangleMesh;
using internal::ThrowBadParameter;

namespace {

constexpr double kPi = 3.141592653589793238462643383280;
constexpr std::string_view kWhat = "MugParams";

struct Chart {
  Eigen::Vector2d uv;  // (R θ, z) on the outer wall
  std::uint32_t id;    // mesh vertex
};

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
double Area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return Cross(b - a, c - a);
}
double LoopArea2(const std::vector<Chart>& loop) {
  double a = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) a += Cross(loop[i].uv, loop[(i + 1) % loop.size()].uv);
  return a;
}

// Triangulates the ring between `outer` and `inner` (both counter-clockwise, inner
// strictly inside outer, both star-shaped about `centre`) with outward (counter-clockwise)
// triangles, by the shortest-diagonal zip.
void Zip(const std::vector<Chart>& outer, const std::vector<Chart>& inner, const Eigen::Vector2d& centre,
         std::vector<geometry::Triangle>& out) {
  const auto start = [&](const std::vector<Chart>& loop) {
    std::size_t best = 0;
    double best_angle = 1e9;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d d = loop[i].uv - centre;
      const double a = std::abs(std::atan2(d.y(), d.x()));
      if (a < best_angle) best_angle = a, best = i;
    }
    return best;
  };
  const std::size_t no = outer.size(), ni = inner.size(), o0 = start(outer), i0 = start(inner);
  std::size_t i = 0, j = 0;
  double area2 = 0.0;
  while (i < no || j < ni) {
    const Chart& a = outer[(o0 + i) % no];
    const Chart& b = outer[(o0 + i + 1) % no];
    const Chart& h = inner[(i0 + j) % ni];
    const Chart& g = inner[(i0 + j + 1) % ni];
    const double area_outer = i < no ? Area2(a.uv, b.uv, h.uv) : 0.0;  // advance on outer
    const double area_inner = j < ni ? Area2(a.uv, g.uv, h.uv) : 0.0;  // advance on inner
    bool take_outer;
    if (area_outer > 0.0 && area_inner > 0.0) take_outer = (b.uv - h.uv).squaredNorm() <= (a.uv - g.uv).squaredNorm();
    else take_outer = area_outer > 0.0;
    DTGRASP_OBJECTS_CHECK(take_outer ? area_outer > 0.0 : area_inner > 0.0);
    if (take_outer) {
      out.push_back({a.id, b.id, h.id});
      area2 += area_outer;
      ++i;
    } else {
      out.push_back({a.id, g.id, h.id});
      area2 += area_inner;
      ++j;
    }
  }
  const double expected = LoopArea2(outer) - LoopArea2(inner);
  DTGRASP_OBJECTS_CHECK(std::abs(area2 - expected) <= 1e-9 * expected);
}

}  // namespace

void MugParams::Validate() const {
  const auto positive = [](std::string_view name, double v) { internal::RequirePositive(kWhat, name, v); };
  positive("outer_radius", outer_radius);
  positive("height", height);
  positive("wall", wall);
  positive("base", base);
  positive("handle_z", handle_z);
  positive("handle_reach", handle_reach);
  positive("handle_bend_radius", handle_bend_radius);
  positive("handle_thickness", handle_thickness);
  positive("handle_width", handle_width);
  internal::RequireSegments(kWhat, "segments", segments, 32);
  if (handle_segments < 8 || handle_segments % 2 != 0 || handle_segments > 256) {
    ThrowBadParameter(kWhat, "handle_segments", handle_segments, "even and in [8, 256]");
  }
  if (wall > 0.25 * outer_radius) ThrowBadParameter(kWhat, "wall", wall, "<= outer_radius / 4");
  if (base > 0.5 * height) ThrowBadParameter(kWhat, "base", base, "<= height / 2");
  if (handle_width > outer_radius) ThrowBadParameter(kWhat, "handle_width", handle_width, "<= outer_radius");
  const double a = 0.5 * handle_thickness, s = 2.0 * kPi * outer_radius / segments;
  if (handle_bend_radius - a < 2.0 * s + 0.5 * a) {
    ThrowBadParameter(kWhat, "handle_bend_radius", handle_bend_radius,
                      "larger than handle_thickness / 2 plus two wall cells (the arms' holes must not meet)");
  }
  const double lowest = 0.1 * outer_radius + 2.0 * s, highest = height - 0.5 * wall - 2.0 * s;
  if (handle_z - handle_bend_radius - a < lowest || handle_z + handle_bend_radius + a > highest) {
    ThrowBadParameter(kWhat, "handle_z", handle_z,
                      "such that the handle (handle_z ± (handle_bend_radius + handle_thickness / 2)) lies on the "
                      "straight outer wall");
  }
}

Eigen::Vector3d MugParams::HandleOpeningCentre() const {
  return {outer_radius + 0.5 * (handle_reach + handle_bend_radius - 0.5 * handle_thickness), 0.0, handle_z};
}

Eigen::Vector2d MugParams::HandleOpeningSize() const {
  const double a = 0.5 * handle_thickness;
  return {handle_reach + handle_bend_radius - a, 2.0 * (handle_bend_radius - a)};
}

TriangleMesh MakeMug(const MugParams& p) {
  p.Validate();
  const double R = p.outer_radius, a = 0.5 * p.handle_thickness, b = 0.5 * p.handle_width;
  const double rc = p.handle_bend_radius, L = p.handle_reach;
  const int n = p.segments, m = p.handle_segments;
  const double s = 2.0 * kPi * R / n;  // wall cell width
  const std::vector<Eigen::Vector2d> profile =
      internal::CupProfile(R, R, p.height, p.wall, p.base, 0.1 * R, std::min(0.125 * R, 0.5 * (p.height - p.base)), s);

  // The straight outer wall: consecutive profile points with r == R.
  int w0 = -1, w1 = -1;
  for (int i = 0; i < static_cast<int>(profile.size()); ++i) {
    if (profile[i].x() == R) {
      if (w0 < 0) w0 = i;
      w1 = i;
    }
  }
  DTGRASP_OBJECTS_CHECK(w0 >= 0 && w1 > w0);

  // Hole blocks: wall cells k in [-K, K), strips [j0, j1) around each arm's height.
  const double du = s, u_half = R * std::asin(b / R);
  const int K = static_cast<int>(std::ceil((u_half + 0.5 * du) / du));
  struct Block {
    double z;  // arm centre line height
    int j0, j1;
  };
  const double dv = (profile[w1].y() - profile[w0].y()) / (w1 - w0);
  std::vector<Block> blocks;
  for (double z : {p.handle_z + rc, p.handle_z - rc}) {
    Block blk{z, -1, -1};
    for (int i = w0; i <= w1; ++i) {
      if (profile[i].y() <= z - a - 0.5 * dv) blk.j0 = i;
      if (blk.j1 < 0 && profile[i].y() >= z + a + 0.5 * dv) blk.j1 = i;
    }
    DTGRASP_OBJECTS_CHECK(blk.j0 >= w0 && blk.j1 > blk.j0 && blk.j1 <= w1);
    blocks.push_back(blk);
  }
  DTGRASP_OBJECTS_CHECK(blocks[1].j1 < blocks[0].j0);
  DTGRASP_OBJECTS_CHECK(2 * K < n);
  const auto skip = [&](int strip, int k) {
    for (const Block& blk : blocks)
      if (strip >= blk.j0 && strip < blk.j1 && (k + K) % n < 2 * K) return true;
    return false;
  };
  geometry::RingStack cup = internal::Revolve(profile, n, skip);
  TriangleMesh& mesh = cup.mesh;
  for (int i = w0; i <= w1; ++i) DTGRASP_OBJECTS_CHECK(cup.count[i] == n);

  // Handle centre line in the x-z plane: out along the top arm, a half circle about
  // (R + L, handle_z), back along the bottom arm. Nodes with unit tangents.
  std::vector<Eigen::Vector2d> centre, tangent;  // (x, z)
  const int n_arm = std::max(1, static_cast<int>(std::lround(L / s)));
  const int n_bend = std::max(6, static_cast<int>(std::lround(kPi * rc / s)));
  for (int i = 0; i < n_arm; ++i) {
    centre.emplace_back(R + L * i / n_arm, p.handle_z + rc);
    tangent.emplace_back(1.0, 0.0);
  }
  for (int i = 0; i <= n_bend; ++i) {
    const double alpha = 0.5 * kPi - kPi * i / n_bend;
    centre.emplace_back(R + L + rc * std::cos(alpha), p.handle_z + rc * std::sin(alpha));
    tangent.emplace_back(std::sin(alpha), -std::cos(alpha));
  }
  for (int i = n_arm - 1; i >= 0; --i) {
    centre.emplace_back(R + L * i / n_arm, p.handle_z - rc);
    tangent.emplace_back(-1.0, 0.0);
  }
  const int rings = static_cast<int>(centre.size());
  const auto tube_first = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int i = 0; i < rings; ++i) {
    // Frame (t, nrm, y) right-handed; the cross-section ellipse has a along nrm, b along y.
    const Eigen::Vector3d c(centre[i].x(), 0.0, centre[i].y());
    const Eigen::Vector3d nrm(tangent[i].y(), 0.0, -tangent[i].x());
    for (int k = 0; k < m; ++k) {
      const double phi = 2.0 * kPi * k / m;
      Eigen::Vector3d q = c + a * std::cos(phi) * nrm + b * std::sin(phi) * Eigen::Vector3d::UnitY();
      if (i == 0 || i == rings - 1) q.x() = std::sqrt(R * R - q.y() * q.y());  // onto the wall
      mesh.vertices.push_back(q);
    }
  }
  const auto tube = [&](int i, int k) { return tube_first + static_cast<std::uint32_t>(i * m + (k % m)); };
  for (int i = 0; i + 1 < rings; ++i) {
    for (int k = 0; k < m; ++k) {
      mesh.triangles.push_back({tube(i, k), tube(i, k + 1), tube(i + 1, k + 1)});
      mesh.triangles.push_back({tube(i, k), tube(i + 1, k + 1), tube(i + 1, k)});
    }
  }

  // Zip each hole: the ring of wall vertices around the block to the tube's end ring.
  const auto wall_chart = [&](int ring, int k) {
    return Chart{{R * 2.0 * kPi * k / n, profile[ring].y()}, cup.Vertex(ring, k)};
  };
  for (int h = 0; h < 2; ++h) {
    const Block& blk = blocks[h];
    std::vector<Chart> outer;
    for (int k = -K; k < K; ++k) outer.push_back(wall_chart(blk.j0, k));
    for (int j = blk.j0; j < blk.j1; ++j) outer.push_back(wall_chart(j, K));
    for (int k = K; k > -K; --k) outer.push_back(wall_chart(blk.j1, k));
    for (int j = blk.j1; j > blk.j0; --j) outer.push_back(wall_chart(j, -K));
    std::vector<Chart> inner;
    const int ring = h == 0 ? 0 : rings - 1;
    for (int k = 0; k < m; ++k) {
      const Eigen::Vector3d& q = mesh.vertices[tube(ring, k)];
      inner.push_back({{R * std::atan2(q.y(), q.x()), q.z()}, tube(ring, k)});
    }
    if (LoopArea2(inner) < 0.0) std::reverse(inner.begin(), inner.end());
    DTGRASP_OBJECTS_CHECK(LoopArea2(outer) > 0.0);
    Zip(outer, inner, {0.0, blk.z}, mesh.triangles);
  }
  internal::DropUnusedVertices(mesh);  // the wall vertices inside the holes
  return std::move(cup.mesh);
}

}  // namespace dtgrasp::objects
