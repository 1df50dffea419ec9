#pragma once
// Small statistics for benchmarks and reference comparisons.

#include <algorithm>
#include <vector>

namespace dtgrasp::math {

/// The median of `v`: the middle value, or the mean of the two middle values for an
/// even count; 0 for an empty `v`.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace dtgrasp::math
