#include "limbus/geometry/satellite.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace limbus {

SatelliteState SatelliteState::FromSubsatellitePoint(double lon_rad, double distance_m) {
  SatelliteState s;
  s.position_in_ecef_m = {distance_m * std::cos(lon_rad), distance_m * std::sin(lon_rad), 0.0};
  return s;
}

Eigen::Matrix3d SatelliteState::EcefFromOrbit() const {
  const Eigen::Vector3d nadir = -position_in_ecef_m.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(position_in_ecef_m).normalized();
  const Eigen::Vector3d south = nadir.cross(east);
  Eigen::Matrix3d m;
  m.col(0) = east;
  m.col(1) = south;
  m.col(2) = nadir;
  return m;
}

Eigen::Matrix3d SatelliteState::EcefFromSensor() const { return EcefFromOrbit() * OrbitFromBody() * BodyFromSensor(); }

void SatelliteState::Check(const BodyEllipsoid& body) const {
  if (!position_in_ecef_m.allFinite()) throw std::invalid_argument("satellite position must be finite");
  for (double angle : {attitude.roll_rad, attitude.pitch_rad, attitude.yaw_rad, mounting.roll_rad, mounting.pitch_rad,
                       mounting.yaw_rad}) {
    if (!std::isfinite(angle)) throw std::invalid_argument("satellite attitude and mounting angles must be finite");
  }
  if (body.Implicit(position_in_ecef_m) <= 0.0) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(1) << "satellite must be outside the body, but its position ("
        << position_in_ecef_m.transpose() << ") m is " << position_in_ecef_m.norm()
        << " m from the centre of a body with equatorial radius " << body.equatorial_radius_m() << " m";
    throw std::invalid_argument(msg.str());
  }
  if (std::hypot(position_in_ecef_m.x(), position_in_ecef_m.y()) < 1e-6 * position_in_ecef_m.norm()) {
    throw std::invalid_argument("satellite on the polar axis: the orbit frame's east axis is undefined");
  }
}

}  // namespace limbus
