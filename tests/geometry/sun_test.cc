// The solar ephemeris at moments whose geometry is known.
#include "limbus/geometry/sun.h"

#include <gtest/gtest.h>

#include "limbus/conventions.h"

namespace limbus {
namespace {

double DeclinationDeg(const Eigen::Vector3d& s) { return DegFromRad(std::asin(s.z())); }
double SubsolarLonDeg(const Eigen::Vector3d& s) { return DegFromRad(std::atan2(s.y(), s.x())); }

TEST(Sun, EquinoxAndSolsticeDeclinations) {
  // 2024 March equinox 03:06 UTC, June solstice 20:51 UTC, December solstice 09:20 UTC.
  EXPECT_NEAR(DeclinationDeg(SunDirectionInEcef(UtcTime::Parse("2024-03-20T03:06:00Z"))), 0.0, 0.02);
  EXPECT_NEAR(DeclinationDeg(SunDirectionInEcef(UtcTime::Parse("2024-06-20T20:51:00Z"))), 23.44, 0.02);
  EXPECT_NEAR(DeclinationDeg(SunDirectionInEcef(UtcTime::Parse("2024-12-21T09:20:00Z"))), -23.44, 0.02);
}

TEST(Sun, SubsolarLongitudeFollowsTheClockAndTheEquationOfTime) {
  // On 2024-03-20 the equation of time is about -7.5 min: at 12:00 UTC the
  // Sun is still 1.9 deg east of Greenwich; six hours later 90 deg further west,
  // plus the 4.6 s the equation of time grows in six hours then (0.019 deg).
  const double noon = SubsolarLonDeg(SunDirectionInEcef(UtcTime::Parse("2024-03-20T12:00:00Z")));
  EXPECT_NEAR(noon, 1.87, 0.15);
  const double evening = SubsolarLonDeg(SunDirectionInEcef(UtcTime::Parse("2024-03-20T18:00:00Z")));
  EXPECT_NEAR(std::remainder(evening - noon, 360.0), -90.019, 0.003);
  // Early November, equation of time about +16.4 min: the Sun is west of Greenwich at noon.
  EXPECT_NEAR(SubsolarLonDeg(SunDirectionInEcef(UtcTime::Parse("2024-11-03T12:00:00Z"))), -4.1, 0.15);
}

TEST(Sun, SunSatelliteAngle) {
  const Eigen::Vector3d sun = SunDirectionInEcef(UtcTime::Parse("2024-03-20T12:00:00Z"));
  EXPECT_NEAR(DegFromRad(SunSatelliteAngle({42164e3, 0, 0}, sun)), 1.87, 0.2);
  EXPECT_NEAR(DegFromRad(SunSatelliteAngle(-sun * 42164e3, sun)), 180.0, 1e-6);
}

}  // namespace
}  // namespace limbus
