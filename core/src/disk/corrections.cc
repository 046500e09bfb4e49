#include "limbus/disk/corrections.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/SVD>

#include "limbus/conventions.h"

namespace limbus {
namespace {

// Tilt alpha of a cone of half-angle theta whose cut with the plane at
// distance d has its centre at x: x = d sin 2a / (cos 2theta + cos 2a).
double ConeTiltFromCentre(double x, double d, double theta) {
  const double phase = std::atan2(x, d);
  return 0.5 * (phase + std::asin(std::clamp(x * std::cos(2 * theta) / std::hypot(d, x), -1.0, 1.0)));
}

// Distance D of the satellite (along its nominal direction) at which the limb's
// angular semi-axis equals `angular` (semi-axis over the distance to plane (6)).
double DistanceFromAngularSemiAxis(const BodyEllipsoid& body, const Eigen::Vector3d& p0_nominal, double angular,
                                   bool major) {
  auto g = [&](double dist) {
    const Eigen::Vector3d p = p0_nominal.normalized() * dist;
    const ReferenceEllipse r = ReferenceEllipse::Compute(body, p);
    return (major ? r.semi_major_m : r.semi_minor_m) / r.S().dot(p);
  };
  double lo = 1.0001 * body.equatorial_radius_m(), hi = 100.0 * p0_nominal.norm();
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > angular ? lo : hi) = mid;  // g decreases with distance
  }
  return 0.5 * (lo + hi);
}

// x^i y^j by repeated multiplication: exact for the exponents 0-2 as std::pow
// is, and without its library call per term (most of the fit's time).
double Monomial(const Eigen::Vector2d& q, const std::pair<int, int>& exponent) {
  double v = 1.0;
  for (int i = 0; i < exponent.first; ++i) v *= q.x();
  for (int j = 0; j < exponent.second; ++j) v *= q.y();
  return v;
}

// Epsilon, and the ellipse with its lines' stretch undone: epsilon multiplies
// the scan function's r_y (SPEC 1.8), so the limb is seen squeezed in y by
// 1 / epsilon, and the unsqueezed limb has the reference's axis ratio k.
// Fixed-point iteration on (a'/b') / k of the unsqueezed ellipse (untilted,
// the first round is exact; a tilt couples the axes weakly): six rounds, and
// CorrectionEstimate.ForwardModelIsInvertedByComputeCorrections holds the
// result to 1e-8 with tilts up to 600".
std::pair<double, Ellipse> UnsqueezedLines(const Ellipse& fitted_aux_m, double axis_ratio) {
  double epsilon = 1.0;
  Ellipse unsqueezed = fitted_aux_m;
  for (int round = 0; round < 6; ++round) {
    epsilon *= (unsqueezed.semi_major / unsqueezed.semi_minor) / axis_ratio;
    const auto e = ScaledAlongY(fitted_aux_m, epsilon);
    if (!e) break;
    unsqueezed = *e;
  }
  return {epsilon, unsqueezed};
}

}  // namespace

Corrections ComputeCorrections(const Ellipse& fitted_aux_m, bool tilt_fixed, const Eigen::Vector3d& satellite_in_ecef_m,
                               const ReferenceEllipse& reference, const BodyEllipsoid& apparent_body) {
  Corrections c;
  const auto [epsilon, limb] = UnsqueezedLines(fitted_aux_m, reference.AxisRatio());
  const double plane_distance_m = reference.S().dot(satellite_in_ecef_m);
  const double theta_x = std::atan(reference.semi_major_m / plane_distance_m),
               theta_y = std::atan(reference.semi_minor_m / plane_distance_m);
  c.pitch_arcsec = ArcsecFromRad(-ConeTiltFromCentre(limb.centre.x(), plane_distance_m, theta_x));
  c.roll_arcsec = ArcsecFromRad(-ConeTiltFromCentre(limb.centre.y(), plane_distance_m, theta_y));
  c.yaw_arcsec = ArcsecFromRad(tilt_fixed ? 0.0 : limb.tilt_rad);
  c.pitch_paper_arcsec = ArcsecFromRad(-std::atan(fitted_aux_m.centre.x() / satellite_in_ecef_m.norm()));
  c.roll_paper_arcsec = ArcsecFromRad(-std::atan(fitted_aux_m.centre.y() / satellite_in_ecef_m.norm()));
  const double d_major =
      DistanceFromAngularSemiAxis(apparent_body, satellite_in_ecef_m, limb.semi_major / plane_distance_m, true);
  const double d_minor =
      DistanceFromAngularSemiAxis(apparent_body, satellite_in_ecef_m, limb.semi_minor / plane_distance_m, false);
  c.altitude_m = 0.5 * (d_major + d_minor) - satellite_in_ecef_m.norm();
  c.altitude_paper_m =
      satellite_in_ecef_m.norm() *
      (0.5 * (reference.semi_major_m / fitted_aux_m.semi_major + reference.semi_minor_m / fitted_aux_m.semi_minor) -
       1.0);
  c.scale_epsilon = epsilon;
  return c;
}

