// limbus/ellipsoid.h -- the body ellipsoid (paper (4)) and what is done on it.
//
// (X^2 + Y^2) / a^2 + Z^2 / b^2 = 1 in the Earth-fixed frame (conventions.h).
// WGS84 comes from GeographicLib's constants; any oblate or spherical body with
// 0 < b <= a is allowed. Geodetic conversions use GeographicLib::Geocentric
// (exact to round-off for any height); the on-surface latitude of paper (15) is
// offered too and tested against it (agreement < 1e-12 rad).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace limbus {

struct Geodetic {
  double lon_rad = 0.0;   // positive east, in (-pi, pi]
  double lat_rad = 0.0;   // geodetic, positive north
  double height_m = 0.0;  // above the ellipsoid
};

class BodyEllipsoid {
 public:
  // a: equatorial radius, b: polar radius, metres, 0 < b <= a, both finite.
  // Throws std::invalid_argument naming the bad value otherwise.
  BodyEllipsoid(double equatorial_radius_m, double polar_radius_m, std::string name = "custom");

  static BodyEllipsoid Wgs84();
  static BodyEllipsoid Sphere(double radius_m);

  double equatorial_radius_m() const { return a_m_; }
  double polar_radius_m() const { return b_m_; }
  double flattening() const { return (a_m_ - b_m_) / a_m_; }
  const std::string& name() const { return name_; }
  // Both radii raised by height_m (which may be negative): the body whose limb
  // an atmosphere of that height shows. Named "NAME+limb" unless height_m is 0.
  BodyEllipsoid Raised(double height_m) const;

  // Implicit function (X^2+Y^2)/a^2 + Z^2/b^2 - 1: < 0 inside, 0 on, > 0 outside.
  double Implicit(const Eigen::Vector3d& point_in_ecef) const;
  // Outward (unnormalised) normal N/2 = (X/a^2, Y/a^2, Z/b^2).
  Eigen::Vector3d Normal(const Eigen::Vector3d& point_in_ecef) const;

  // Smallest positive l with origin + l * direction on the ellipsoid (paper
  // (14) into (4)); nullopt when the ray misses or only grazes behind. The
  // direction need not be unit length.
  std::optional<double> IntersectRay(const Eigen::Vector3d& origin_in_ecef,
                                     const Eigen::Vector3d& direction_in_ecef) const;

  // True when the surface point is seen from `viewer` (the straight line from
  // the viewer meets the ellipsoid first at this point): (viewer - p) . N(p) > 0.
  bool IsVisibleFrom(const Eigen::Vector3d& point_on_surface_in_ecef, const Eigen::Vector3d& viewer_in_ecef) const;

  Eigen::Vector3d EcefFromGeodetic(const Geodetic& geodetic) const;
  Geodetic GeodeticFromEcef(const Eigen::Vector3d& point_in_ecef) const;
  // Paper (15): lon = atan(Y/X), lat = atan(Z a^2 / (b^2 sqrt(X^2+Y^2))); exact
  // for points ON the surface only.
  Geodetic GeodeticFromSurfacePoint(const Eigen::Vector3d& point_on_surface_in_ecef) const;

 private:
  double a_m_;
  double b_m_;
  std::string name_;
};

}  // namespace limbus
