#include "environment/octree_io.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>


namespace dtgrasp::environment {

namespace {

constexpr std::string_view kBinaryLine = "# Octomap OcTree binary file";
constexpr std::string_view kFullLine = "# Octomap OcTree file";
// OcTree's depth: leaves at depth 16 have no children.
constexpr int kTreeDepth = 16;
constexpr std::size_t kMaxHeader = 64 * 1024;

struct Header {
  bool binary = true;
  std::string id;
  long long size = -1;
  double resolution = 0.0;
  std::size_t data_offset = 0;  // first byte after the "data" line
};

[[noreturn]] void Fail(const std::string& what, const std::string& problem) {
  throw EnvironmentError(what + ": " + problem);
}

// One line starting at `at` (without its '\n'); `at` moves past it. False at the end.
bool NextLine(std::string_view bytes, std::size_t& at, std::string_view& line) {
  if (at >= bytes.size()) return false;
  const std::size_t end = bytes.find('\n', at);
  if (end == std::string_view::npos) return false;  // a header line always ends in '\n'
  line = bytes.substr(at, end - at);
  at = end + 1;
  return true;
}

Header ParseHeader(std::string_view bytes, const std::string& what) {
  Header h;
  std::size_t at = 0;
  std::string_view line;
  if (!NextLine(bytes, at, line) || (line != kBinaryLine && line != kFullLine)) {
    Fail(what, "not an OctoMap octree (the first line is neither \"" + std::string(kBinaryLine) + "\" nor \"" +
                   std::string(kFullLine) + "\")");
  }
  h.binary = line == kBinaryLine;
  while (true) {
    if (at > kMaxHeader) Fail(what, "no \"data\" line in the first 64 KiB of the header");
    if (!NextLine(bytes, at, line)) Fail(what, "the header ends before its \"data\" line");
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    std::istringstream words{std::string(line)};
    std::string key;
    words >> key;
    if (key == "data") break;
    std::string value;
    if (!(words >> value)) Fail(what, "header line \"" + std::string(line) + "\" has no value");
    if (key == "id") {
      h.id = value;
    } else if (key == "size") {
      char* end = nullptr;
      h.size = std::strtoll(value.c_str(), &end, 10);
      if (*end != '\0' || h.size < 0) Fail(what, "header size " + value + " is not a node count");
    } else if (key == "res") {
      char* end = nullptr;
      h.resolution = std::strtod(value.c_str(), &end);
      if (*end != '\0' || !std::isfinite(h.resolution) || h.resolution < kMinResolution ||
          h.resolution > kMaxResolution) {
        Fail(what, "header res " + value + " is not a resolution in [" + std::to_string(kMinResolution) + ", " +
                       std::to_string(kMaxResolution) + "] m");
      }
    } else {
      Fail(what, "unknown header line \"" + std::string(line) + "\"");
    }
  }
  if (h.id.empty()) Fail(what, "the header has no id (a legacy octree file: convert it with OctoMap's tools)");
  if (h.id != "OcTree") Fail(what, "id " + h.id + ": only octrees of id OcTree are read");
  if (h.size < 0) Fail(what, "the header has no size");
  if (h.resolution == 0.0) Fail(what, "the header has no res");
  h.data_offset = at;
  return h;
}

// Walks the binary data depth first as OcTree::readBinaryData would; returns the number
// of nodes and the bytes it used. Throws on data that OctoMap would misread.
std::pair<long long, std::size_t> CheckBinaryData(std::string_view data, const std::string& what) {
  // Each entry: a node still to read, at this depth.
  std::vector<int> stack = {0};
  std::size_t at = 0;
  long long nodes = 1;  // the root
  while (!stack.empty()) {
    const int depth = stack.back();
    stack.pop_back();
    if (data.size() - at < 2) Fail(what, "the octree data ends inside a node (truncated)");
    const auto low = static_cast<unsigned char>(data[at]);
    const auto high = static_cast<unsigned char>(data[at + 1]);
    at += 2;
    std::vector<int> inner;
    for (int child = 0; child < 8; ++child) {
      const unsigned bits = child < 4 ? low >> (2 * child) : high >> (2 * (child - 4));
      const bool b0 = (bits & 1u) != 0, b1 = (bits & 2u) != 0;
      if (!b0 && !b1) continue;  // unknown: no node
      ++nodes;
      if (b0 && b1) {
        if (depth + 1 >= kTreeDepth) Fail(what, "the octree data has nodes below the tree's 16 levels (corrupt)");
        inner.push_back(depth + 1);
      }
    }
    // Children are read in child order: push them reversed.
    for (auto it = inner.rbegin(); it != inner.rend(); ++it) stack.push_back(*it);
  }
  return {nodes, at};
}

// The same for the full format: a float32 log-odds and a child-exists byte per node.
std::pair<long long, std::size_t> CheckFullData(std::string_view data, const std::string& what) {
  std::vector<int> stack = {0};
  std::size_t at = 0;
  long long nodes = 0;
  constexpr std::size_t kNode = sizeof(float) + 1;
  while (!stack.empty()) {
    const int depth = stack.back();
    stack.pop_back();
    if (data.size() - at < kNode) Fail(what, "the octree data ends inside a node (truncated)");
    float value = 0;
    std::memcpy(&value, data.data() + at, sizeof value);
    if (!std::isfinite(value)) Fail(what, "a node's occupancy is not finite (corrupt)");
    const auto children = static_cast<unsigned char>(data[at + sizeof(float)]);
    at += kNode;
    ++nodes;
    if (children != 0 && depth >= kTreeDepth) Fail(what, "the octree data has nodes below the tree's 16 levels (corrupt)");
    for (int child = 7; child >= 0; --child) {
      if ((children >> child) & 1u) stack.push_back(depth + 1);
    }
  }
  return {nodes, at};
}

}  // namespace

std::unique_ptr<octomap::OcTree> ReadOctree(std::string_view bytes, const std::string& what) {
  const Header h = ParseHeader(bytes, what);
  const std::string_view data = bytes.substr(h.data_offset);
  long long nodes = 0;
  std::size_t used = 0;
  if (h.size > 0) {
    std::tie(nodes, used) = h.binary ? CheckBinaryData(data, what) : CheckFullData(data, what);
  }
  if (nodes != h.size) {
    Fail(what, "the header says " + std::to_string(h.size) + " nodes, the data has " + std::to_string(nodes));
  }
  if (used != data.size()) {
    Fail(what, std::to_string(data.size() - used) + " bytes after the octree's data (corrupt or not one octree)");
  }
  // OctoMap's data readers (header templates: silent; the library's readBinary and read
  // print progress on stderr), on data now known to be well formed.
  auto tree = std::make_unique<octomap::OcTree>(h.resolution);
  if (h.size > 0) {
    std::istringstream in{std::string(data)};
    if (h.binary) {
      tree->readBinaryData(in);
    } else {
      tree->readData(in);
    }
    if (!in) Fail(what, "OctoMap could not read the octree's data");
  }
  if (static_cast<long long>(tree->size()) != h.size) Fail(what, "OctoMap read another number of nodes than the header's");
  return tree;
}

std::unique_ptr<octomap::OcTree> LoadOctree(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw EnvironmentError(file.string() + ": cannot open the octree file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw EnvironmentError(file.string() + ": cannot read the octree file");
  return ReadOctree(bytes.str(), file.string());
}

namespace {

// The header OctoMap writes (AbstractOccupancyOcTree::writeBinaryConst, AbstractOcTree::write).
void WriteHeader(std::ostream& out, std::string_view first_line, const octomap::OcTree& tree) {
  out << first_line << "\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
  out << "id " << tree.getTreeType() << "\n";
  out << "size " << tree.size() << "\n";
  out << "res " << tree.getResolution() << "\n";
  out << "data\n";
}

}  // namespace

std::string BinaryBytes(const octomap::OcTree& tree) {
  octomap::OcTree copy(tree);
  copy.toMaxLikelihood();
  copy.prune();
  std::ostringstream out;
  WriteHeader(out, kBinaryLine, copy);
  copy.writeBinaryData(out);
  return out.str();
}

void SaveOctree(const octomap::OcTree& tree, const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext != ".bt" && ext != ".ot") {
    throw EnvironmentError(file.string() + ": an octree file is .bt (binary) or .ot (full)");
  }
  std::ofstream out(file, std::ios::binary);
  if (!out) throw EnvironmentError(file.string() + ": cannot write the octree file");
  if (ext == ".bt") {
    out << BinaryBytes(tree);
  } else {
    WriteHeader(out, kFullLine, tree);
    tree.writeData(out);
  }
  out.close();
  if (!out) throw EnvironmentError(file.string() + ": cannot write the octree file");
}

}  // namespace dtgrasp::environment