TwinOnReference::TwinOnReference(const Ellipse& fitted_aux_m, const ReferenceEllipse& reference)
    : fitted_(fitted_aux_m),
      reference_a_m_(reference.semi_major_m),
      reference_b_m_(reference.semi_minor_m),
      cos_tilt_(std::cos(fitted_aux_m.tilt_rad)),
      sin_tilt_(std::sin(fitted_aux_m.tilt_rad)) {}

Eigen::Vector2d TwinOnReference::operator()(const Eigen::Vector2d& point_aux_m) const {
  const double c = cos_tilt_, s = sin_tilt_;
  const Eigen::Vector2d d = point_aux_m - fitted_.centre;
  return {(d.x() * c + d.y() * s) * reference_a_m_ / fitted_.semi_major,
          (d.y() * c - d.x() * s) * reference_b_m_ / fitted_.semi_minor};
}

GeoreferencingPolynomial FitGeoreferencingPolynomial(const std::vector<Eigen::Vector2d>& from_px,
                                                     const std::vector<Eigen::Vector2d>& to_px, int degree) {
  GeoreferencingPolynomial poly;
  poly.degree = degree;
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) poly.exponents.emplace_back(total - j, j);
  poly.unknowns = static_cast<int>(poly.exponents.size());
  if (from_px.size() < static_cast<size_t>(poly.unknowns) || from_px.size() != to_px.size()) {
    poly.unknowns = 0;
    poly.exponents.clear();
    return poly;
  }
  poly.fitted = true;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : from_px) mean += p;
  mean /= static_cast<double>(from_px.size());
  double spread = 0;
  for (const auto& p : from_px) spread = std::max(spread, (p - mean).cwiseAbs().maxCoeff());
  poly.origin_px = mean;
  poly.scale_px = spread > 0 ? spread : 1.0;
  Eigen::MatrixXd a(static_cast<int>(from_px.size()), poly.unknowns), b(static_cast<int>(from_px.size()), 2);
  for (size_t i = 0; i < from_px.size(); ++i) {
    const Eigen::Vector2d q = (from_px[i] - mean) / poly.scale_px;
    for (int k = 0; k < poly.unknowns; ++k)
      a(static_cast<int>(i), k) = Monomial(q, poly.exponents[static_cast<size_t>(k)]);
    b.row(static_cast<int>(i)) = to_px[i].transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-10);
  poly.rank = static_cast<int>(svd.rank());
  poly.coefficients = svd.solve(b);  // minimum-norm where rank-deficient
  double sum = 0;
  for (size_t i = 0; i < from_px.size(); ++i) {
    const double e = (poly.Apply(from_px[i]) - to_px[i]).norm();
    sum += e * e;
    poly.max_px = std::max(poly.max_px, e);
  }
  poly.rms_px = std::sqrt(sum / static_cast<double>(from_px.size()));
  return poly;
}

Eigen::Vector2d GeoreferencingPolynomial::Apply(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d q = (pixel - origin_px) / scale_px;
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (int k = 0; k < unknowns; ++k) {
    out += Monomial(q, exponents[static_cast<size_t>(k)]) * coefficients.row(k).transpose();
  }
  return out;
}

}  // namespace limbus
