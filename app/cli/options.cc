// Option checks shared by the subcommands (commands.h).
#include <cmath>
#include <sstream>

#include "commands.h"

namespace limbus::app {

CLI::Validator FiniteRange(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi, r = range.str()](std::string& text) -> std::string {
        double v = 0.0;
        if (CLI::detail::lexical_cast(text, v) && std::isfinite(v) && v >= lo && v <= hi) return {};
        return "expected a number in " + r + ", got " + text;
      },
      "NUMBER in " + range.str());
}

}  // namespace limbus::app
