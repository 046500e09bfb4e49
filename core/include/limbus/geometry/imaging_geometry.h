// limbus/imaging_geometry.h -- one image's geometry: body, satellite, sensor.
// The transforms of SPEC 1.3 (paper (11)-(15)):
//   pixel -> sensor direction r -> r' = M M0 r -> auxiliary plane (12);
//   auxiliary plane -> (13) -> ray (14) -> ground point -> lon/lat (15);
//   lon/lat -> ground point -> visibility -> sensor direction -> pixel.
// The paper writes M M0 on the satellite position in (11); M0 rotates
// directions only, so the position goes into the plane as M P0 (SPEC 1.3,
// derived and tested in tests/geometry/imaging_geometry_test.cc).
// Accuracy shown by the tests: pixel -> ground -> pixel within 1e-6 px over
// the whole disk for both sensor models with non-zero attitude.
#pragma once

#include <limits>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/reference_ellipse.h"
#include "limbus/geometry/satellite.h"
#include "limbus/geometry/sensor_model.h"

namespace limbus {

enum class Visibility {
  kVisible,       // on the side of the body facing the satellite, in front of the sensor
  kHidden,        // behind the limb as seen from the satellite
  kBehindSensor,  // on the facing side but outside the sensor model's domain
};

struct PixelLookup {
  Visibility visibility = Visibility::kHidden;
  Eigen::Vector2d pixel = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};

class ImagingGeometry {
 public:
  ImagingGeometry(BodyEllipsoid body, SatelliteState satellite, std::shared_ptr<const SensorModel> sensor);

  const BodyEllipsoid& body() const { return body_; }
  const SatelliteState& satellite() const { return satellite_; }
  const SensorModel& sensor() const { return *sensor_; }
  std::shared_ptr<const SensorModel> sensor_ptr() const { return sensor_; }
  const ReferenceEllipse& reference() const { return reference_; }
  const Eigen::Matrix3d& ecef_from_sensor() const { return ecef_from_sensor_; }      // M0
  const Eigen::Vector3d& satellite_in_aux_m() const { return satellite_in_aux_m_; }  // M P0

  Eigen::Vector3d ViewDirectionInEcef(const Eigen::Vector2d& pixel) const;

  // The first point where the pixel's ray meets the body; nullopt in space.
  std::optional<Eigen::Vector3d> GroundPointFromPixel(const Eigen::Vector2d& pixel) const;
  // (11)-(12): where the pixel's ray crosses the auxiliary plane (metres);
  // defined for rays that miss the body too (edge points are near the limb).
  // nullopt when the ray does not head toward the plane.
  std::optional<Eigen::Vector2d> AuxFromPixel(const Eigen::Vector2d& pixel) const;
  std::optional<Eigen::Vector2d> AuxFromEcefDirection(const Eigen::Vector3d& direction_in_ecef) const;
  // (13)-(14): the ground point seen through an auxiliary-plane point;
  // nullopt when that ray misses the body (outside the reference ellipse).
  std::optional<Eigen::Vector3d> GroundPointFromAux(const Eigen::Vector2d& point_in_aux_m) const;
  // Inverse of AuxFromPixel: nullopt when the direction is behind the sensor.
  std::optional<Eigen::Vector2d> PixelFromAux(const Eigen::Vector2d& point_in_aux_m) const;

  std::optional<Geodetic> GeodeticFromPixel(const Eigen::Vector2d& pixel) const;
  PixelLookup PixelFromGeodetic(const Geodetic& geodetic) const;
  PixelLookup PixelFromGroundPoint(const Eigen::Vector3d& point_on_surface_in_ecef) const;

 private:
  BodyEllipsoid body_;
  SatelliteState satellite_;
  std::shared_ptr<const SensorModel> sensor_;
  ReferenceEllipse reference_;
  Eigen::Matrix3d ecef_from_sensor_;
  Eigen::Vector3d satellite_in_aux_m_;
};

}  // namespace limbus
