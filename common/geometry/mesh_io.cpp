#include "geometry/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <mutex>

#include <assimp/DefaultLogger.hpp>
#include <assimp/Exporter.hpp>
#include <assimp/LogStream.hpp>
#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace dtgrasp::geometry {

LengthUnit ParseLengthUnit(std::string_view text) {
  if (text == "m") return LengthUnit::kMetre;
  if (text == "cm") return LengthUnit::kCentimetre;
  if (text == "mm") return LengthUnit::kMillimetre;
  if (text == "in") return LengthUnit::kInch;
  throw std::invalid_argument("unknown length unit '" + std::string(text) + "' (expected m, cm, mm or in)");
}

std::string_view ToString(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kCentimetre: return "cm";
    case LengthUnit::kMillimetre: return "mm";
    case LengthUnit::kInch: return "in";
  }
  return "?";
}

double MetresPer(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre: return 1.0;
    case LengthUnit::kCentimetre: return 0.01;
    case LengthUnit::kMillimetre: return 0.001;
    case LengthUnit::kInch: return 0.0254;
  }
  return 1.0;
}

namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Appends the triangles of scene mesh `index` under transform X_ON (node N in O).
void AppendSceneMesh(const aiScene& scene, unsigned index, const Eigen::Matrix4d& X_ON,
                     const std::string& file, TriangleMesh& out, LoadReport& report) {
  const aiMesh& m = *scene.mMeshes[index];
  const auto offset = static_cast<std::uint32_t>(out.vertices.size());
  for (unsigned v = 0; v < m.mNumVertices; ++v) {
    const aiVector3D& p = m.mVertices[v];
    const Eigen::Vector3d p_N(p.x, p.y, p.z);
    if (!p_N.allFinite()) {
      std::ostringstream msg;
      msg << file << ": mesh " << index << " vertex " << v << " has a non-finite coordinate (" << p.x << ", "
          << p.y << ", " << p.z << ")";
      throw MeshError(msg.str());
    }
    out.vertices.push_back((X_ON * p_N.homogeneous()).head<3>());
  }
  const bool flip = X_ON.topLeftCorner<3, 3>().determinant() < 0.0;
  for (unsigned f = 0; f < m.mNumFaces; ++f) {
    const aiFace& face = m.mFaces[f];
    if (face.mNumIndices != 3) {  // Triangulate leaves only points and lines
      ++report.skipped_primitives;
      continue;
    }
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      if (face.mIndices[k] >= m.mNumVertices) {
        std::ostringstream msg;
        msg << file << ": mesh " << index << " face " << f << " refers to vertex " << face.mIndices[k]
            << " but the mesh has only " << m.mNumVertices << " vertices";
        throw MeshError(msg.str());
      }
      t[k] = offset + face.mIndices[k];
    }
    if (flip) std::swap(t[1], t[2]);
    out.triangles.push_back(t);
  }
  report.input_vertices += m.mNumVertices;
  ++report.meshes;
}

void AppendNode(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& X_OParent,
                const std::string& file, TriangleMesh& out, LoadReport& report, int depth) {
  if (depth > 256) throw MeshError(file + ": scene graph deeper than 256 nodes (cyclic?)");
  const Eigen::Matrix4d X_ON = X_OParent * ToEigen(node.mTransformation);
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    if (node.mMeshes[i] >= scene.mNumMeshes) {
      throw MeshError(file + ": a scene node refers to a mesh that does not exist");
    }
    AppendSceneMesh(scene, node.mMeshes[i], X_ON, file, out, report);
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    AppendNode(scene, *node.mChildren[c], X_ON, file, out, report, depth + 1);
  }
}

