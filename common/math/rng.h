#pragma once
// Seeded, platform-independent random numbers. std::uniform_real_distribution and
// friends are implementation-defined; dtgrasp promises the same samples for the same
// seed on every standard library, so it converts the engine's bits itself.

#include <cstdint>
#include <cmath>
#include <random>

namespace dtgrasp::math {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform double in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform double in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Uniform integer in [0, n), n > 0, without modulo bias.
  std::uint64_t Below(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    std::uint64_t x;
    do { x = engine_(); } while (x >= limit);
    return x % n;
  }

  /// Standard normal deviate (Box–Muller on two uniforms; one value per call).
  double Normal();

  std::uint64_t Bits() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

inline double Rng::Normal() {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace dtgrasp::math
