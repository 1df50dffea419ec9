#pragma once
// Symmetric mean surface distance between two superquadrics, from dense samples of both:
// blind to the superquadric's own symmetries (axis permutations, e.g. a1 <-> a2 with a
// quarter turn), so a fit can be compared with the truth without matching parameters.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <nanoflann.hpp>

#include "superquadric/superquadric.h"

namespace dtgrasp::superquadric::testing {

class SampleCloud {
 public:
  explicit SampleCloud(std::vector<SurfaceSample> samples)
      : samples_(std::move(samples)), tree_(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}

  // nanoflann dataset interface.
  std::size_t kdtree_get_point_count() const { return samples_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return samples_[i].p_O[static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }

  /// Distance from p to the sampled surface, refined by the tangent planes of the k
  /// nearest samples (second-order accurate in the sample spacing). The surface is
  /// convex: outside, each tangent plane's distance is a lower bound, so take the
  /// largest; inside, an upper bound, so take the smallest; never above the distance to
  /// the nearest sample.
  double DistanceTo(const Eigen::Vector3d& p, bool inside) const {
    constexpr std::size_t kK = 6;
    std::uint32_t idx[kK];
    double d2[kK];
    const std::size_t found = tree_.knnSearch(p.data(), kK, idx, d2);
    const double nearest = std::sqrt(d2[0]);
    double best = inside ? nearest : 0.0;
    for (std::size_t j = 0; j < found; ++j) {
      const double plane = samples_[idx[j]].nhat_O.dot(p - samples_[idx[j]].p_O);  // > 0 outside
      best = inside ? std::min(best, std::max(0.0, -plane)) : std::max(best, plane);
    }
    return std::clamp(best, 0.0, nearest);
  }

  const std::vector<SurfaceSample>& samples() const { return samples_; }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, SampleCloud>, SampleCloud, 3,
                                                   std::uint32_t>;
  std::vector<SurfaceSample> samples_;
  Tree tree_;
};

/// Mean distance from samples of `from` to the surface of `to`.
inline double MeanDistance(const SampleCloud& from, const Superquadric& to_sq, const SampleCloud& to) {
  double sum = 0.0;
  for (const SurfaceSample& s : from.samples()) sum += to.DistanceTo(s.p_O, to_sq.SignedRadialDistance(s.p_O) < 0.0);
  return sum / static_cast<double>(from.samples().size());
}

/// (mean A->B + mean B->A) / 2, metres, from `count` area-weighted samples of each.
inline double SymmetricMeanSurfaceDistance(const Superquadric& a, const Superquadric& b, std::size_t count = 20000,
                                           std::uint64_t seed = 7) {
  const SampleCloud ca(SampleSurfaceRandom(a, count, seed));
  const SampleCloud cb(SampleSurfaceRandom(b, count, seed + 1));
  return 0.5 * (MeanDistance(ca, b, cb) + MeanDistance(cb, a, ca));
}

}  // namespace dtgrasp::superquadric::testing
