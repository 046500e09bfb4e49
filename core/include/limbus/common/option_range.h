// limbus/common/option_range.h -- an option's admissible range, written once:
// the library's checks and the CLI's validators (and their help text) read
// the same value, so the two cannot drift apart.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace limbus {

struct OptionRange {
  const char* field;  // the option's name in the library (the report's options, the error message)
  double lo, hi;
  bool lo_open = false, hi_open = false;  // (lo, ...] or [..., hi)
  const char* unit = "";                  // " m", " rad", " px" or ""

  bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);  // NaN: outside
  }
  // "a number in (0, 0.1] rad", the values times `scale` in `unit` (nullptr: the range's own).
  std::string Text(double scale = 1.0, const char* unit_shown = nullptr) const {
    std::ostringstream s;
    s << "a number in " << (lo_open ? "(" : "[") << lo * scale << ", " << hi * scale << (hi_open ? ")" : "]")
      << (unit_shown ? unit_shown : unit);
    return s.str();
  }
};

}  // namespace limbus
