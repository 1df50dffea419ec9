#include "geometry/ring_stack.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dtgrasp::geometry {

std::uint32_t RingStack::Vertex(int ring, int k) const {
  const int c = count[ring];
  return first[ring] + static_cast<std::uint32_t>(((k % c) + c) % c);
}

RingStack BuildRingStack(const std::vector<int>& count,
                         const std::function<Eigen::Vector3d(int ring, int k)>& position,
                         const std::function<bool(int strip, int k)>& skip) {
  const int rings = static_cast<int>(count.size());
  if (rings < 2) throw std::invalid_argument("BuildRingStack: " + std::to_string(rings) + " rings (at least 2)");
  RingStack s;
  s.count = count;
  for (int i = 0; i < rings; ++i) {
    if (count[i] < 1 || (count[i] == 1 && i != 0 && i != rings - 1)) {
      throw std::invalid_argument("BuildRingStack: ring " + std::to_string(i) + " has " + std::to_string(count[i]) +
                                  " vertices (poles, 1 vertex, only at the ends)");
    }
    s.first.push_back(static_cast<std::uint32_t>(s.mesh.vertices.size()));
    for (int k = 0; k < count[i]; ++k) s.mesh.vertices.push_back(position(i, k));
  }
  auto& tris = s.mesh.triangles;
  for (int i = 0; i + 1 < rings; ++i) {
    const int a = count[i], b = count[i + 1];
    const auto A = [&](int k) { return s.Vertex(i, k); };
    const auto B = [&](int k) { return s.Vertex(i + 1, k); };
    if (a == 1) {
      if (b == 1) throw std::invalid_argument("BuildRingStack: two poles next to each other");
      for (int k = 0; k < b; ++k) tris.push_back({A(0), B(k + 1), B(k)});
    } else if (b == 1) {
      for (int k = 0; k < a; ++k) tris.push_back({A(k), A(k + 1), B(0)});
    } else if (a == b) {
      for (int k = 0; k < a; ++k) {
        if (skip && skip(i, k)) continue;
        tris.push_back({A(k), A(k + 1), B(k + 1)});
        tris.push_back({A(k), B(k + 1), B(k)});
      }
    } else if (a == 2 * b) {
      for (int j = 0; j < b; ++j) {
        tris.push_back({A(2 * j), A(2 * j + 1), B(j)});
        tris.push_back({A(2 * j + 1), A(2 * j + 2), B(j + 1)});
        tris.push_back({A(2 * j + 1), B(j + 1), B(j)});
      }
    } else {
      if (b != 2 * a) {
        throw std::invalid_argument("BuildRingStack: rings " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                    " have " + std::to_string(a) + " and " + std::to_string(b) +
                                    " vertices (equal or a factor 2 apart)");
      }
      for (int j = 0; j < a; ++j) {
        tris.push_back({A(j), A(j + 1), B(2 * j + 1)});
        tris.push_back({A(j), B(2 * j + 1), B(2 * j)});
        tris.push_back({A(j + 1), B(2 * j + 2), B(2 * j + 1)});
      }
    }
  }
  return s;
}

std::vector<int> RingCounts(const std::vector<double>& scale, int segments) {
  int kmax = 0;
  while (segments % (2 << kmax) == 0 && segments / (2 << kmax) >= 6) ++kmax;
  const int n = static_cast<int>(scale.size());
  std::vector<int> k(n, 0);
  std::vector<bool> pole(n, false);
  for (int i = 0; i < n; ++i) {
    if (scale[i] <= 0.0) {
      pole[i] = true;
      continue;
    }
    while (k[i] < kmax && static_cast<double>(2 << k[i]) * scale[i] <= 1.4) ++k[i];
  }
  for (int i = 1; i < n; ++i)
    if (!pole[i] && !pole[i - 1]) k[i] = std::min(k[i], k[i - 1] + 1);
  for (int i = n - 2; i >= 0; --i)
    if (!pole[i] && !pole[i + 1]) k[i] = std::min(k[i], k[i + 1] + 1);
  std::vector<int> count(n);
  for (int i = 0; i < n; ++i) count[i] = pole[i] ? 1 : segments >> k[i];
  return count;
}

}  // namespace dtgrasp::geometry
