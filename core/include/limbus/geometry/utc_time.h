// limbus/utc_time.h -- UTC instants as written in metadata and scenarios.
#pragma once

#include <string>
#include <string_view>

namespace limbus {

// UTC instant: whole seconds since 1970-01-01T00:00:00Z plus a fraction.
struct UtcTime {
  long long unix_seconds = 0;
  double fraction_s = 0.0;
  // Parses "YYYY-MM-DDThh:mm:ss[.fff]Z"; throws std::invalid_argument otherwise.
  static UtcTime Parse(std::string_view iso8601);
  // From seconds since 1970-01-01T00:00:00Z (finite).
  static UtcTime FromUnixSeconds(double unix_s);  // std::invalid_argument beyond +-1e13 s (not a time)
  double UnixSeconds() const { return static_cast<double>(unix_seconds) + fraction_s; }
  std::string ToIso8601() const;
  // Days since J2000.0 (2000-01-01T12:00:00 UTC), as used by solar ephemerides.
  double DaysSinceJ2000() const;
};

}  // namespace limbus
