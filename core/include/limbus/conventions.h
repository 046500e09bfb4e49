// limbus/conventions.h -- the one place that fixes axes, signs and units.
//
// Every frame, angle and pixel coordinate in limbus follows this page; the
// tests in tests/conventions_test.cc pin each sentence below to a number.
//
// Units. Metres and radians everywhere inside the code. Arc-seconds, degrees,
// kilometres and pixels appear only at the edges (JSON, CLI, reports), and a
// name that carries them says so (`pitch_arcsec`, `lon_deg`, `shift_px`).
//
// Earth-fixed frame (ECEF, "ecef"). Origin at the body centre, +Z along the
// rotation axis to the north pole, +X through (lon 0, lat 0), +Y through
// (lon 90 E, lat 0). Geodetic longitude is positive east, latitude positive
// north, both on the body ellipsoid (WGS84 unless the metadata says otherwise).
//
// Orbit frame ("orbit"), the nominal pointing frame of a satellite at P0:
//   +z  nadir: from the satellite toward the body centre, -P0/|P0|;
//   +x  east:  along ECEF_Z x P0 (for a geostationary satellite this is the
//              flight direction);
//   +y  south: z x x, completing a right-handed frame.
// For a geostationary satellite this is the usual local-vertical/local-
// horizontal (LVLH) frame: roll axis along flight, pitch axis along minus the
// orbit normal, yaw axis to nadir.
//
// Body and sensor frames ("body", "sensor"). Attitude (roll, pitch, yaw) turns
// the orbit frame into the body frame, and mounting angles turn the body frame
// into the sensor frame, both as 3-2-1 (yaw, then pitch, then roll) right-hand
// rotations about the moving axes:
//   orbit_from_body = Rz(yaw) * Ry(pitch) * Rx(roll).
// Hence, with everything else nominal:
//   - positive roll  turns the boresight north: the Earth moves SOUTH in the
//     sensor frame (+y); a positive roll of 60 arcsec moves the disk centre by
//     60 arcsec of scan angle toward +y;
//   - positive pitch turns the boresight east: the Earth moves WEST (-x);
//   - positive yaw turns body +x toward south: a point north of the disk
//     centre moves WEST in the sensor frame.
// M0 in the paper (SPEC 1.1) is `ecef_from_sensor`
//   = ecef_from_orbit * orbit_from_body * body_from_sensor.
//
// Sensor frame view directions. +z is the boresight, +x east and +y south at
// nominal attitude. A unit view direction points FROM the sensor into the
// scene; directions with z <= 0 are behind the sensor and map to no pixel.
//
// Pixels. (column, line) = (m, n), 0-based, pixel CENTRES at integers: the
// first stored pixel covers [-0.5, 0.5] x [-0.5, 0.5]. Columns run along the
// stored row, lines down the stored rows. Offsets from CGMS headers, which
// count from 1, are used as given in the metadata: write COFF - 1 to land the
// same sample on the same 0-based column.
//
// CGMS normalized geostationary projection (CGMS 03, LRIT/HRIT Global
// Specification, 4.4.3.2). Scan angles x (positive EAST) and y (positive
// SOUTH), in degrees at the edges:
//   x = (m - COFF) * 2^16 / CFAC,   y = (n - LOFF) * 2^16 / LFAC.
// So a negative CFAC makes columns increase westward and a negative LFAC makes
// lines increase northward, as in EUMETSAT's Meteosat headers. The scan angles
// become sensor-frame directions by
//   sweep "y" (MSG, Elektro; PROJ +sweep=y): r = (sin x cos y, sin y, cos x cos y)
//   sweep "x" (GOES-R;        PROJ +sweep=x): r = (sin x, cos x sin y, cos x cos y)
// PROJ's +proj=geos uses the same x and the opposite sign of y (north up).
//
// Frame (pinhole) camera: r ~ ((m - cx) / f, (n - cy) / f, 1): columns grow
// east and lines grow south at nominal attitude (a north-up image).
//
// Auxiliary plane (SPEC 1.2, paper (6), (10)). X' along A (east of the sub-
// satellite point), Y' along B = S x A (north), Z' along S (toward the
// satellite). The reference ellipse is X'^2/a^2 + Y'^2/b^2 = 1 in metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace limbus {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kRadPerArcsec = kRadPerDeg / 3600.0;

inline constexpr double RadFromDeg(double deg) { return deg * kRadPerDeg; }
inline constexpr double DegFromRad(double rad) { return rad / kRadPerDeg; }
inline constexpr double RadFromArcsec(double arcsec) { return arcsec * kRadPerArcsec; }
inline constexpr double ArcsecFromRad(double rad) { return rad / kRadPerArcsec; }

// Roll, pitch, yaw in radians; see the 3-2-1 convention above.
struct RollPitchYaw {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

// parent_from_child = Rz(yaw) * Ry(pitch) * Rx(roll), right-hand rotations.
inline Eigen::Matrix3d ParentFromChild(const RollPitchYaw& angles) {
  return (Eigen::AngleAxisd(angles.yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// [v x]: the matrix with CrossMatrix(v) * u = v.cross(u).
inline Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The right-hand rotation by |w| radians about w (a rotation vector), so that
// to first order RotationFromVector(w) * u = u + w x u.
inline Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace limbus
