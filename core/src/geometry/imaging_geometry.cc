#include "limbus/geometry/imaging_geometry.h"

#include <stdexcept>

#include "limbus/conventions.h"
#include "limbus/geometry/image_metadata.h"

namespace limbus {

ImagingGeometry::ImagingGeometry(BodyEllipsoid body, SatelliteState satellite,
                                 std::shared_ptr<const SensorModel> sensor)
    : body_(std::move(body)), satellite_(std::move(satellite)), sensor_(std::move(sensor)) {
  if (!sensor_) throw std::invalid_argument("imaging geometry needs a sensor model");
  satellite_.Check(body_);
  reference_ = ReferenceEllipse::Compute(body_, satellite_.position_in_ecef_m);
  ecef_from_sensor_ = satellite_.EcefFromSensor();
  satellite_in_aux_m_ = reference_.aux_from_ecef * satellite_.position_in_ecef_m;
}

Eigen::Vector3d ImagingGeometry::ViewDirectionInEcef(const Eigen::Vector2d& pixel) const {
  return ecef_from_sensor_ * sensor_->ViewDirectionFromPixel(pixel);
}

std::optional<Eigen::Vector3d> ImagingGeometry::GroundPointFromPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d d = ViewDirectionInEcef(pixel);
  const auto l = body_.IntersectRay(satellite_.position_in_ecef_m, d);
  if (!l) return std::nullopt;
  return Eigen::Vector3d(satellite_.position_in_ecef_m + *l * d);
}

std::optional<Eigen::Vector2d> ImagingGeometry::AuxFromEcefDirection(const Eigen::Vector3d& d) const {
  const Eigen::Vector3d r = reference_.aux_from_ecef * d;  // r' = M M0 r  (11)
  const Eigen::Vector3d& p = satellite_in_aux_m_;          // P0' = M P0
  // The ray must head toward the plane Z' = 0 (Z0' > 0, so r'_z < 0).
  if (!(r.z() * p.z() < 0.0)) return std::nullopt;
  return Eigen::Vector2d(p.x() - p.z() * r.x() / r.z(), p.y() - p.z() * r.y() / r.z());  // (12)
}

std::optional<Eigen::Vector2d> ImagingGeometry::AuxFromPixel(const Eigen::Vector2d& pixel) const {
  return AuxFromEcefDirection(ViewDirectionInEcef(pixel));
}

std::optional<Eigen::Vector3d> ImagingGeometry::GroundPointFromAux(const Eigen::Vector2d& q) const {
  const Eigen::Vector3d p1 = reference_.aux_from_ecef.transpose() * Eigen::Vector3d(q.x(), q.y(), 0.0);  // (13)
  const Eigen::Vector3d& p0 = satellite_.position_in_ecef_m;
  const auto l = body_.IntersectRay(p0, p1 - p0);  // (14) into (4)
  if (!l) return std::nullopt;
  return Eigen::Vector3d(p0 + *l * (p1 - p0));
}

std::optional<Eigen::Vector2d> ImagingGeometry::PixelFromAux(const Eigen::Vector2d& q) const {
  const Eigen::Vector3d p1 = reference_.aux_from_ecef.transpose() * Eigen::Vector3d(q.x(), q.y(), 0.0);
  const Eigen::Vector3d d_sensor = ecef_from_sensor_.transpose() * (p1 - satellite_.position_in_ecef_m);
  return sensor_->PixelFromViewDirection(d_sensor);
}

std::optional<Geodetic> ImagingGeometry::GeodeticFromPixel(const Eigen::Vector2d& pixel) const {
  const auto g = GroundPointFromPixel(pixel);
  if (!g) return std::nullopt;
  return body_.GeodeticFromSurfacePoint(*g);  // (15)
}

PixelLookup ImagingGeometry::PixelFromGroundPoint(const Eigen::Vector3d& g) const {
  PixelLookup out;
  if (!body_.IsVisibleFrom(g, satellite_.position_in_ecef_m)) return out;
  const auto pixel =
      sensor_->PixelFromViewDirection(ecef_from_sensor_.transpose() * (g - satellite_.position_in_ecef_m));
  if (!pixel) {
    out.visibility = Visibility::kBehindSensor;
    return out;
  }
  out.visibility = Visibility::kVisible;
  out.pixel = *pixel;
  return out;
}

PixelLookup ImagingGeometry::PixelFromGeodetic(const Geodetic& geodetic) const {
  return PixelFromGroundPoint(body_.EcefFromGeodetic({geodetic.lon_rad, geodetic.lat_rad, 0.0}));
}

ImageOrientation OrientationOf(const ImageMetadata& metadata) {
  const ImagingGeometry g = metadata.Geometry();
  Geodetic at = metadata.body.GeodeticFromEcef(metadata.satellite.position_in_ecef_m);
  at.height_m = 0.0;
  Geodetic north = at, east = at;
  north.lat_rad += RadFromDeg(1.0);
  east.lon_rad += RadFromDeg(1.0);
  const PixelLookup c = g.PixelFromGeodetic(at), n = g.PixelFromGeodetic(north), e = g.PixelFromGeodetic(east);
  ImageOrientation o;
  if (c.visibility == Visibility::kVisible && n.visibility == Visibility::kVisible)
    o.north_up = n.pixel.y() < c.pixel.y();
  if (c.visibility == Visibility::kVisible && e.visibility == Visibility::kVisible)
    o.east_right = e.pixel.x() > c.pixel.x();
  return o;
}

}  // namespace limbus
