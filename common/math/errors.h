#pragma once
// The one way a config's Validate() reports a field out of range (docs/conventions.md:
// bad input throws a documented exception that names the offending value).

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

}  // namespace dtgrasp::math
