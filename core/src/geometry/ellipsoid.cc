#include "limbus/geometry/ellipsoid.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>

#include "limbus/conventions.h"

namespace limbus {

BodyEllipsoid::BodyEllipsoid(double equatorial_radius_m, double polar_radius_m, std::string name)
    : a_m_(equatorial_radius_m), b_m_(polar_radius_m), name_(std::move(name)) {
  if (!std::isfinite(a_m_) || !std::isfinite(b_m_) || a_m_ <= 0.0 || b_m_ <= 0.0 || b_m_ > a_m_) {
    std::ostringstream msg;
    msg << "body ellipsoid needs finite radii with 0 < polar <= equatorial, got equatorial " << a_m_ << " m, polar "
        << b_m_ << " m";
    throw std::invalid_argument(msg.str());
  }
}

BodyEllipsoid BodyEllipsoid::Wgs84() {
  const double a = GeographicLib::Constants::WGS84_a();
  const double f = GeographicLib::Constants::WGS84_f();
  return BodyEllipsoid(a, a * (1.0 - f), "WGS84");
}

BodyEllipsoid BodyEllipsoid::Sphere(double radius_m) { return BodyEllipsoid(radius_m, radius_m, "sphere"); }

BodyEllipsoid BodyEllipsoid::Raised(double height_m) const {
  return BodyEllipsoid(a_m_ + height_m, b_m_ + height_m, height_m == 0.0 ? name_ : name_ + "+limb");
}

double BodyEllipsoid::Implicit(const Eigen::Vector3d& p) const {
  return (p.x() * p.x() + p.y() * p.y()) / (a_m_ * a_m_) + p.z() * p.z() / (b_m_ * b_m_) - 1.0;
}

Eigen::Vector3d BodyEllipsoid::Normal(const Eigen::Vector3d& p) const {
  return {p.x() / (a_m_ * a_m_), p.y() / (a_m_ * a_m_), p.z() / (b_m_ * b_m_)};
}

std::optional<double> BodyEllipsoid::IntersectRay(const Eigen::Vector3d& origin,
                                                  const Eigen::Vector3d& direction) const {
  // Scale to the unit sphere: u = diag(1/a, 1/a, 1/b) x; then |o + l d|^2 = 1.
  const Eigen::Vector3d scale(1.0 / a_m_, 1.0 / a_m_, 1.0 / b_m_);
  const Eigen::Vector3d o = origin.cwiseProduct(scale);
  const Eigen::Vector3d d = direction.cwiseProduct(scale);
  const double qa = d.squaredNorm();
  const double qb = o.dot(d);  // half the linear coefficient
  const double qc = o.squaredNorm() - 1.0;
  if (!(qa > 0.0)) return std::nullopt;
  const double disc = qb * qb - qa * qc;
  if (disc < 0.0) return std::nullopt;
  // Stable roots: q = -(qb + sign(qb) sqrt(disc)); roots q/qa and qc/q.
  const double sq = std::sqrt(disc);
  const double q = -(qb + std::copysign(sq, qb));
  double l1 = q / qa;
  double l2 = (q != 0.0) ? qc / q : l1;
  if (l1 > l2) std::swap(l1, l2);
  if (l1 > 0.0) return l1;
  if (l2 > 0.0) return l2;
  return std::nullopt;
}

bool BodyEllipsoid::IsVisibleFrom(const Eigen::Vector3d& p, const Eigen::Vector3d& viewer) const {
  return (viewer - p).dot(Normal(p)) > 0.0;
}

Eigen::Vector3d BodyEllipsoid::EcefFromGeodetic(const Geodetic& g) const {
  const GeographicLib::Geocentric earth(a_m_, flattening());
  Eigen::Vector3d p;
  earth.Forward(DegFromRad(g.lat_rad), DegFromRad(g.lon_rad), g.height_m, p.x(), p.y(), p.z());
  return p;
}

Geodetic BodyEllipsoid::GeodeticFromEcef(const Eigen::Vector3d& p) const {
  const GeographicLib::Geocentric earth(a_m_, flattening());
  double lat_deg = 0, lon_deg = 0, h = 0;
  earth.Reverse(p.x(), p.y(), p.z(), lat_deg, lon_deg, h);
  return {RadFromDeg(lon_deg), RadFromDeg(lat_deg), h};
}

Geodetic BodyEllipsoid::GeodeticFromSurfacePoint(const Eigen::Vector3d& p) const {
  const double rho = std::hypot(p.x(), p.y());
  return {std::atan2(p.y(), p.x()), std::atan2(p.z() * a_m_ * a_m_, b_m_ * b_m_ * rho), 0.0};
}

}  // namespace limbus