// assimp reports what it repaired or skipped only through its global logger. Imports
// run one at a time with a stream attached that collects warnings and errors.
class ImportLog : public Assimp::LogStream {
 public:
  static ImportLog& Instance() {
    static ImportLog* log = [] {
      auto* l = new ImportLog;
      Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);  // no file, no console
      Assimp::DefaultLogger::get()->attachStream(l, Assimp::Logger::Warn | Assimp::Logger::Err);
      return l;
    }();
    return *log;
  }
  void write(const char* message) override {
    std::string m(message);
    while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.pop_back();
    if (messages_ != nullptr) messages_->push_back(m);
  }
  std::mutex& mutex() { return mutex_; }
  void Collect(std::vector<std::string>* messages) { messages_ = messages; }

 private:
  std::mutex mutex_;
  std::vector<std::string>* messages_ = nullptr;
};

// An importer error about faces or vertices (e.g. OBJ "Ignoring empty face", OFF "Faces
// with zero indices aren't allowed") means the importer dropped part of the surface:
// loading would silently give a different object. Errors about materials, textures or
// scene bookkeeping ("No object detected to attach a new mesh instance") are harmless.
bool DropsGeometry(const std::string& message) {
  if (message.rfind("Error", 0) != 0) return false;
  const std::string m = Lower(message);
  for (const char* harmless : {"material", "texture", "mtl", "image", "camera", "light", "animation"}) {
    if (m.find(harmless) != std::string::npos) return false;
  }
  for (const char* geometry : {"face", "vertex", "vertices", "index", "indices", "triangle", "polygon"}) {
    if (m.find(geometry) != std::string::npos) return true;
  }
  return false;
}

// "Error, T0: Obj: Ignoring empty face" -> "Obj: Ignoring empty face"
std::string StripLogPrefix(const std::string& message) {
  const auto colon = message.find(": ");
  return colon == std::string::npos ? message : message.substr(colon + 2);
}

// assimp's OFF reader trusts the header's counts and spends minutes on a header that
// announces billions of elements (assimp-testmodels' invalid/OutOfMemory.off). An ASCII
// OFF file needs at least 6 bytes per vertex ("0 0 0\n") and 2 per face, so a header
// that announces more than the file can hold is refused before assimp sees it.
void PreflightOff(const std::filesystem::path& path, const std::string& file) {
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::istringstream tokens(head);
  std::string token, line;
  std::vector<std::string> words;
  while (words.size() < 4 && std::getline(tokens, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream ls(line);
    while (words.size() < 4 && ls >> token) words.push_back(token);
  }
  if (words.size() < 3) return;  // let assimp report what is wrong
  const std::string& magic = words[0];
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0 || words[1] == "BINARY") return;
  try {
    const double vertices = std::stod(words[1]), faces = std::stod(words[2]);
    const double needed = 6.0 * vertices + 2.0 * faces;
    const auto size = static_cast<double>(std::filesystem::file_size(path));
    if (vertices < 0 || faces < 0 || needed > size) {
      std::ostringstream msg;
      msg << file << ": malformed OFF header: it announces " << words[1] << " vertices and " << words[2]
          << " faces, but the file has only " << static_cast<std::uintmax_t>(size) << " bytes";
      throw MeshError(msg.str());
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::out_of_range&) {
    throw MeshError(file + ": malformed OFF header: impossible element counts");
  }
}

// Refuses coordinates no grasp simulation can work at (kMaxCoordinate, kMinObjectSize),
// naming the farthest vertex and suggesting a unit that would make sense of it.
void CheckScale(const TriangleMesh& mesh, LengthUnit unit, const std::string& file) {
  std::size_t worst = 0;
  double largest = 0.0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const double m = mesh.vertices[i].cwiseAbs().maxCoeff();
    if (m > largest) {
      largest = m;
      worst = i;
    }
  }
  const std::string unit_name(ToString(unit));
  if (largest > kMaxCoordinate) {
    const Eigen::Vector3d& v = mesh.vertices[worst];
    std::ostringstream msg;
    msg << file << ": a vertex is at (" << v.x() << ", " << v.y() << ", " << v.z() << ") m (read in "
        << unit_name << "): coordinates beyond " << kMaxCoordinate
        << " m are an absurd scale for an object to grasp";
    if (unit == LengthUnit::kMetre && largest * 1e-3 <= kMaxCoordinate) {
      msg << " (if the file is in millimetres use --units mm)";
    }
    throw MeshError(msg.str());
  }
  const double size = mesh.Bounds().sizes().maxCoeff();
  if (size < kMinObjectSize) {
    std::ostringstream msg;
    msg << file << ": the object is " << size << " m across (read in " << unit_name << "): below "
        << kMinObjectSize << " m is an absurd scale for an object to grasp";
    if (unit != LengthUnit::kMetre && size / MetresPer(unit) >= kMinObjectSize) {
      msg << " (if the file is in metres use --units m)";
    }
    throw MeshError(msg.str());
  }
}

}  // namespace

