#include "limbus/geometry/reference_ellipse.h"

#include <cmath>

#include <Eigen/Geometry>

#include "limbus/conventions.h"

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
  e.semi_major_m = ae * std::sqrt(((x2 + y2) * be2 + z2 * ae2) / denominator);         // (7)
  e.semi_minor_m = std::sqrt(((x2 + y2) * be2 * be2 + z2 * ae2 * ae2) / denominator);  // (8)
  return e;
}

double ReferenceEllipse::Implicit(const Eigen::Vector2d& p) const {
  const double u = p.x() / semi_major_m, v = p.y() / semi_minor_m;
  return u * u + v * v - 1.0;
}

std::vector<Eigen::Vector3d> LimbTangencyPoints(const BodyEllipsoid& body, const Eigen::Vector3d& viewer_in_ecef_m,
                                                int count) {
  // In u = x / (a, a, b) the body is the unit sphere and the tangency set is
  // the circle {|u| = 1, u.p = 1}: centre p/|p|^2, radius sqrt(1 - 1/|p|^2).
  const Eigen::Vector3d scale(body.equatorial_radius_m(), body.equatorial_radius_m(), body.polar_radius_m());
  const Eigen::Vector3d p = viewer_in_ecef_m.cwiseQuotient(scale);
  const Eigen::Vector3d e1 = p.unitOrthogonal(), e2 = p.normalized().cross(e1);
  const double rho = std::sqrt(1.0 - 1.0 / p.squaredNorm());
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double t = 2 * kPi * i / count;
    out.push_back((p / p.squaredNorm() + rho * (std::cos(t) * e1 + std::sin(t) * e2)).cwiseProduct(scale));
  }
  return out;
}

}  // namespace limbus
