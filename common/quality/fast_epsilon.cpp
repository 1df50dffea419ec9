// Exact ε without the full hull: grow an inner polytope K ⊆ P = conv(W) toward the
// origin (Zheng 2013; the EPA idea), described in docs/fast-epsilon.md §2.
//
// K starts as a 6-simplex of input points. Each round takes K's facet F* whose plane is
// closest to the origin (smallest signed distance b*), asks for the support point s of
// P in F*'s normal direction, and either stops — h(n*) = max_i n*·w_i is within the
// tolerance of b*, so F*'s plane supports P and b* ≤ ε ≤ h(n*) — or adds s to K by a
// local beneath-beyond update (delete the facets s sees, cone the horizon to s).
// K ⊆ P always, so min b over K's facets is a lower bound on ε while positive; the stop
// makes it exact. Every non-stopping round adds an input point strictly outside K, so
// there are at most N − 7 rounds.
//
// Pitfalls handled (docs/fast-epsilon.md §2): one tolerance for "beyond" and for the stop (the
// stop test for F* is the visibility test for F*, so a round can never find nothing to
// do); planes computed relative to an interior reference point c (the initial simplex's
// centroid, inside K for ever), never the origin; ties broken by the smallest index
// (support point) and the smallest facet id (heap) so the run is deterministic. Any
// inconsistency (a support point that is already a vertex, a broken horizon, a plane
// closer to c than the initial simplex allows) returns !ok and the caller asks qhull.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "quality/internal.h"

namespace dtgrasp::quality::internal {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Facets beyond this many mean a pathological input; qhull takes over (≈ 60 MB).
constexpr std::size_t kMaxFacets = 500000;
/// Ridge keys pack four vertex indices in 16 bits each.
constexpr Eigen::Index kMaxWrenches = 65535;
/// A plane from the pencil through a horizon ridge is kept if it passes within this·s of
/// all six vertices (else it is recomputed by LU). Ten times below kVisibleTolerance, and
/// at the nearest facet the error in b is at most this plus a second-order term (the
/// origin's foot point lies inside the facet).
constexpr double kPlaneResidual = 1e-13;

struct Facet {
  std::array<int, 6> v;   ///< vertex (column) indices, ascending
  std::array<int, 6> nb;  ///< nb[k]: the facet across the ridge opposite v[k]
  Vector6d n;             ///< outward unit normal
  double b = 0.0;         ///< the plane is n·x = b: the origin's signed distance inside
  double above = 0.0;     ///< n·s − b for this round's support point s (valid if stamp == round)
  int stamp = -1;         ///< last round whose visibility search looked at this facet
  bool visible = false;
  bool alive = true;
};

struct RidgeEntry {
  std::uint64_t key;  ///< the ridge's four vertices other than s, 16 bits each
  int facet;
  int slot;
};

/// Per-thread scratch kept between calls, so a call does not allocate once warm.
struct Workspace {
  std::vector<Facet> facets;
  std::vector<std::pair<double, int>> heap;  ///< (b, id), min-heap by b then id
  std::vector<char> used;
  Eigen::VectorXd scores;
  std::vector<int> visible_list;
  std::vector<int> stack;
  std::vector<int> created;
  std::vector<RidgeEntry> table;  ///< open-addressing hash of ridges
  std::vector<char> table_state;  ///< 0 empty, 1 one facet seen, 2 paired
};

double Dot(const Vector6d& n, const WrenchMatrix& w, int i) {
  const double* x = w.col(i).data();
  return n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + n[3] * x[3] + n[4] * x[4] + n[5] * x[5];
}

/// The plane through the facet's six vertices, oriented away from c:
/// (w_vj − c)·a = 1 for all j, n = a/|a|, b = n·c + 1/|a|. Returns the distance 1/|a|
/// of c from the plane, or a non-positive/non-finite value if the system is singular.
double SetPlane(const WrenchMatrix& w, const Vector6d& c, Facet& f) {
  Matrix6d m;
  for (int j = 0; j < 6; ++j) m.row(j) = (w.col(f.v[j]) - c).transpose();
  const Vector6d a = m.partialPivLu().solve(Vector6d::Ones());
  const double norm = a.norm();
  if (!std::isfinite(norm) || norm <= 0.0) return -1.0;
  f.n = a / norm;
  f.b = f.n.dot(c) + 1.0 / norm;
  return 1.0 / norm;
}

/// The plane of the new facet (ridge of F and G) ∪ {s}, from the pencil of planes through
/// the ridge: P_new = P_F(s)·P_G − P_G(s)·P_F with P(x) = n·x − b, which vanishes on the
/// ridge and at s. O(6) instead of an LU; kept only if it passes within `residual` of
/// all six vertices and keeps c at least `min_distance` inside. Returns false otherwise.
bool PencilPlane(const WrenchMatrix& w, const Vector6d& c, const Facet& f, const Facet& g, double residual,
                 double min_distance, Facet& nf) {
  const double df = f.above;  // > tau: F sees s
  const double dg = g.above;  // ≤ tau: G does not
  const Vector6d m = df * g.n - dg * f.n;
  const double norm = m.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  nf.n = m / norm;
  nf.b = (df * g.b - dg * f.b) / norm;
  if (!(nf.b - nf.n.dot(c) >= min_distance)) return false;
  for (int j = 0; j < 6; ++j) {
    if (!(std::abs(Dot(nf.n, w, nf.v[j]) - nf.b) <= residual)) return false;
  }
  return true;
}

void HeapPush(std::vector<std::pair<double, int>>& heap, double b, int id) {
  heap.emplace_back(b, id);
  std::push_heap(heap.begin(), heap.end(), std::greater<>());
}

}  // namespace

