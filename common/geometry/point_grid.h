#pragma once
// A uniform hash grid over points, for "is any stored point within r of p" queries
// with r no larger than the cell size (welding, Poisson-disk sampling).

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace dtgrasp::geometry::internal {

class PointGrid {
 public:
  /// cell > 0, metres; queries look at the 27 cells around the query point, so they find
  /// every stored point within `cell` of it.
  explicit PointGrid(double cell) : cell_(cell) {}

  void Insert(std::uint32_t id, const Eigen::Vector3d& p) { cells_[KeyOf(p)].push_back(id); }

  /// Calls visit(id) for stored ids in the cells around p, in insertion order per cell,
  /// until visit returns true; returns whether it did.
  template <typename Visit>
  bool AnyNear(const Eigen::Vector3d& p, Visit&& visit) const {
    const Key k = KeyOf(p);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == cells_.end()) continue;
          for (std::uint32_t id : it->second)
            if (visit(id)) return true;
        }
    return false;
  }

 private:
  struct Key {
    std::int64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
      h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
      h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  Key KeyOf(const Eigen::Vector3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / cell_)), static_cast<std::int64_t>(std::floor(p.y() / cell_)),
            static_cast<std::int64_t>(std::floor(p.z() / cell_))};
  }

  double cell_;
  std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> cells_;
};

}  // namespace dtgrasp::geometry::internal
