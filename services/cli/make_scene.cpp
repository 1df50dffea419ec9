// dtgrasp make-scene -o SCENE.bt [--resolution 0.005] [--table SX,SY,TOP_Z[,T[,CX,CY]]]
//                    [--bin SX,SY,H[,T[,FLOOR_Z[,CX,CY]]]] [--add MESH@x,y,z[,qw,qx,qy,qz]]...
//                    [--scan CLOUD.ply|.xyz [--sensor x,y,z]] [--crop MESH[@x,y,z[,qw,qx,qy,qz]]]
//                    [--units mm]

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "commands.h"
#include "environment/octree_io.h"
#include "environment/point_cloud.h"
#include "environment/scene.h"
#include "environment/voxelise.h"
#include "geometry/mesh_io.h"
#include "pose_option.h"

namespace dtgrasp::cli {

namespace {

std::vector<double> Numbers(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw std::invalid_argument(option + ": \"" + item + "\" is not a number");
    out.push_back(v);
  }
  return out;
}

void Arity(const std::vector<double>& v, std::size_t lo, std::size_t hi, const std::string& option,
           const std::string& form) {
  if (v.size() < lo || v.size() > hi) throw std::invalid_argument(option + " takes " + form);
}

// MESH@x,y,z[,qw,qx,qy,qz] (--add, --crop): the file and its pose (identity rotation when
// only x,y,z are given). Without '@', the pose is the identity when `pose_optional`; else
// an error in `form`. Errors name `label`.
std::pair<std::string, Eigen::Isometry3d> MeshAt(const std::string& spec, const std::string& label,
                                                 bool pose_optional, const std::string& form) {
  const auto at = spec.rfind('@');
  if (at == 0 || (at == std::string::npos && !pose_optional)) throw std::invalid_argument(form + spec);
  if (at == std::string::npos) return {spec, Eigen::Isometry3d::Identity()};
  std::vector<double> pose = Numbers(spec.substr(at + 1), label);
  if (pose.size() == 3) pose.insert(pose.end(), {1.0, 0.0, 0.0, 0.0});
  return {spec.substr(0, at), PoseFromList(pose, label)};
}

}  // namespace

