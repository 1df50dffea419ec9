#pragma once
// Reading and writing dtgrasp's protobuf messages (idl/archive.proto): protobuf's JSON
// mapping for what the CLI prints, and the binary wire format for files on disk.
// Works for any generated message; include "archive.pb.h" for dtgrasp's own.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace google::protobuf {
class Message;
}  // namespace google::protobuf

namespace dtgrasp::archive {

/// `message` in protobuf's JSON mapping: pretty-printed (two-space indent), keys are the
/// .proto field names (`vertex_count`, not `vertexCount`), and every primitive field is
/// printed, zeros and empty strings included, so the output always has the same keys.
/// (The mapping prints 64-bit integers as strings, hence uint32 counts in archive.proto.)
/// Throws std::runtime_error if protobuf refuses (e.g. a non-UTF-8 string field).
std::string ToJson(const google::protobuf::Message& message);

/// Parses `json` (protobuf's JSON mapping; .proto or lowerCamel field names) into
/// `*message`, replacing its contents. Unknown fields are an error, so a typo in a key
/// is reported rather than ignored.
/// Precondition: message != nullptr.
/// Throws std::runtime_error with protobuf's description of what is wrong, prefixed
/// with the message's type name.
void FromJson(std::string_view json, google::protobuf::Message* message);

/// Writes `message` to `path` in protobuf's binary format, replacing the file. The
/// bytes go to a temporary file next to `path` that is then renamed over it, so a
/// reader never sees a half-written file.
/// Throws std::runtime_error naming the file if it cannot be written.
void WriteBinary(const std::filesystem::path& path, const google::protobuf::Message& message);

/// Reads the message in protobuf's binary format at `path` into `*message`, replacing
/// its contents.
/// Precondition: message != nullptr.
/// Throws std::runtime_error naming the file if it cannot be opened or read, or does
/// not parse as the message's type.
void ReadBinary(const std::filesystem::path& path, google::protobuf::Message* message);

/// Creates `dir` (and its parents) when missing and checks that files can be created in
/// it, by writing and removing a probe file: so that a command finds an unwritable output
/// directory before the work, not after. Returns what is wrong ("'DIR': cannot create the
/// directory: Not a directory", "'DIR': cannot create files in it: Permission denied"),
/// nothing when the directory is ready.
std::optional<std::string> MakeWritableDirectory(const std::filesystem::path& dir);

}  // namespace dtgrasp::archive
