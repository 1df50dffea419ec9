#pragma once
// Checks and conversions shared by the message families' decoders (not installed API).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <string_view>

#include "dtgrasp.h"
#include "math/ranges.h"
#include "messages/messages.h"
#include "transport/sequence.h"

namespace dtgrasp::messages::internal {

/// Throws BadSample "<field> = <value> <problem>".
template <typename V>
[[noreturn]] void Bad(const std::string& field, const V& value, std::string_view problem) {
  std::ostringstream s;
  s << field << " = " << value << " " << problem;
  throw BadSample(s.str());
}

inline double Finite(double v, const std::string& field) {
  if (!std::isfinite(v)) Bad(field, v, "is not finite");
  return v;
}

inline double InRange(double v, const math::Range& range, const std::string& field) {
  if (!range.Contains(v)) Bad(field, v, "is out of range " + range.ToString());
  return v;
}

/// An enum's value, checked against its enumerator count.
template <typename E>
E Enum(std::int64_t v, int count, const std::string& field) {
  if (v < 0 || v >= count) Bad(field, v, "is not one of the " + std::to_string(count) + " enumerators");
  return static_cast<E>(v);
}

/// A bounded string's text; `required`: not empty.
template <std::size_t N>
std::string String(const char (&from)[N], const std::string& field, bool required) {
  if (::strnlen(from, N) == N) throw BadSample(field + " has no terminating NUL within its bound");
  std::string s(transport::GetString(from));
  if (required && s.empty()) throw BadSample(field + " = '' is empty");
  return s;
}

inline Eigen::Vector3d Vec3(const double (&a)[3], const std::string& field) {
  for (int i = 0; i < 3; ++i) Finite(a[i], field + "[" + std::to_string(i) + "]");
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

inline void SetVec3(const Eigen::Vector3d& v, double (&a)[3]) {
  for (int i = 0; i < 3; ++i) a[i] = v[i];
}

void Encode(const Eigen::Isometry3d& X_AB, dtgrasp_msg_Pose* out);
/// Throws BadSample for a non-finite entry or a rotation that is not proper and
/// orthonormal within 1e-6.
Eigen::Isometry3d Decode(const dtgrasp_msg_Pose& pose, const std::string& field);

/// "<field>[<i>]".
inline std::string At(const std::string& field, std::size_t i) { return field + "[" + std::to_string(i) + "]"; }

}  // namespace dtgrasp::messages::internal
