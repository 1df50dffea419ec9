#pragma once
// A decomposition small enough for tests that need a real tree but not its quality
// (archive round trips, the cache): 1200 points, 4 leaves.

#include "superquadric/decomposition.h"

namespace dtgrasp::testing {

inline superquadric::DecompositionConfig SmallDecompositionConfig() {
  superquadric::DecompositionConfig c;
  c.sample_points = 1200;
  c.leaves = 4;
  return c;
}

}  // namespace dtgrasp::testing
