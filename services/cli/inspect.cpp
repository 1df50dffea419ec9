// dtgrasp inspect MESH [--units mm] [--json]

#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "archive/archive.h"
#include "archive/convert.h"
#include "commands.h"
#include "geometry/mesh_io.h"
#include "geometry/summary.h"

namespace dtgrasp::cli {

namespace {

struct InspectOptions {
  std::string mesh;
  std::string units = "m";
  bool json = false;
};

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(5) << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

void PrintText(const geometry::MeshSummary& s, std::ostream& out) {
  const auto& m = s.mass;
  const Eigen::Vector3d size = s.bounds.sizes();
  out << std::setprecision(5);
  out << "file          " << s.source << "  (read in " << geometry::ToString(s.unit) << ")\n";
  out << "triangles     " << s.triangles << "  (" << s.load.input_triangles << " read, "
      << s.load.clean.degenerate_dropped << " degenerate and " << s.load.clean.duplicate_dropped
      << " duplicate dropped)\n";
  out << "vertices      " << s.vertices << "  (" << s.load.input_vertices << " read, "
      << s.load.clean.vertices_welded << " welded)\n";
  out << "bounds        min " << Vec(s.bounds.min()) << "  max " << Vec(s.bounds.max()) << " m\n";
  out << "size          " << size.x() << " x " << size.y() << " x " << size.z() << " m\n";
  out << "area          " << m.area << " m^2\n";
  out << "volume        " << m.volume << " m^3"
      << (m.model == geometry::MassProperties::Model::kSolid ? "" : "  (estimate: open mesh, thin-shell model)")
      << "\n";
  out << "centre        " << Vec(m.p_OCm) << " m  (centre of mass, "
      << (m.model == geometry::MassProperties::Model::kSolid ? "uniform solid" : "uniform shell") << ")\n";
  out << "max radius    " << m.max_radius << " m  (largest vertex distance from the centre of mass)\n";
  out << "watertight    " << (s.topology.Watertight() ? "yes" : "no") << "  (" << s.topology.boundary_edges
      << " boundary, " << s.topology.non_manifold_edges << " non-manifold, " << s.topology.misoriented_edges
      << " misoriented edges; " << s.topology.components << " component" << (s.topology.components == 1 ? "" : "s")
      << ")\n";
  for (const auto& w : s.warnings) out << "warning: " << w << "\n";
}

}  // namespace

void RegisterInspect(CLI::App& app) {
  auto opts = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand("inspect", "Load a mesh and report its size, mass properties and topology");
  cmd->add_option("mesh", opts->mesh, "Mesh file (any format assimp reads: OBJ, STL, PLY, OFF, glTF, DAE, ...)")
      ->required();
  cmd->add_option("--units", opts->units, "Length unit of the file's coordinates")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val("m");
  cmd->add_flag("--json", opts->json, "Print the report as JSON");
  cmd->callback([opts]() {
    geometry::LoadOptions load;
    load.unit = geometry::ParseLengthUnit(opts->units);
    const geometry::LoadedMesh loaded = geometry::LoadMesh(opts->mesh, load);
    const geometry::MeshSummary summary = geometry::Summarize(loaded, opts->mesh, load.unit);
    if (opts->json) {
      std::cout << archive::ToJson(archive::ToProto(summary));
    } else {
      PrintText(summary, std::cout);
    }
  });
}

}  // namespace dtgrasp::cli
