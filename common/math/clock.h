#pragma once
// Wall-clock intervals for the statistics the libraries report (never part of a result:
// timings are not deterministic).

#include <chrono>

namespace dtgrasp::math {

using Clock = std::chrono::steady_clock;

/// Seconds from a to b.
inline double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace dtgrasp::math
