// limbus/sun.h -- where the Sun is, for visible-band images (SPEC 1.4).
//
// The low-precision solar ephemeris of the Astronomical Almanac (section C,
// "Sun: low precision formulae"): good to about 0.01 deg in direction for
// 1950-2050, plenty for lighting a disk. The Earth-fixed direction uses the
// Greenwich mean sidereal time (IAU 1982 expression), ignoring polar motion
// and nutation (< 0.005 deg). tests/geometry/sun_test.cc pins it at the 2024 March
// equinox and June solstice.
#pragma once

#include <Eigen/Core>

#include "limbus/geometry/utc_time.h"

namespace limbus {

// Unit vector from the Earth's centre toward the Sun, Earth-fixed frame.
Eigen::Vector3d SunDirectionInEcef(const UtcTime& utc);

// Angle at the body centre between the satellite and the Sun (the paper's
// theta in k_c(theta)), radians in [0, pi].
double SunSatelliteAngle(const Eigen::Vector3d& satellite_in_ecef_m, const Eigen::Vector3d& sun_direction_in_ecef);

}  // namespace limbus
