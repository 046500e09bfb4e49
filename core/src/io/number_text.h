// Private: numbers as text for the readers' navigation notes and messages,
// and back from the cells of limbus's own CSV files.
#pragma once

#include <charconv>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "limbus/common/errors.h"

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

// One CSV cell as a finite number (or NaN, written "nan", where `nan_allowed`:
// a value a row does not have); InputError naming the file, line and column otherwise.
inline double CsvNumber(const std::string& cell, const std::string& where, const char* column,
                        bool nan_allowed = false) {
  double v = 0.0;
  const char* end = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(cell.data(), end, v);
  if (ec != std::errc() || ptr != end || std::isinf(v) || (std::isnan(v) && !nan_allowed))
    throw InputError(where + ": column '" + column + "': expected a finite number" + (nan_allowed ? " or nan" : "") +
                     ", got \"" + cell + "\"");
  return v;
}

}  // namespace limbus::internal
