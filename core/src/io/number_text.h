// Private: numbers as text for the readers' navigation notes and messages.
#pragma once

#include <iomanip>
#include <sstream>
#include <string>

namespace limbus::internal {

// `decimals` digits after the point: Fixed(1855.5, 1) is "1855.5".
inline std::string Fixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

// `digits` significant digits: Significant(6378137.0, 10) is "6378137".
inline std::string Significant(double v, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace limbus::internal
