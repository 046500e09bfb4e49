// Option checks shared by the subcommands (commands.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "commands.h"

namespace limbus::app {

CLI::Validator FiniteRange(const OptionRange& range, double scale, const char* unit) {
  std::string text = range.Text(scale, unit);  // "a number in [lo, hi] unit"
  return CLI::Validator(
      [range, scale, text](std::string& arg) -> std::string {
        double v = 0.0;
        if (CLI::detail::lexical_cast(arg, v) && std::isfinite(v) && range.Contains(v / scale)) return {};
        return "expected " + text + ", got " + arg;
      },
      "NUMBER in " + text.substr(std::string("a number in ").size()));
}

CLI::Validator FiniteRange(double lo, double hi) { return FiniteRange(OptionRange{"", lo, hi}); }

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
