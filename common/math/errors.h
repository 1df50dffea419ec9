#pragma once
// The one way a config's Validate() reports a field out of range (docs/conventions.md:
// bad input throws a documented exception that names the offending value), and the one
// way a broken invariant aborts.

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dtgrasp::math {

/// Throws std::invalid_argument "<config>.<field> = <value> is out of range <range>",
/// e.g. "PlannerConfig.threshold = -1 is out of range [0, inf)".
[[noreturn]] inline void ThrowOutOfRange(std::string_view config, std::string_view field, double value,
                                         std::string_view range) {
  std::ostringstream msg;
  msg << config << "." << field << " = " << value << " is out of range " << range;
  throw std::invalid_argument(msg.str());
}

/// A broken invariant (our bug, never bad input): prints "<file>:<line>: <what>" on stderr
/// and aborts.
[[noreturn]] inline void Abort(const char* file, int line, std::string_view what) {
  std::fprintf(stderr, "%s:%d: %.*s\n", file, line, static_cast<int>(what.size()), what.data());
  std::abort();
}

}  // namespace dtgrasp::math