double WrenchScale(const WrenchMatrix& w) {
  return w.cols() == 0 ? 0.0 : w.colwise().norm().maxCoeff();
}

std::optional<std::array<int, 7>> InitialSimplex(const WrenchMatrix& w, double scale) {
  const double tol = kAffineTolerance * scale;
  const Eigen::Index n = w.cols();
  std::array<int, 7> chosen{};
  // Start at the point farthest from the mean, then pivoted (modified) Gram–Schmidt on
  // the differences: each next point is the one farthest from the affine hull so far.
  const Vector6d mean = w.rowwise().mean();
  int first = 0;
  double best = -1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = (w.col(i) - mean).squaredNorm();
    if (d > best) {
      best = d;
      first = static_cast<int>(i);
    }
  }
  chosen[0] = first;
  WrenchMatrix r = w.colwise() - w.col(first);
  Matrix6d basis;
  for (int k = 1; k < 7; ++k) {
    int pick = -1;
    double height2 = -1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = r.col(i).squaredNorm();
      if (d > height2) {
        height2 = d;
        pick = static_cast<int>(i);
      }
    }
    if (!(std::sqrt(height2) > tol)) return std::nullopt;
    Vector6d q = r.col(pick) / std::sqrt(height2);
    // Second orthogonalisation pass keeps the basis orthonormal to round-off.
    for (int j = 0; j < k - 1; ++j) q -= basis.col(j).dot(q) * basis.col(j);
    q.normalize();
    basis.col(k - 1) = q;
    r -= q * (q.transpose() * r);
    chosen[k] = pick;
  }
  return chosen;
}