LoadedMesh LoadMesh(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw MeshError(file + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw MeshError(file + ": not a regular file");
  if (std::filesystem::file_size(path, ec) == 0) throw MeshError(file + ": the file is empty");
  if (!(options.weld_tolerance_relative >= 0.0 && options.weld_tolerance_relative <= 1e-3)) {
    throw std::invalid_argument("weld_tolerance_relative must be in [0, 1e-3]");
  }

  if (Lower(path.extension().string()) == ".off") PreflightOff(path, file);

  LoadedMesh out;
  ImportLog& log = ImportLog::Instance();
  std::lock_guard<std::mutex> lock(log.mutex());
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  log.Collect(&out.report.importer_messages);
  try {
    scene = importer.ReadFile(file, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  } catch (const std::exception& e) {  // assimp normally reports through GetErrorString
    log.Collect(nullptr);
    throw MeshError(file + ": cannot read: " + e.what());
  }
  log.Collect(nullptr);
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "unknown error";
    if (why.find("mNumMeshes is 0") != std::string::npos || why.find("contains no vertices") != std::string::npos) {
      throw MeshError(file + ": the file holds no mesh (empty scene): " + why);
    }
    if (why.find("contains no faces") != std::string::npos) {
      throw MeshError(file + ": no triangles (the file holds only points: a point cloud, not a surface)");
    }
    throw MeshError(file + ": cannot read (unsupported or malformed file): " + why);
  }
  for (const std::string& m : out.report.importer_messages) {
    if (DropsGeometry(m)) throw MeshError(file + ": malformed file, the importer dropped geometry: " + StripLogPrefix(m));
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mRootNode == nullptr) {
    throw MeshError(file + ": the file holds no mesh (empty or incomplete scene)");
  }
  if (scene->mNumMeshes == 0) throw MeshError(file + ": the file holds no mesh (empty scene)");

  const double s = MetresPer(options.unit);
  Eigen::Matrix4d X_OFile = Eigen::Matrix4d::Identity();
  X_OFile.topLeftCorner<3, 3>() *= s;  // unit conversion at the edge
  AppendNode(*scene, *scene->mRootNode, X_OFile, file, out.mesh, out.report, 0);
  out.report.input_triangles = out.mesh.triangles.size();
  if (out.mesh.triangles.empty()) {
    std::ostringstream msg;
    msg << file << ": no triangles";
    if (out.report.skipped_primitives > 0) msg << " (only " << out.report.skipped_primitives << " points or lines)";
    throw MeshError(msg.str());
  }
  out.mesh.Validate(file);
  const double diagonal = out.mesh.Bounds().diagonal().norm();
  out.report.clean = CleanMesh(out.mesh, options.weld_tolerance_relative * diagonal);
  if (out.mesh.triangles.empty()) {
    throw MeshError(file + ": no triangles left: all " + std::to_string(out.report.input_triangles) +
                    " are degenerate (zero area)");
  }
  CheckScale(out.mesh, options.unit, file);
  return out;
}

const std::vector<std::string>& ExportExtensions() {
  static const std::vector<std::string> kExtensions{"stl", "ply", "obj", "glb", "gltf", "dae"};
  return kExtensions;
}

namespace {

const char* FormatId(const std::string& ext) {
  if (ext == "stl") return "stlb";
  if (ext == "ply") return "ply";
  if (ext == "obj") return "obj";
  if (ext == "glb") return "glb2";
  if (ext == "gltf") return "gltf2";
  if (ext == "dae") return "collada";
  return nullptr;
}

aiMesh* ToAssimp(const TriangleMesh& mesh, unsigned material, const std::string& name) {
  auto* m = new aiMesh();
  m->mName = aiString(name);
  m->mMaterialIndex = material;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  m->mVertices = new aiVector3D[m->mNumVertices];
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const auto& v = mesh.vertices[i];
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()), static_cast<ai_real>(v.z()));
  }
  m->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    m->mFaces[f].mNumIndices = 3;
    m->mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) m->mFaces[f].mIndices[k] = mesh.triangles[f][k];
  }
  return m;
}

}  // namespace

