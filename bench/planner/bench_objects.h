#pragma once
// planner_bench's objects where naive sampling is expected to struggle (thin handles,
// concave parts, thin or small objects), built from the procedural builders. Metres,
// frame O as in objects/procedural.h. Each is closed and outward wound, but the pan and
// the spray bottle are several closed shells (a handle, a head, a trigger) set 0.5 mm
// apart from the body instead of united with it: the simulation takes the object as one
// rigid body, so the gap only shows as a 0.5 mm slot, and the shells' volumes add up to
// the solid's (no overlap counted twice).

#include <string>
#include <vector>

#include "geometry/triangle_mesh.h"

namespace dtgrasp::bench {

struct BenchObject {
  std::string name;
  geometry::TriangleMesh mesh;
};

/// thin_mug: the mug (Ø 9 cm x 10 cm) with a 5 x 7 mm handle (the procedural mug's is
///   8 x 13 mm) reaching 4.4 cm out;
/// pan: a shallow open pan, Ø 18 cm x 4.5 cm, 3 mm wall and 4 mm base, with a
///   13 x 2.2 x 1 cm handle out along +x;
/// spray_bottle: a bottle Ø 6 cm x 16 cm with a 5.5 x 3 x 3 cm head on its lip and a
///   1 x 1.6 x 3 cm trigger in front of the neck;
/// plate: a thin plate, 16 x 11 x 0.6 cm.
std::vector<BenchObject> HardObjects();

}  // namespace dtgrasp::bench
