#include "geometry/summary.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <utility>

#include "geometry/orientation.h"

namespace dtgrasp::geometry {

namespace {

std::string Metres(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v << " m";
  return s.str();
}

}  // namespace

std::optional<std::string> SizeWarning(double largest, LengthUnit unit) {
  std::ostringstream w;
  if (largest > kPlausibleMaxSize) {
    w << "the object is " << Metres(largest) << " across, too large for a hand";
    if (unit == LengthUnit::kMetre) {
      w << "; if the file is in millimetres use --units mm (it would be " << Metres(largest * 1e-3)
        << "), in centimetres --units cm";
    }
    return w.str();
  }
  if (largest < kPlausibleMinSize) {
    w << "the object is only " << Metres(largest) << " across, too small for a hand";
    if (unit != LengthUnit::kMetre) w << "; if the file is in metres use --units m";
    return w.str();
  }
  return std::nullopt;
}

MeshSummary Summarize(const LoadedMesh& loaded, const std::string& source, LengthUnit unit) {
  MeshSummary s;
  s.source = source;
  s.unit = unit;
  s.vertices = loaded.mesh.vertices.size();
  s.triangles = loaded.mesh.triangles.size();
  s.bounds = loaded.mesh.Bounds();
  s.topology = AnalyzeTopology(loaded.mesh);
  s.mass = ComputeMassProperties(loaded.mesh, s.topology);
  s.load = loaded.report;

  if (auto w = SizeWarning(s.bounds.sizes().maxCoeff(), unit)) s.warnings.push_back(std::move(*w));
  if (!s.topology.Watertight()) {
    std::ostringstream w;
    w << "the mesh is not closed (" << s.topology.boundary_edges << " boundary edges, "
      << s.topology.non_manifold_edges << " non-manifold edges): mass properties are those of a thin shell";
    s.warnings.push_back(w.str());
  } else if (!s.topology.ConsistentlyOriented()) {
    std::ostringstream w;
    w << "the triangles are not consistently oriented (" << s.topology.misoriented_edges
      << " edges): mass properties are those of a thin shell";
    s.warnings.push_back(w.str());
  }
  if (s.mass.inverted) s.warnings.push_back("the triangles face inward (the winding is flipped); normals are reversed");
  {
    // The simulation orients the winding first (OrientOutward): say when that changes the
    // mass properties ε is computed with (a cavity wound outward, mixed winding), so the
    // two never disagree without a word.
    TriangleMesh oriented = loaded.mesh;
    if (OrientOutward(oriented) > 0) {
      const MassProperties sim = ComputeMassProperties(oriented, AnalyzeTopology(oriented));
      const double size = s.bounds.diagonal().norm();
      if (std::abs(sim.volume - s.mass.volume) > 1e-9 * std::max(sim.volume, s.mass.volume) ||
          (sim.p_OCm - s.mass.p_OCm).norm() > 1e-9 * size) {
        std::ostringstream w;
        w << "the simulation orients the winding first (nested closed shells as cavities, parts wound inside "
             "out turned outward); then the volume is "
          << sim.volume << " m^3 and the centre of mass (" << sim.p_OCm.x() << ", " << sim.p_OCm.y() << ", "
          << sim.p_OCm.z() << ") m, the values ε uses";
        s.warnings.push_back(w.str());
      }
    }
  }
  if (s.topology.components > 1) {
    s.warnings.push_back("the mesh has " + std::to_string(s.topology.components) + " separate components");
  }
  if (s.load.clean.degenerate_dropped > 0) {
    s.warnings.push_back("dropped " + std::to_string(s.load.clean.degenerate_dropped) + " degenerate triangles");
  }
  if (s.load.skipped_primitives > 0) {
    s.warnings.push_back("ignored " + std::to_string(s.load.skipped_primitives) + " points or lines");
  }
  return s;
}

}  // namespace dtgrasp::geometry
