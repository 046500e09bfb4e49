// Option checks shared by the subcommands (commands.h).
#include <algorithm>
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

CLI::Validator WholeNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 19 &&
                            std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
        return digits ? std::string() : "expected a whole number >= 0, got " + text;
      },
      "WHOLE NUMBER >= 0");
}

}  // namespace limbus::app
