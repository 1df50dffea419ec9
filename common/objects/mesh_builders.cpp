#include "objects/mesh_builders.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dtgrasp::objects::internal {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kPi = 3.141592653589793238462643383280;
}  // namespace

void ThrowBadParameter(std::string_view what, std::string_view name, double value,
                       std::string_view rule) {
  std::ostringstream msg;
  msg << what << ": " << name << " = " << value << " must be " << rule;
  throw std::invalid_argument(msg.str());
}

void RequirePositive(std::string_view what, std::string_view name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) ThrowBadParameter(what, name, value, "finite and > 0");
}

void RequireSegments(std::string_view what, std::string_view name, int segments, int minimum) {
  if (segments < minimum || segments % 8 != 0) {
    ThrowBadParameter(what, name, segments, "a multiple of 8 and >= " + std::to_string(minimum));
  }
}

void Check(bool ok, const char* condition, const char* file, int line) {
  if (ok) return;
  std::fprintf(stderr, "%s:%d: dtgrasp_objects invariant failed: %s\n", file, line, condition);
  std::abort();
}

geometry::RingStack Revolve(const std::vector<Eigen::Vector2d>& profile_rz, int segments,
                  const std::function<bool(int strip, int k)>& skip) {
  double r_max = 0.0;
  for (const auto& p : profile_rz) r_max = std::max(r_max, p.x());
  DTGRASP_OBJECTS_CHECK(r_max > 0.0);
  std::vector<double> scale;
  scale.reserve(profile_rz.size());
  for (const auto& p : profile_rz) scale.push_back(p.x() / r_max);
  const std::vector<int> count = geometry::RingCounts(scale, segments);
  return geometry::BuildRingStack(
      count,
      [&](int ring, int k) -> Eigen::Vector3d {
        const Eigen::Vector2d& p = profile_rz[ring];
        if (count[ring] == 1) return {0.0, 0.0, p.y()};
        const double theta = kTwoPi * k / count[ring];
        return {p.x() * std::cos(theta), p.x() * std::sin(theta), p.y()};
      },
      skip);
}

void DropUnusedVertices(geometry::TriangleMesh& mesh) {
  std::vector<std::uint32_t> remap(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t) remap[v] = 1;
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < remap.size(); ++i) {
    if (!remap[i]) continue;
    mesh.vertices[next] = mesh.vertices[i];
    remap[i] = next++;
  }
  mesh.vertices.resize(next);
  for (auto& t : mesh.triangles)
    for (std::uint32_t& v : t) v = remap[v];
}

// --- profiles ---------------------------------------------------------------------------

void ProfileBuilder::Push(const Eigen::Vector2d& p) {
  // Merge points closer than a tenth of the spacing (e.g. two fillets meeting on a rim):
  // they would make sliver rings. The start point (a pole) never moves.
  const double tol = 0.1 * spacing_;
  if ((p - points_.back()).norm() < tol) {
    if (points_.size() > 1 && p.x() != 0.0) points_.back() = 0.5 * (points_.back() + p);
    else if (points_.size() > 1) points_.back() = p;  // keep an axis end point exact
    return;
  }
  points_.push_back(p);
}

void ProfileBuilder::LineTo(const Eigen::Vector2d& p, double spacing) {
  const double sp = spacing > 0.0 ? spacing : spacing_;
  const Eigen::Vector2d a = points_.back();
  const double len = (p - a).norm();
  const long n = std::max(1L, std::lround(len / sp));
  for (long i = 1; i < n; ++i) Push(a + (p - a) * (static_cast<double>(i) / static_cast<double>(n)));
  Push(p);
}

