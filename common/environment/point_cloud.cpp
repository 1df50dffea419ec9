#include "environment/point_cloud.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "environment/octree_io.h"

namespace dtgrasp::environment {

namespace {

[[noreturn]] void Fail(const std::filesystem::path& file, const std::string& problem) {
  throw EnvironmentError(file.string() + ": " + problem);
}

Eigen::Vector3d Checked(const Eigen::Vector3d& p, double scale, const std::filesystem::path& file,
                        const std::string& where) {
  if (!p.allFinite()) Fail(file, where + ": a coordinate is not finite");
  return p * scale;
}

std::vector<Eigen::Vector3d> ReadXyz(const std::filesystem::path& file, double scale) {
  std::ifstream in(file);
  if (!in) Fail(file, "cannot open the point cloud file");
  std::vector<Eigen::Vector3d> points;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream words(line);
    Eigen::Vector3d p;
    if (!(words >> p.x() >> p.y() >> p.z())) Fail(file, "line " + std::to_string(n) + ": not three numbers x y z");
    points.push_back(Checked(p, scale, file, "line " + std::to_string(n)));
    if (points.size() > kMaxPoints) Fail(file, "more than " + std::to_string(kMaxPoints) + " points");
  }
  return points;
}

// PLY scalar types and their sizes.
const std::map<std::string, int>& PlyTypes() {
  static const std::map<std::string, int> types = {
      {"char", 1},   {"int8", 1},    {"uchar", 1},  {"uint8", 1},  {"short", 2},   {"int16", 2},
      {"ushort", 2}, {"uint16", 2},  {"int", 4},    {"int32", 4},  {"uint", 4},    {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  return types;
}

double Decode(const char* bytes, const std::string& type, bool swap) {
  char b[8];
  const int size = PlyTypes().at(type);
  std::memcpy(b, bytes, size);
  if (swap) {
    for (int i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
  }
  if (type == "float" || type == "float32") return [&] { float v; std::memcpy(&v, b, 4); return double(v); }();
  if (type == "double" || type == "float64") return [&] { double v; std::memcpy(&v, b, 8); return v; }();
  if (type == "char" || type == "int8") return static_cast<std::int8_t>(b[0]);
  if (type == "uchar" || type == "uint8") return static_cast<std::uint8_t>(b[0]);
  if (type == "short" || type == "int16") return [&] { std::int16_t v; std::memcpy(&v, b, 2); return double(v); }();
  if (type == "ushort" || type == "uint16") return [&] { std::uint16_t v; std::memcpy(&v, b, 2); return double(v); }();
  if (type == "int" || type == "int32") return [&] { std::int32_t v; std::memcpy(&v, b, 4); return double(v); }();
  std::uint32_t v;
  std::memcpy(&v, b, 4);
  return v;
}

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<std::pair<std::string, std::string>> properties;  // (name, type); type "list" for lists
};

std::vector<Eigen::Vector3d> ReadPly(const std::filesystem::path& file, double scale) {
  std::ifstream in(file, std::ios::binary);
  if (!in) Fail(file, "cannot open the point cloud file");
  std::string line;
  if (!std::getline(in, line) || line.substr(0, 3) != "ply") Fail(file, "not a PLY file (no \"ply\" first line)");
  std::string format;
  std::vector<PlyElement> elements;
  while (true) {
    if (!std::getline(in, line)) Fail(file, "the header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") break;
    if (key == "format") {
      words >> format;
    } else if (key == "element") {
      PlyElement e;
      long long count = -1;
      words >> e.name >> count;
      if (count < 0) Fail(file, "element " + e.name + " has no count");
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) Fail(file, "a property before any element");
      std::string type, name;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> name;
        elements.back().properties.push_back({name, "list"});
      } else {
        words >> name;
        if (PlyTypes().count(type) == 0) Fail(file, "property " + name + " has unknown type " + type);
        elements.back().properties.push_back({name, type});
      }
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      Fail(file, "unknown header line \"" + line + "\"");
    }
  }
  const bool ascii = format == "ascii";
  const bool binary = format == "binary_little_endian" || format == "binary_big_endian";
  if (!ascii && !binary) Fail(file, "unknown format \"" + format + "\"");
  const bool swap = binary && ((format == "binary_big_endian") == (std::endian::native == std::endian::little));
  std::vector<Eigen::Vector3d> points;
  for (const PlyElement& e : elements) {
    if (e.name != "vertex") {
      // Skip an element that comes before the vertices.
      for (const auto& [name, type] : e.properties) {
        if (type == "list") Fail(file, "element " + e.name + " before vertex has a list property");
      }
      std::size_t size = 0;
      for (const auto& [name, type] : e.properties) size += PlyTypes().at(type);
      if (ascii) {
        for (std::size_t i = 0; i < e.count; ++i) std::getline(in, line);
      } else {
        in.seekg(static_cast<std::streamoff>(size * e.count), std::ios::cur);
      }
      continue;
    }
    int ix = -1, iy = -1, iz = -1;
    std::size_t stride = 0;
    std::vector<std::size_t> offset;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const auto& [name, type] = e.properties[i];
      if (type == "list") Fail(file, "element vertex has a list property " + name);
      if (name == "x") ix = static_cast<int>(i);
      if (name == "y") iy = static_cast<int>(i);
      if (name == "z") iz = static_cast<int>(i);
      offset.push_back(stride);
      stride += PlyTypes().at(type);
    }
    if (ix < 0 || iy < 0 || iz < 0) Fail(file, "element vertex has no x, y and z properties");
    if (e.count > kMaxPoints) Fail(file, "more than " + std::to_string(kMaxPoints) + " points");
    points.reserve(e.count);
    std::vector<char> record(stride);
    for (std::size_t v = 0; v < e.count; ++v) {
      Eigen::Vector3d p;
      if (ascii) {
        if (!std::getline(in, line)) Fail(file, "the file ends after " + std::to_string(v) + " of its vertices");
        std::istringstream words(line);
        std::vector<double> values(e.properties.size());
        for (double& value : values) {
          if (!(words >> value)) Fail(file, "vertex " + std::to_string(v) + ": not " + std::to_string(values.size()) + " numbers");
        }
        p = {values[ix], values[iy], values[iz]};
      } else {
        if (!in.read(record.data(), static_cast<std::streamsize>(stride))) {
          Fail(file, "the file ends after " + std::to_string(v) + " of its vertices");
        }
        p = {Decode(record.data() + offset[ix], e.properties[ix].second, swap),
             Decode(record.data() + offset[iy], e.properties[iy].second, swap),
             Decode(record.data() + offset[iz], e.properties[iz].second, swap)};
      }
      points.push_back(Checked(p, scale, file, "vertex " + std::to_string(v)));
    }
    break;  // the vertices are all a point cloud needs
  }
  return points;
}

}  // namespace

std::vector<Eigen::Vector3d> ReadPointCloud(const std::filesystem::path& file, double metres_per_unit) {
  if (!std::isfinite(metres_per_unit) || metres_per_unit <= 0.0) {
    throw EnvironmentError("a unit of " + std::to_string(metres_per_unit) + " m is not a length");
  }
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::vector<Eigen::Vector3d> points;
  if (ext == ".xyz") {
    points = ReadXyz(file, metres_per_unit);
  } else if (ext == ".ply") {
    points = ReadPly(file, metres_per_unit);
  } else {
    Fail(file, "a point cloud file is .xyz or .ply");
  }
  if (points.empty()) Fail(file, "no points");
  return points;
}

}  // namespace dtgrasp::environment
