#pragma once
// Number formatting shared by the CLI's tables.

#include <iomanip>
#include <sstream>
#include <string>

namespace dtgrasp::cli {

/// `value` with `digits` digits after the point.
inline std::string Fixed(double value, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

/// `value` as a stream prints it (shortest of 6 significant digits): 30, 0.25, 1e+06.
inline std::string Number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

}  // namespace dtgrasp::cli