void ProfileBuilder::ArcTo(const Eigen::Vector2d& centre, const Eigen::Vector2d& end, bool ccw) {
  const Eigen::Vector2d a = points_.back();
  // The start may have been merged with a close neighbour (Push): blend the radius.
  const double rho0 = (a - centre).norm(), rho1 = (end - centre).norm();
  const double rho = 0.5 * (rho0 + rho1);
  const double a0 = std::atan2(a.y() - centre.y(), a.x() - centre.x());
  const double a1 = std::atan2(end.y() - centre.y(), end.x() - centre.x());
  double sweep = a1 - a0;
  if (ccw) {
    while (sweep <= 0.0) sweep += kTwoPi;
  } else {
    while (sweep >= 0.0) sweep -= kTwoPi;
  }
  const long n = std::max({1L, static_cast<long>(std::ceil(std::abs(sweep) / (kPi / 6.0) - 1e-9)),
                           std::lround(rho * std::abs(sweep) / spacing_)});
  for (long i = 1; i < n; ++i) {
    const double w = static_cast<double>(i) / static_cast<double>(n);
    const double t = a0 + sweep * w;
    Push(centre + (rho0 + (rho1 - rho0) * w) * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  Push(end);
}

void ProfileBuilder::CurveTo(const std::function<Eigen::Vector2d(double t)>& f) {
  constexpr int kSamples = 2000;
  std::vector<double> s(kSamples + 1, 0.0);
  Eigen::Vector2d prev = f(0.0);
  for (int i = 1; i <= kSamples; ++i) {
    const Eigen::Vector2d p = f(static_cast<double>(i) / kSamples);
    s[i] = s[i - 1] + (p - prev).norm();
    prev = p;
  }
  const long n = std::max(1L, std::lround(s.back() / spacing_));
  int j = 0;
  for (long i = 1; i < n; ++i) {
    const double target = s.back() * static_cast<double>(i) / static_cast<double>(n);
    while (s[j + 1] < target) ++j;
    const double w = (target - s[j]) / (s[j + 1] - s[j]);
    Push(f((j + w) / kSamples));
  }
  Push(f(1.0));
}

void ProfileBuilder::Corners(const std::vector<Eigen::Vector2d>& corners,
                             const std::vector<double>& fillet) {
  DTGRASP_OBJECTS_CHECK(corners.size() == fillet.size() && !corners.empty());
  std::vector<Eigen::Vector2d> q{points_.back()};
  q.insert(q.end(), corners.begin(), corners.end());
  const std::size_t m = q.size();
  struct Round {
    Eigen::Vector2d t1, t2, centre;
    bool ccw = true;
    double tangent = 0.0;
  };
  std::vector<Round> round(m);
  for (std::size_t i = 1; i + 1 < m; ++i) {
    const double rho = fillet[i - 1];
    round[i].t1 = round[i].t2 = q[i];
    if (rho <= 0.0) continue;
    const Eigen::Vector2d u1 = (q[i] - q[i - 1]).normalized();
    const Eigen::Vector2d u2 = (q[i + 1] - q[i]).normalized();
    const double cross = u1.x() * u2.y() - u1.y() * u2.x();
    const double phi = std::atan2(std::abs(cross), u1.dot(u2));
    Round& r = round[i];
    r.ccw = cross > 0.0;
    r.tangent = rho * std::tan(0.5 * phi);
    r.t1 = q[i] - u1 * r.tangent;
    r.t2 = q[i] + u2 * r.tangent;
    const Eigen::Vector2d n1 = r.ccw ? Eigen::Vector2d(-u1.y(), u1.x()) : Eigen::Vector2d(u1.y(), -u1.x());
    r.centre = r.t1 + rho * n1;
  }
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double len = (q[i + 1] - q[i]).norm();
    if (round[i].tangent + round[i + 1].tangent > len * (1.0 + 1e-9)) {
      std::ostringstream msg;
      msg << "profile: fillets at corners (" << q[i].x() << ", " << q[i].y() << ") and ("
          << q[i + 1].x() << ", " << q[i + 1].y() << ") do not fit on the side between them";
      throw std::invalid_argument(msg.str());
    }
  }
  for (std::size_t i = 1; i + 1 < m; ++i) {
    LineTo(round[i].t1);
    if (round[i].tangent > 0.0) ArcTo(round[i].centre, round[i].t2, round[i].ccw);
  }
  LineTo(q[m - 1]);
}

// --- grid solids ------------------------------------------------------------------------

std::vector<double> GridNodes(const std::vector<double>& breakpoints, double spacing) {
  DTGRASP_OBJECTS_CHECK(breakpoints.size() >= 2 && spacing > 0.0);
  std::vector<double> nodes{breakpoints.front()};
  for (std::size_t i = 0; i + 1 < breakpoints.size(); ++i) {
    const double a = breakpoints[i], b = breakpoints[i + 1];
    DTGRASP_OBJECTS_CHECK(b > a);
    const long n = std::max(1L, std::lround((b - a) / spacing));
    for (long j = 1; j < n; ++j) nodes.push_back(a + (b - a) * static_cast<double>(j) / static_cast<double>(n));
    nodes.push_back(b);
  }
  return nodes;
}

geometry::TriangleMesh GridSolid(const std::vector<double>& xs, const std::vector<double>& ys,
                                 const std::vector<double>& zs,
                                 const std::function<bool(int i, int j, int k)>& inside) {
  const int nx = static_cast<int>(xs.size()) - 1;
  const int ny = static_cast<int>(ys.size()) - 1;
  const int nz = static_cast<int>(zs.size()) - 1;
  DTGRASP_OBJECTS_CHECK(nx >= 1 && ny >= 1 && nz >= 1);
  geometry::TriangleMesh mesh;
  std::vector<std::int64_t> id(static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1), -1);
  const auto node = [&](int i, int j, int k) -> std::uint32_t {
    std::int64_t& slot = id[(static_cast<std::size_t>(k) * (ny + 1) + j) * (nx + 1) + i];
    if (slot < 0) {
      slot = static_cast<std::int64_t>(mesh.vertices.size());
      mesh.vertices.emplace_back(xs[i], ys[j], zs[k]);
    }
    return static_cast<std::uint32_t>(slot);
  };
  const auto in = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && inside(i, j, k);
  };
  // q0..q3 counter-clockwise about the +axis normal; flipped when the solid is above.
  const auto quad = [&](bool solid_below, std::uint32_t q0, std::uint32_t q1, std::uint32_t q2,
                        std::uint32_t q3) {
    if (!solid_below) std::swap(q1, q3);
    mesh.triangles.push_back({q0, q1, q2});
    mesh.triangles.push_back({q0, q2, q3});
  };
  for (int i = 0; i <= nx; ++i)
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        const bool below = in(i - 1, j, k), above = in(i, j, k);
        if (below != above) quad(below, node(i, j, k), node(i, j + 1, k), node(i, j + 1, k + 1), node(i, j, k + 1));
      }
  for (int j = 0; j <= ny; ++j)
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        const bool below = in(i, j - 1, k), above = in(i, j, k);
        if (below != above) quad(below, node(i, j, k), node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j, k));
      }
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const bool below = in(i, j, k - 1), above = in(i, j, k);
        if (below != above) quad(below, node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k));
      }
  return mesh;
}

}  // namespace dtgrasp::objects::internal
