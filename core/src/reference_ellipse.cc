#include "limbus/reference_ellipse.h"

#include <cmath>

#include <Eigen/Geometry>

namespace limbus {

ReferenceEllipse ReferenceEllipse::Compute(const BodyEllipsoid& body, const Eigen::Vector3d& p0) {
  const double ae = body.equatorial_radius_m(), be = body.polar_radius_m();
  const double ae2 = ae * ae, be2 = be * be;
  const double x2 = p0.x() * p0.x(), y2 = p0.y() * p0.y(), z2 = p0.z() * p0.z();

  ReferenceEllipse e;
  const Eigen::Vector3d s = Eigen::Vector3d(p0.x(), p0.y(), p0.z() * ae2 / be2).normalized();  // (5)
  const Eigen::Vector3d a = Eigen::Vector3d(-p0.y(), p0.x(), 0.0).normalized();
  const Eigen::Vector3d b = s.cross(a);
  e.aux_from_ecef.row(0) = a.transpose();
  e.aux_from_ecef.row(1) = b.transpose();
  e.aux_from_ecef.row(2) = s.transpose();

  const double denominator = (x2 + y2) * be2 + z2 * ae2 - ae2 * be2;
  e.semi_major_m = ae * std::sqrt(((x2 + y2) * be2 + z2 * ae2) / denominator);        // (7)
  e.semi_minor_m = std::sqrt(((x2 + y2) * be2 * be2 + z2 * ae2 * ae2) / denominator);  // (8)
  return e;
}

double ReferenceEllipse::Implicit(const Eigen::Vector2d& p) const {
  const double u = p.x() / semi_major_m, v = p.y() / semi_minor_m;
  return u * u + v * v - 1.0;
}

}  // namespace limbus