void SaveScene(const std::vector<SceneMesh>& meshes, const std::filesystem::path& path) {
  const std::string file = path.string();
  std::string ext = Lower(path.extension().string());
  if (!ext.empty()) ext.erase(0, 1);
  const char* format = FormatId(ext);
  if (format == nullptr) {
    throw MeshError(file + ": cannot write '." + ext + "' files (use stl, ply, obj, glb, gltf or dae)");
  }
  if (meshes.empty()) throw MeshError(file + ": nothing to write");

  // One child node per mesh, so that exporters keep them apart (glTF: one named mesh
  // each); a base colour with alpha < 1 becomes the material's opacity (glTF: BLEND).
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("root");
  scene->mNumMeshes = static_cast<unsigned>(meshes.size());
  scene->mMeshes = new aiMesh*[scene->mNumMeshes]();
  scene->mNumMaterials = scene->mNumMeshes;
  scene->mMaterials = new aiMaterial*[scene->mNumMaterials]();
  scene->mRootNode->mNumChildren = scene->mNumMeshes;
  scene->mRootNode->mChildren = new aiNode*[scene->mNumMeshes]();
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const SceneMesh& sm = meshes[i];
    if (sm.mesh == nullptr || sm.mesh->triangles.empty()) {
      throw MeshError(file + ": scene mesh '" + sm.name + "' is empty");
    }
    sm.mesh->Validate(file + " (" + sm.name + ")");
    const std::string name = sm.name.empty() ? "mesh_" + std::to_string(i) : sm.name;
    auto* material = new aiMaterial();
    const aiString mat_name(name);
    material->AddProperty(&mat_name, AI_MATKEY_NAME);
    const aiColor4D rgba(static_cast<float>(sm.rgba[0]), static_cast<float>(sm.rgba[1]),
                         static_cast<float>(sm.rgba[2]), 1.0f);
    material->AddProperty(&rgba, 1, AI_MATKEY_COLOR_DIFFUSE);
    material->AddProperty(&rgba, 1, AI_MATKEY_BASE_COLOR);
    const float opacity = static_cast<float>(sm.rgba[3]);
    material->AddProperty(&opacity, 1, AI_MATKEY_OPACITY);
    scene->mMaterials[i] = material;
    scene->mMeshes[i] = ToAssimp(*sm.mesh, i, name);
    auto* node = new aiNode(name);
    node->mParent = scene->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{i};
    scene->mRootNode->mChildren[i] = node;
  }

  Assimp::Exporter exporter;
  if (exporter.Export(scene.get(), format, file) != AI_SUCCESS) {
    throw MeshError(file + ": cannot write: " + exporter.GetErrorString());
  }
}

void SaveMesh(const TriangleMesh& mesh, const std::filesystem::path& path) {
  SaveScene({SceneMesh{"object", &mesh}}, path);
}

}  // namespace dtgrasp::geometry
