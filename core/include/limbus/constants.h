// limbus/constants.h -- the physical constants limbus uses, with their sources.
//
// The WGS84 ellipsoid itself (a, f) comes from GeographicLib
// (BodyEllipsoid::Wgs84()); mathematical constants and unit conversions are
// in limbus/conventions.h.
#pragma once

#include "limbus/conventions.h"

namespace limbus {

// Earth's gravitational constant GM including the atmosphere, m^3/s^2
// (NIMA TR8350.2, WGS84, 3rd ed., table 3.1).
inline constexpr double kEarthGm_m3_per_s2 = 3.986004418e14;
// Earth's nominal mean angular velocity, rad/s (WGS84, table 3.1).
inline constexpr double kEarthRotationRate_rad_per_s = 7.2921150e-5;
// Second zonal harmonic J2 = -sqrt(5) C20 (WGS84 EGM96, C20 = -0.484166774985e-3).
inline constexpr double kEarthJ2 = 1.08262668e-3;
// Tropical year in days (mean, J2000; Astronomical Almanac): the period of the
// Sun's mean longitude, which a Sun-synchronous orbit's node follows.
inline constexpr double kTropicalYear_days = 365.2422;
inline constexpr double kSecondsPerDay = 86400.0;
// The nodal precession rate of a Sun-synchronous orbit, rad/s.
inline constexpr double kSunSynchronousNodalRate_rad_per_s = 2.0 * kPi / (kTropicalYear_days * kSecondsPerDay);
// 2^16, the CGMS image navigation's scaling of CFAC and LFAC (CGMS LRIT/HRIT
// Global Specification 4.4.4: column = COFF + nint(x 2^-16 CFAC), x in degrees).
inline constexpr double kCgmsTwoPow16 = 65536.0;

}  // namespace limbus
