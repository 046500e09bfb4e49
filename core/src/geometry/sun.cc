#include "limbus/geometry/sun.h"

#include <algorithm>
#include <cmath>

#include "limbus/conventions.h"

namespace limbus {

Eigen::Vector3d SunDirectionInEcef(const UtcTime& utc) {
  const double n = utc.DaysSinceJ2000();
  const double mean_longitude_deg = 280.460 + 0.9856474 * n;
  const double g = RadFromDeg(357.528 + 0.9856003 * n);  // mean anomaly
  const double lambda = RadFromDeg(mean_longitude_deg + 1.915 * std::sin(g) + 0.020 * std::sin(2 * g));
  const double epsilon = RadFromDeg(23.439 - 0.0000004 * n);  // obliquity of the ecliptic
  // Equatorial (true of date, close enough) unit vector.
  const Eigen::Vector3d eq(std::cos(lambda), std::cos(epsilon) * std::sin(lambda),
                           std::sin(epsilon) * std::sin(lambda));
  // Greenwich mean sidereal time, hours.
  const double gmst_h = 18.697374558 + 24.06570982441908 * n;
  const double gmst = RadFromDeg(std::fmod(gmst_h, 24.0) * 15.0);
  // Earth-fixed = R3(GMST) * equatorial.
  const double c = std::cos(gmst), s = std::sin(gmst);
  return Eigen::Vector3d(c * eq.x() + s * eq.y(), -s * eq.x() + c * eq.y(), eq.z()).normalized();
}

double SunSatelliteAngle(const Eigen::Vector3d& satellite, const Eigen::Vector3d& sun) {
  return std::acos(std::clamp(satellite.normalized().dot(sun.normalized()), -1.0, 1.0));
}

}  // namespace limbus
