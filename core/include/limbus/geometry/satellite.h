// limbus/satellite.h -- satellite position and orientation: the matrix M0 of
// the paper (SPEC 1.1), here `ecef_from_sensor`. Frames and signs are fixed in
// conventions.h and pinned by tests/conventions_test.cc.
#pragma once

#include <Eigen/Core>

#include "limbus/conventions.h"
#include "limbus/geometry/ellipsoid.h"

namespace limbus {

struct SatelliteState {
  Eigen::Vector3d position_in_ecef_m = Eigen::Vector3d::Zero();
  RollPitchYaw attitude;  // orbit_from_body
  RollPitchYaw mounting;  // body_from_sensor

  // Satellite over (lon_rad, lat 0) at distance_m from the body centre.
  static SatelliteState FromSubsatellitePoint(double lon_rad, double distance_m);

  double distance_m() const { return position_in_ecef_m.norm(); }
  // Columns: the orbit frame's east, south and nadir axes in ECEF.
  Eigen::Matrix3d EcefFromOrbit() const;
  Eigen::Matrix3d OrbitFromBody() const { return ParentFromChild(attitude); }
  Eigen::Matrix3d BodyFromSensor() const { return ParentFromChild(mounting); }
  // M0 = ecef_from_orbit * orbit_from_body * body_from_sensor.
  Eigen::Matrix3d EcefFromSensor() const;

  // Throws std::invalid_argument when the position is not finite, lies inside
  // or on the body, or on the polar axis (where "east" is undefined).
  void Check(const BodyEllipsoid& body) const;
};

}  // namespace limbus