FastOutcome FastEpsilon(const WrenchMatrix& w, const std::array<int, 7>& simplex, double scale) {
  FastOutcome out;
  const Eigen::Index n_points = w.cols();
  if (n_points > kMaxWrenches) {
    out.message = "more wrenches than the fast method indexes";
    return out;
  }
  const double tau = kVisibleTolerance * scale;
  const double tau_closure = kClosureTolerance * scale;
  const double residual = kPlaneResidual * scale;

  static thread_local Workspace ws;
  // After a pathological run, give the memory back rather than keep it for the thread.
  struct Trim {
    Workspace& ws;
    ~Trim() {
      if (ws.facets.capacity() > (std::size_t{1} << 16)) {
        std::vector<Facet>().swap(ws.facets);
        std::vector<std::pair<double, int>>().swap(ws.heap);
      }
    }
  } trim{ws};
  std::vector<Facet>& facets = ws.facets;
  facets.clear();
  ws.heap.clear();
  ws.used.assign(static_cast<std::size_t>(n_points), 0);
  ws.scores.resize(n_points);

  Vector6d c = Vector6d::Zero();
  for (int i : simplex) c += w.col(i);
  c /= 7.0;

  std::array<int, 7> sorted = simplex;
  std::sort(sorted.begin(), sorted.end());
  // Facet i omits sorted[i]; facets i and j share the ridge that omits both.
  double rho0 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 7; ++i) {
    Facet f;
    int k = 0;
    for (int j = 0; j < 7; ++j) {
      if (j == i) continue;
      f.v[k] = sorted[j];
      f.nb[k] = j;
      ++k;
    }
    const double d = SetPlane(w, c, f);
    if (!(d > 0.0)) {
      out.message = "singular initial simplex";
      return out;
    }
    rho0 = std::min(rho0, d);
    facets.push_back(f);
    ws.used[static_cast<std::size_t>(sorted[i])] = 1;
  }
  // Every facet plane of K ⊇ the initial simplex is at least rho0 from c; a computed
  // plane much closer than that is round-off garbage.
  const double min_plane_distance = 0.5 * rho0;
  for (int i = 0; i < 7; ++i) HeapPush(ws.heap, facets[static_cast<std::size_t>(i)].b, i);
  int alive = 7;

  for (int round = 0;; ++round) {
    int top = -1;
    while (!ws.heap.empty()) {
      std::pop_heap(ws.heap.begin(), ws.heap.end(), std::greater<>());
      const int id = ws.heap.back().second;
      ws.heap.pop_back();
      if (facets[static_cast<std::size_t>(id)].alive) {
        top = id;
        break;
      }
    }
    if (top < 0) {
      out.message = "no facet left";
      return out;
    }
    out.iterations = round;
    out.facets_created = static_cast<int>(facets.size());
    out.facets_final = alive;

    // Support point in direction n_top; the first of equal maxima.
    auto support = [&](const Vector6d& n, double& h) {
      ws.scores.noalias() = w.transpose() * n;
      int best = 0;
      h = ws.scores[0];
      for (Eigen::Index i = 1; i < n_points; ++i) {
        if (ws.scores[i] > h) {
          h = ws.scores[i];
          best = static_cast<int>(i);
        }
      }
      return best;
    };
    double h = 0.0;
    int s = support(facets[static_cast<std::size_t>(top)].n, h);
    if (h <= tau_closure) {
      // P lies in {n_top·x ≤ h ≤ ~0}: the origin is not strictly inside.
      out.ok = true;
      out.signed_distance = h;
      return out;
    }
    if (h - facets[static_cast<std::size_t>(top)].b <= tau) {
      // Candidate stop. The plane may come from the pencil update: recompute it from its
      // vertices and test again, so the certificate and ε rest on an LU plane.
      Facet& f = facets[static_cast<std::size_t>(top)];
      Facet exact = f;
      if (!(SetPlane(w, c, exact) >= min_plane_distance)) {
        out.message = "ill-conditioned nearest facet";
        return out;
      }
      double h_exact = 0.0;
      const int s_exact = support(exact.n, h_exact);
      if (h_exact - exact.b <= tau) {
        // F*'s plane supports P (to tau): b* ≤ ε ≤ h.
        out.ok = true;
        out.signed_distance = h_exact <= tau_closure ? h_exact : exact.b;
        return out;
      }
      f.n = exact.n;
      f.b = exact.b;
      if (exact.n.dot(w.col(s_exact)) - exact.b > tau) {
        s = s_exact;
        h = h_exact;
      } else {  // not beyond with either plane: try again with the exact one
        HeapPush(ws.heap, f.b, top);
        continue;
      }
    }
    if (ws.used[static_cast<std::size_t>(s)]) {
      out.message = "support point is already a vertex";
      return out;
    }

    // Facets that see s: a connected set containing top (depth-first over neighbours).
    ws.visible_list.clear();
    ws.stack.clear();
    {
      Facet& f = facets[static_cast<std::size_t>(top)];
      f.stamp = round;
      f.visible = true;
      f.above = h - f.b;
    }
    ws.visible_list.push_back(top);
    ws.stack.push_back(top);
    while (!ws.stack.empty()) {
      const int fi = ws.stack.back();
      ws.stack.pop_back();
      for (int k = 0; k < 6; ++k) {
        const int g = facets[static_cast<std::size_t>(fi)].nb[k];
        Facet& fg = facets[static_cast<std::size_t>(g)];
        if (fg.stamp == round) continue;
        fg.stamp = round;
        fg.above = Dot(fg.n, w, s) - fg.b;
        fg.visible = fg.above > tau;
        if (fg.visible) {
          ws.visible_list.push_back(g);
          ws.stack.push_back(g);
        }
      }
    }
    if (static_cast<int>(ws.visible_list.size()) >= alive) {
      out.message = "every facet sees the support point";
      return out;
    }

    // One new facet per horizon ridge: the ridge plus s.
    ws.created.clear();
    for (const int fi : ws.visible_list) {
      for (int k = 0; k < 6; ++k) {
        const int g = facets[static_cast<std::size_t>(fi)].nb[k];
        if (facets[static_cast<std::size_t>(g)].visible && facets[static_cast<std::size_t>(g)].stamp == round) continue;
        Facet nf;
        nf.v = facets[static_cast<std::size_t>(fi)].v;
        nf.v[k] = s;
        std::sort(nf.v.begin(), nf.v.end());
        nf.nb.fill(-1);
        const int id = static_cast<int>(facets.size());
        for (int j = 0; j < 6; ++j) {
          if (nf.v[j] == s) nf.nb[j] = g;
        }
        bool relinked = false;
        for (int& x : facets[static_cast<std::size_t>(g)].nb) {
          if (x == fi) {
            x = id;
            relinked = true;
            break;
          }
        }
        if (!relinked) {
          out.message = "broken adjacency at the horizon";
          return out;
        }
        if (!PencilPlane(w, c, facets[static_cast<std::size_t>(fi)], facets[static_cast<std::size_t>(g)], residual,
                         min_plane_distance, nf) &&
            !(SetPlane(w, c, nf) >= min_plane_distance)) {
          out.message = "ill-conditioned new facet";
          return out;
        }
        facets.push_back(nf);
        ws.created.push_back(id);
      }
    }
    if (facets.size() > kMaxFacets) {
      out.message = "facet limit reached";
      return out;
    }

    // Link the new facets to each other: the ridge opposite v[k] ≠ s contains s and the
    // four other vertices; each such ridge is shared by exactly two new facets.
    const std::size_t entries = ws.created.size() * 5;
    std::size_t table_size = 16;
    while (table_size < 2 * entries) table_size *= 2;
    const int shift = 64 - std::countr_zero(table_size);
    ws.table.resize(table_size);
    ws.table_state.assign(table_size, 0);
    std::size_t paired = 0;
    for (const int id : ws.created) {
      const Facet& nf = facets[static_cast<std::size_t>(id)];
      for (int k = 0; k < 6; ++k) {
        if (nf.v[k] == s) continue;
        std::uint64_t key = 0;
        for (int j = 0; j < 6; ++j) {
          if (j == k || nf.v[j] == s) continue;
          key = (key << 16) | static_cast<std::uint64_t>(nf.v[j]);
        }
        std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift);
        while (ws.table_state[slot] != 0 && ws.table[slot].key != key) slot = (slot + 1) & (table_size - 1);
        if (ws.table_state[slot] == 0) {
          ws.table[slot] = {key, id, k};
          ws.table_state[slot] = 1;
        } else if (ws.table_state[slot] == 1) {
          const RidgeEntry& other = ws.table[slot];
          facets[static_cast<std::size_t>(other.facet)].nb[other.slot] = id;
          facets[static_cast<std::size_t>(id)].nb[k] = other.facet;
          ws.table_state[slot] = 2;
          ++paired;
        } else {
          out.message = "a ridge of the horizon cone has three facets";
          return out;
        }
      }
    }
    if (2 * paired != entries) {
      out.message = "horizon is not a closed ridge cycle";
      return out;
    }

    for (const int fi : ws.visible_list) facets[static_cast<std::size_t>(fi)].alive = false;
    for (const int id : ws.created) HeapPush(ws.heap, facets[static_cast<std::size_t>(id)].b, id);
    alive += static_cast<int>(ws.created.size()) - static_cast<int>(ws.visible_list.size());
    ws.used[static_cast<std::size_t>(s)] = 1;
  }
}

}  // namespace dtgrasp::quality::internal
