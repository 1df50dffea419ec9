#pragma once
// Moving data between C++ containers and the idlc-generated C types: sequences
// (dds_sequence_T { _maximum, _length, _buffer, _release }) and bounded strings
// (char[N + 1]).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dtgrasp::transport {

/// A sequence viewing `data` without owning it (_release = false), for writing: dds_write
/// serialises (copies) the sample, so `data` must only outlive the Write call, and a
/// sample holding borrowed sequences must never be passed to dds_sample_free.
/// `Seq` is the generated sequence type, e.g. dds_sequence_double.
/// Throws std::length_error when data has more than 2^32 - 1 elements.
template <typename Seq, typename E>
Seq Borrow(const std::vector<E>& data) {
  static_assert(std::is_same_v<decltype(Seq{}._buffer), E*>,
                "sequence element type differs from the vector's");
  if (data.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("a DDS sequence holds at most 2^32 - 1 elements, got " +
                            std::to_string(data.size()));
  }
  Seq seq{};
  seq._maximum = static_cast<std::uint32_t>(data.size());
  seq._length = seq._maximum;
  seq._buffer = const_cast<E*>(data.data());  // never written through: dds_write copies
  seq._release = false;
  return seq;
}

/// The elements of a received sequence, copied.
template <typename Seq>
auto ToVector(const Seq& seq) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._length == 0) return std::vector<E>();
  return std::vector<E>(seq._buffer, seq._buffer + seq._length);
}

/// Copies `value` into a generated bounded string (char[N], room for N - 1 characters
/// and the NUL). Throws std::length_error naming `field` and both lengths when it does
/// not fit, rather than truncating.
template <std::size_t N>
void SetString(char (&to)[N], std::string_view value, std::string_view field) {
  static_assert(N >= 1);
  if (value.size() > N - 1) {
    throw std::length_error(std::string(field) + ": " + std::to_string(value.size()) +
                            " characters, at most " + std::to_string(N - 1));
  }
  std::memcpy(to, value.data(), value.size());
  std::memset(to + value.size(), 0, N - value.size());
}

/// A generated bounded string's text, up to the first NUL (or all N characters when a
/// sample lacks one).
template <std::size_t N>
std::string_view GetString(const char (&from)[N]) {
  return std::string_view(from, ::strnlen(from, N));
}

}  // namespace dtgrasp::transport
