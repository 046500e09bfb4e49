#include "limbus/geometry/utc_time.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace limbus {
namespace {

// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's algorithm).
long long DaysFromCivil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

void CivilFromDays(long long z, int& y, unsigned& m, unsigned& d) {
  z += 719468;
  const long long era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp < 10 ? mp + 3 : mp - 9;
  y = static_cast<int>(static_cast<long long>(yoe) + era * 400 + (m <= 2));
}

}  // namespace

UtcTime UtcTime::Parse(std::string_view text) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, consumed = 0;
  double second = 0.0;
  const std::string s(text);
  const int n =
      std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &year, &month, &day, &hour, &minute, &second, &consumed);
  const bool shape_ok = n == 6 && consumed > 0 && static_cast<size_t>(consumed) + 1 == s.size() && s.back() == 'Z' &&
                        s.size() >= 20 && s[4] == '-' && s[7] == '-' && s[10] == 'T';
  const bool range_ok = month >= 1 && month <= 12 && day >= 1 && day <= 31 && hour >= 0 && hour <= 23 && minute >= 0 &&
                        minute <= 59 && second >= 0.0 && second < 61.0;
  if (!shape_ok || !range_ok) {
    throw std::invalid_argument("expected a UTC time as YYYY-MM-DDThh:mm:ss[.fff]Z, got \"" + s + "\"");
  }
  static constexpr int kDaysInMonth[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (day > kDaysInMonth[month - 1] || (month == 2 && day == 29 && !leap)) {
    throw std::invalid_argument("no such date: \"" + s + "\"");
  }
  UtcTime t;
  const double whole = std::floor(second);
  t.unix_seconds = DaysFromCivil(year, static_cast<unsigned>(month), static_cast<unsigned>(day)) * 86400LL +
                   hour * 3600LL + minute * 60LL + static_cast<long long>(whole);
  t.fraction_s = second - whole;
  return t;
}

UtcTime UtcTime::FromUnixSeconds(double unix_s) {
  // +-1e13 s is +-300 000 years: far beyond any image, well inside long long.
  if (!(std::fabs(unix_s) <= 1e13))
    throw std::invalid_argument("a time of " + std::to_string(unix_s) + " s from 1970 is no image's time");
  UtcTime t;
  t.unix_seconds = static_cast<long long>(std::floor(unix_s));
  t.fraction_s = unix_s - static_cast<double>(t.unix_seconds);
  return t;
}

std::string UtcTime::ToIso8601() const {
  long long days = unix_seconds / 86400, rem = unix_seconds % 86400;
  if (rem < 0) {
    rem += 86400;
    --days;
  }
  int y = 0;
  unsigned m = 0, d = 0;
  CivilFromDays(days, y, m, d);
  char buf[64];
  const int hh = static_cast<int>(rem / 3600), mm = static_cast<int>(rem % 3600 / 60), ss = static_cast<int>(rem % 60);
  if (fraction_s > 0.0) {
    std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%06.3fZ", y, m, d, hh, mm, ss + fraction_s);
  } else {
    std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02dZ", y, m, d, hh, mm, ss);
  }
  return buf;
}

double UtcTime::DaysSinceJ2000() const {
  constexpr long long kJ2000Unix = 946728000LL;  // 2000-01-01T12:00:00Z
  return (static_cast<double>(unix_seconds - kJ2000Unix) + fraction_s) / 86400.0;
}

}  // namespace limbus
