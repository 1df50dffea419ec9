// dtgrasp make-object NAME -o FILE

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "geometry/mesh_io.h"
#include "objects/procedural.h"

namespace dtgrasp::cli {

void RegisterMakeObject(CLI::App& app) {
  struct Options {
    std::string name;
    std::string output;
    bool list = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("make-object", "Write one of the procedural test objects (metres) to a mesh file");
  cmd->add_option("name", opts->name, "Object name (see --list)");
  cmd->add_option("-o,--output", opts->output, "Output file; the extension picks the format (stl, ply, obj, glb, gltf, dae)");
  cmd->add_flag("--list", opts->list, "List the object names");
  cmd->callback([opts]() {
    if (opts->list) {
      for (const auto& n : objects::ObjectNames()) std::cout << n << "\n";
      return;
    }
    if (opts->name.empty()) throw std::invalid_argument("make-object needs an object name (see --list)");
    if (opts->output.empty()) throw std::invalid_argument("make-object needs an output file (-o FILE)");
    const geometry::TriangleMesh mesh = objects::MakeObject(opts->name);
    geometry::SaveMesh(mesh, opts->output);
    std::cout << "wrote " << opts->name << " (" << mesh.triangles.size() << " triangles) to " << opts->output << "\n";
  });
}

}  // namespace dtgrasp::cli
