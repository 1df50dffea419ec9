#pragma once
// The colours of the scenes the CLI writes (decompose's parts, plan's grasps): one
// palette, so a picture of either reads the same way.

#include <cstddef>

#include <Eigen/Core>

namespace dtgrasp::cli {

/// Colour i (RGBA in [0, 1]) of eight distinct ones, repeating.
inline Eigen::Vector4d PaletteColour(std::size_t i) {
  static const double kPalette[][3] = {{0.90, 0.30, 0.25}, {0.25, 0.55, 0.90}, {0.30, 0.75, 0.35}, {0.95, 0.70, 0.20},
                                       {0.60, 0.35, 0.80}, {0.20, 0.75, 0.75}, {0.85, 0.45, 0.65}, {0.55, 0.55, 0.55}};
  const auto& c = kPalette[i % 8];
  return {c[0], c[1], c[2], 1.0};
}

}  // namespace dtgrasp::cli
