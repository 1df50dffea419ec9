#include "archive/archive.h"

#include <google/protobuf/message.h>
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace dtgrasp::archive {
namespace {

// Built with append, not "'" + s + "'": g++ 12 warns falsely (-Wrestrict) on that.
std::string Quoted(const std::filesystem::path& path) {
  std::string quoted(1, '\'');
  quoted.append(path.string()).push_back('\'');
  return quoted;
}

// errno as text, read right after the failing call.
std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) {
    throw std::runtime_error("cannot print " + message.GetTypeName() +
                             " as JSON: " + status.ToString());
  }
  return json;
}

void FromJson(std::string_view json, google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (!status.ok()) {
    throw std::runtime_error("invalid JSON for " + message->GetTypeName() + ": " +
                             status.ToString());
  }
}

void WriteBinary(const std::filesystem::path& path, const google::protobuf::Message& message) {
  std::string bytes;
  if (!message.SerializeToString(&bytes)) {
    throw std::runtime_error("cannot write " + Quoted(path) + ": " + message.GetTypeName() +
                             " does not serialise (larger than 2 GB?)");
  }
  // Same directory, so that the rename is atomic; pid in the name, so that two
  // processes writing the same file do not share a temporary.
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + Quoted(path) + ": " + ErrnoText());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      const std::string reason = ErrnoText();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error("cannot write " + Quoted(path) + ": " + reason);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write " + Quoted(path) + ": " + ec.message());
  }
}

void ReadBinary(const std::filesystem::path& path, google::protobuf::Message* message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + Quoted(path) + ": " + ErrnoText());
  // A directory opens fine on Linux and then reads as empty: an empty message.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error("cannot read " + Quoted(path) + ": it is a directory");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read " + Quoted(path) + ": " + ErrnoText());
  const std::string bytes = std::move(buffer).str();
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      !message->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    throw std::runtime_error(Quoted(path) + " is not a valid " + message->GetTypeName() +
                             " (protobuf binary, " + std::to_string(bytes.size()) + " bytes)");
  }
}

std::optional<std::string> MakeWritableDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Quoted(dir) + ": cannot create the directory: " + ec.message();
  if (!std::filesystem::is_directory(dir, ec)) return Quoted(dir) + ": not a directory";
  // pid in the name: two processes probing the same directory do not share the file.
  const std::filesystem::path probe = dir / (".dtgrasp-write-probe." + std::to_string(::getpid()));
  std::string reason;
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (out) out << 'x';
    if (out) out.close();
    if (!out) reason = ErrnoText();
  }
  std::filesystem::remove(probe, ec);
  if (!reason.empty()) return Quoted(dir) + ": cannot create files in it: " + reason;
  return std::nullopt;
}

}  // namespace dtgrasp::archive