void RegisterMakeScene(CLI::App& app) {
  struct Options {
    std::string output;
    double resolution = 0.005;
    std::string table, bin, units = "m";
    std::vector<std::string> add;
    std::string scan, sensor, crop;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "make-scene", "Voxelise a scene (a table, an open bin, meshes at poses) into an OctoMap octree file");
  cmd->add_option("-o,--output", opts->output, "Octree file: .bt (binary, occupied/free) or .ot (full)")->required();
  cmd->add_option("--resolution", opts->resolution, "Voxel size, m")->default_val(opts->resolution);
  cmd->add_option("--table", opts->table,
                  "A table SX,SY,TOP_Z[,THICKNESS[,CX,CY]] (m): SX x SY, its top the plane z = TOP_Z, "
                  "THICKNESS deep (0.03), centred at (CX, CY) (0, 0)");
  cmd->add_option("--bin", opts->bin,
                  "An open bin SX,SY,HEIGHT[,WALL[,FLOOR_Z[,CX,CY]]] (m): SX x SY inside, walls HEIGHT above the "
                  "floor's top at z = FLOOR_Z (0), WALL thick (0.01), centred at (CX, CY) (0, 0)");
  cmd->add_option("--add", opts->add,
                  "A mesh placed in the scene, MESH@x,y,z[,qw,qx,qy,qz] (m; its frame at that pose); repeatable");
  cmd->add_option("--scan", opts->scan,
                  "A sensor scan (.xyz, .ply: its vertices) in W, inserted as occupied points, or by ray casting with "
                  "--sensor");
  cmd->add_option("--sensor", opts->sensor,
                  "x,y,z (m): where the scan was taken from; the space between it and each point is marked free");
  cmd->add_option("--crop", opts->crop,
                  "The target object, MESH[@x,y,z[,qw,qx,qy,qz]] (its pose in W; default identity): its own voxels, "
                  "and one voxel around them, are cleared so that it does not block itself");
  cmd->add_option("--units", opts->units, "Length unit of the added, scanned and cropped files")
      ->check(CLI::IsMember({"m", "cm", "mm", "in"}))
      ->default_val(opts->units);
  cmd->footer("Every part is solid (a mesh that is not watertight gives its surface only). The voxels are "
                "cubes of the resolution in the scene's frame W; a table's or bin floor's top face is moved down "
                "to the voxel boundary at or below it, so nothing occupied rises above it.");
  cmd->callback([opts]() {
    environment::Scene scene;
    if (!opts->table.empty()) {
      const std::vector<double> v = Numbers(opts->table, "--table");
      Arity(v, 3, 6, "--table", "SX,SY,TOP_Z[,THICKNESS[,CX,CY]]");
      if (v.size() == 5) throw std::invalid_argument("--table: give both CX and CY");
      environment::Table t;
      t.size_x = v[0];
      t.size_y = v[1];
      t.top_z = v[2];
      if (v.size() >= 4) t.thickness = v[3];
      if (v.size() == 6) t.centre = Eigen::Vector2d(v[4], v[5]);
      scene.table = t;
    }
    if (!opts->bin.empty()) {
      const std::vector<double> v = Numbers(opts->bin, "--bin");
      Arity(v, 3, 7, "--bin", "SX,SY,HEIGHT[,WALL[,FLOOR_Z[,CX,CY]]]");
      if (v.size() == 6) throw std::invalid_argument("--bin: give both CX and CY");
      environment::Bin b;
      b.size_x = v[0];
      b.size_y = v[1];
      b.wall_height = v[2];
      if (v.size() >= 4) b.wall_thickness = v[3];
      if (v.size() >= 5) b.floor_z = v[4];
      if (v.size() == 7) b.centre = Eigen::Vector2d(v[5], v[6]);
      scene.bin = b;
    }
    geometry::LoadOptions load;
    load.unit = geometry::ParseLengthUnit(opts->units);
    for (const std::string& a : opts->add) {
      environment::PlacedMesh m;
      std::tie(m.name, m.X_WM) = MeshAt(a, "--add " + a, false, "--add takes MESH@x,y,z[,qw,qx,qy,qz]: ");
      m.mesh = geometry::LoadMesh(m.name, load).mesh;
      scene.clutter.push_back(std::move(m));
    }
    if (!scene.table && !scene.bin && scene.clutter.empty() && opts->scan.empty()) {
      throw std::invalid_argument("make-scene needs at least one part: --table, --bin, --add or --scan");
    }
    if (!opts->sensor.empty() && opts->scan.empty()) throw std::invalid_argument("--sensor needs --scan");
    const auto tree = environment::MakeScene(scene, opts->resolution);
    if (!opts->scan.empty()) {
      const std::vector<Eigen::Vector3d> points =
          environment::ReadPointCloud(opts->scan, geometry::MetresPer(load.unit));
      std::optional<Eigen::Vector3d> sensor;
      if (!opts->sensor.empty()) {
        const std::vector<double> v = Numbers(opts->sensor, "--sensor");
        Arity(v, 3, 3, "--sensor", "x,y,z");
        sensor = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      environment::InsertPoints(*tree, points, sensor);
      std::cout << "inserted " << points.size() << " scan points" << (sensor ? " by ray casting" : "") << "\n";
    }
    if (!opts->crop.empty()) {
      const auto [file, X_WO] = MeshAt(opts->crop, "--crop", true, "--crop takes MESH[@x,y,z[,qw,qx,qy,qz]]: ");
      const std::size_t cleared =
          environment::CropObject(*tree, geometry::LoadMesh(file, load).mesh, X_WO, opts->resolution);
      std::cout << "cropped " << file << ": " << cleared << " voxels cleared\n";
    }
    tree->prune();
    environment::SaveOctree(*tree, opts->output);
    double lo[3], hi[3];
    tree->getMetricMin(lo[0], lo[1], lo[2]);
    tree->getMetricMax(hi[0], hi[1], hi[2]);
    std::cout << "wrote " << opts->output << ": " << environment::OccupiedVoxels(*tree) << " occupied voxels of "
              << opts->resolution << " m (" << tree->getNumLeafNodes() << " leaves), within (" << lo[0] << ", "
              << lo[1] << ", " << lo[2] << ") .. (" << hi[0] << ", " << hi[1] << ", " << hi[2] << ") m\n";
  });
}

}  // namespace dtgrasp::cli
