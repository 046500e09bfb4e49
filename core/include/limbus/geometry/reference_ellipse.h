// limbus/geometry/reference_ellipse.h -- the auxiliary plane and the reference ellipse
// (SPEC 1.2, paper (5)-(10)).
//
// Rays from the satellite P0 tangent to the body touch it on the plane (5)
// with normal S = (X0, Y0, Z0 a^2/b^2)/|..|. Projected from P0 onto the
// parallel plane through the body centre (6), the tangency ellipse becomes the
// reference ellipse X'^2/a^2 + Y'^2/b^2 = 1 (9), centred at 0, with a along
// A = (-Y0, X0, 0)/|..| (east) and b along B = S x A (north). M (10) has rows
// A, B, S: point_in_aux = aux_from_ecef * point_in_ecef.
// Tests: tangent rays built independently land on (9) to 1e-12 relative, and
// (7), (8) equal a brute-force search over the tangency ellipse to 1e-12.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "limbus/geometry/ellipsoid.h"

namespace limbus {

struct ReferenceEllipse {
  Eigen::Matrix3d aux_from_ecef = Eigen::Matrix3d::Identity();  // M, rows A, B, S
  double semi_major_m = 0.0;                                    // a, along X' (paper (7))
  double semi_minor_m = 0.0;                                    // b, along Y' (paper (8))

  // Requires the satellite outside the body and off the polar axis.
  static ReferenceEllipse Compute(const BodyEllipsoid& body, const Eigen::Vector3d& satellite_in_ecef_m);

  double AxisRatio() const { return semi_major_m / semi_minor_m; }  // k = a/b
  Eigen::Vector3d A() const { return aux_from_ecef.row(0).transpose(); }
  Eigen::Vector3d B() const { return aux_from_ecef.row(1).transpose(); }
  Eigen::Vector3d S() const { return aux_from_ecef.row(2).transpose(); }
  // (X'/a)^2 + (Y'/b)^2 - 1 for a point of the auxiliary plane, metres.
  double Implicit(const Eigen::Vector2d& point_in_aux_m) const;
};

// `count` points where rays from the viewer touch the ellipsoid (the limb),
// evenly in the tangency ellipse's parameter: in u = x / (a, a, b) the body is
// the unit sphere and the tangency set the circle {|u| = 1, u.p = 1}.
std::vector<Eigen::Vector3d> LimbTangencyPoints(const BodyEllipsoid& body, const Eigen::Vector3d& viewer_in_ecef_m,
                                                int count);

}  // namespace limbus
