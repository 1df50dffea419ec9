// dtgrasp decompose MESH [--units mm] [--leaves 6] [-o DIR] [--cache DIR | --no-cache]

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "archive/archive.h"
#include "cache/cache.h"
#include "cache/decomposition_cache.h"
#include "archive/tree.h"
#include "commands.h"
#include "palette.h"
#include "shared_options.h"
#include "geometry/mesh_io.h"
#include "progress.h"
#include "superquadric/superquadric.h"

namespace dtgrasp::cli {

namespace {

struct DecomposeOptions {
  std::string mesh;
  std::string units = "m";
  std::string output;
  std::string cache_dir;
  bool no_cache = false;
  superquadric::DecompositionConfig config;
};

void PrintTree(const superquadric::DecompositionTree& tree, std::ostream& out) {
  out << "level  node  parent  points  a1 a2 a3 (m)                  e1     e2     error\n";
  for (int level = 1; level <= tree.levels(); ++level) {
    for (int id : tree.NodesOfLevel(level)) {
      const auto& n = tree.nodes[id];
      const auto& sq = n.superquadric;
      std::ostringstream sizes;
      sizes << std::fixed << std::setprecision(4) << sq.a[0] << " " << sq.a[1] << " " << sq.a[2];
      out << std::setw(5) << level << std::setw(6) << id << std::setw(8) << n.parent << std::setw(8)
          << n.point_indices.size() << "  " << std::left << std::setw(28) << sizes.str() << std::right << std::fixed
          << std::setprecision(3) << std::setw(6) << sq.e1 << " " << std::setw(6) << sq.e2 << " " << std::setw(8)
          << std::setprecision(4) << n.fit_error << (n.fit_status == superquadric::FitStatus::kConverged ? "" : "  (" + std::string(superquadric::ToString(n.fit_status)) + ")")
          << "\n";
      out.unsetf(std::ios::floatfield);
    }
  }
}

void WriteOutputs(const std::filesystem::path& dir, const geometry::TriangleMesh& mesh,
                  const superquadric::DecompositionTree& tree, const archive::DecompositionTree& proto) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream json(dir / "tree.json");
    json << archive::ToJson(proto);
    if (!json) throw std::runtime_error((dir / "tree.json").string() + ": cannot write");
  }
  geometry::SaveMesh(mesh, dir / "object.glb");
  for (int level = 1; level <= tree.levels(); ++level) {
    const std::vector<int> parts = tree.PartsAtLevel(level);
    std::vector<geometry::TriangleMesh> meshes;
    meshes.reserve(parts.size());
    for (int id : parts) meshes.push_back(superquadric::MakeMesh(tree.nodes[id].superquadric));
    std::vector<geometry::SceneMesh> scene;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      scene.push_back({"node_" + std::to_string(parts[i]), &meshes[i], PaletteColour(i)});
    }
    geometry::SaveScene(scene, dir / ("level_" + std::to_string(level) + ".glb"));
  }
}

}  // namespace

void RegisterDecompose(CLI::App& app) {
  auto opts = std::make_shared<DecomposeOptions>();
  CLI::App* cmd = app.add_subcommand("decompose", "Decompose a mesh into a binary tree of superquadrics (paper §II)");
  cmd->add_option("mesh", opts->mesh, "Mesh file (any format assimp reads)")->required();
  cmd->add_option("--units", opts->units, "Length unit of the file's coordinates")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val("m");
  cmd->add_option("--leaves", opts->config.leaves, "n: leaves of the tree (2n - 1 nodes)")->default_val(6);
  cmd->add_option("--points", opts->config.sample_points, "Surface points to sample and decompose")
      ->check(Unsigned())
      ->default_val(3000);
  cmd->add_option("--split-threshold", opts->config.split_threshold,
                  "Split parts whose RMS fit error exceeds this fraction of the object's diagonal")
      ->default_val(opts->config.split_threshold);
  cmd->add_option("--seed", opts->config.seed, "Seed of the surface sampling")->check(Unsigned())->default_val(1);
  cmd->add_option("-o,--output", opts->output,
                  "Directory for tree.json, object.glb and level_K.glb (the superquadrics of each level)");
  cmd->add_option("--cache", opts->cache_dir, "Decomposition cache directory (default: $DTGRASP_CACHE_DIR, "
                                              "$XDG_CACHE_HOME/dtgrasp or ~/.cache/dtgrasp)");
  cmd->add_flag("--no-cache", opts->no_cache, "Neither read nor write the cache");
  cmd->callback([opts]() {
    opts->config.Validate();
    PrepareOutputDir(opts->output);
    geometry::LoadOptions load;
    load.unit = geometry::ParseLengthUnit(opts->units);
    const geometry::LoadedMesh loaded = geometry::LoadMesh(opts->mesh, load);

    const std::unique_ptr<cache::Cache> cache = OpenCache(opts->cache_dir, opts->no_cache);
    Progress progress("decompose");
    progress.Update(std::to_string(opts->config.sample_points) + " points into " + std::to_string(opts->config.leaves) +
                    " leaves");
    const cache::CachedDecomposition result = cache::DecomposeCached(loaded.mesh, opts->config, cache.get());
    progress.Finish();
    WarnIfNotStored(result);

    const auto& tree = result.tree;
    std::cout << opts->mesh << ": " << tree.points.size() << " points, " << tree.nodes.size() << " nodes ("
              << tree.leaves << " leaves), object diagonal " << std::setprecision(4) << tree.object_diagonal << " m, "
              << std::setprecision(2) << std::fixed;
    if (result.from_cache) {
      std::cout << "from the cache (" << cache->PathOf("decomposition", result.key).string() << ")\n";
    } else {
      std::cout << "decomposed in " << progress.Seconds() << " s\n";
    }
    std::cout.unsetf(std::ios::floatfield);
    PrintTree(tree, std::cout);
    if (!opts->output.empty()) {
      const auto proto = archive::ToProto(tree, cache::MeshHash(loaded.mesh), opts->config);
      WriteOutputs(opts->output, loaded.mesh, tree, proto);
      std::cout << "wrote " << opts->output << "/tree.json, object.glb, level_1.glb .. level_" << tree.levels()
                << ".glb\n";
    }
  });
}

}  // namespace dtgrasp::cli
