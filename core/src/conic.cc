#include "limbus/conic.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "limbus/conventions.h"

namespace limbus {

double Conic::Evaluate(const Eigen::Vector2d& p) const {
  const auto& c = coefficients;
  return c[0] * p.x() * p.x() + c[1] * p.x() * p.y() + c[2] * p.y() * p.y() + c[3] * p.x() + c[4] * p.y() + c[5];
}

bool Conic::IsEllipse() const { return EllipseFromConic(*this).has_value(); }

Conic Ellipse::ToConic() const {
  const double c = std::cos(tilt_rad), s = std::sin(tilt_rad);
  const double ia2 = 1.0 / (semi_major * semi_major), ib2 = 1.0 / (semi_minor * semi_minor);
  // u = c dx + s dy, v = -s dx + c dy;  u^2/a^2 + v^2/b^2 = 1.
  const double A = c * c * ia2 + s * s * ib2;
  const double B = 2.0 * c * s * (ia2 - ib2);
  const double C = s * s * ia2 + c * c * ib2;
  const double x0 = centre.x(), y0 = centre.y();
  Conic out;
  out.coefficients << A, B, C, -2 * A * x0 - B * y0, -B * x0 - 2 * C * y0,
      A * x0 * x0 + B * x0 * y0 + C * y0 * y0 - 1.0;
  out.coefficients.normalize();
  return out;
}

Eigen::Vector2d Ellipse::PointAt(double t) const {
  const double c = std::cos(tilt_rad), s = std::sin(tilt_rad);
  const double u = semi_major * std::cos(t), v = semi_minor * std::sin(t);
  return centre + Eigen::Vector2d(c * u - s * v, s * u + c * v);
}

double Ellipse::Implicit(const Eigen::Vector2d& p) const {
  const double c = std::cos(tilt_rad), s = std::sin(tilt_rad);
  const Eigen::Vector2d d = p - centre;
  const double u = (c * d.x() + s * d.y()) / semi_major, v = (-s * d.x() + c * d.y()) / semi_minor;
  return u * u + v * v - 1.0;
}

std::optional<Ellipse> EllipseFromConic(const Conic& conic) {
  const auto& k = conic.coefficients;
  if (!k.allFinite()) return std::nullopt;
  const double A = k[0], B = k[1], C = k[2], D = k[3], E = k[4], F = k[5];
  const double det = 4 * A * C - B * B;
  if (!(det > 0.0)) return std::nullopt;
  Ellipse e;
  e.centre = {(B * E - 2 * C * D) / det, (B * D - 2 * A * E) / det};
  const double f0 = F + 0.5 * (D * e.centre.x() + E * e.centre.y());  // value at the centre
  Eigen::Matrix2d q;
  q << A, B / 2, B / 2, C;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending; same sign since det > 0
  // Real ellipse: -f0 / lambda > 0 for both.
  if (!(-f0 / lambda[0] > 0.0) || !(-f0 / lambda[1] > 0.0)) return std::nullopt;
  // The major axis goes with the smaller |lambda|.
  const int major = std::abs(lambda[0]) <= std::abs(lambda[1]) ? 0 : 1;
  e.semi_major = std::sqrt(-f0 / lambda[major]);
  e.semi_minor = std::sqrt(-f0 / lambda[1 - major]);
  const Eigen::Vector2d axis = eig.eigenvectors().col(major);
  double tilt = std::atan2(axis.y(), axis.x());
  if (tilt > kPi / 2) tilt -= kPi;
  if (tilt <= -kPi / 2) tilt += kPi;
  e.tilt_rad = tilt;
  return e;
}

std::optional<Conic> FitConicAlgebraic(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  if (n < 5) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) {
    if (!p.allFinite()) return std::nullopt;
    mean += p;
  }
  mean /= n;
  double spread = 0.0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= n;
  if (!(spread > 0.0)) return std::nullopt;
  const double s = std::sqrt(2.0) / spread;
  // Scatter matrix of the design rows; its eigenvector of the smallest
  // eigenvalue minimises sum (row . c)^2 with |c| = 1.
  Eigen::Matrix<double, 6, 6> scatter = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d q = (points[i] - mean) * s;
    Eigen::Matrix<double, 6, 1> row;
    row << q.x() * q.x(), q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(scatter.selfadjointView<Eigen::Lower>());
  if (eig.eigenvalues()[1] <= 1e-14 * eig.eigenvalues()[5]) return std::nullopt;  // rank < 5: degenerate
  const Eigen::Matrix<double, 6, 1> c = eig.eigenvectors().col(0);
  // Undo the normalisation: q = s (p - m).
  const double A = c[0] * s * s, B = c[1] * s * s, C = c[2] * s * s;
  const double D = c[3] * s, E = c[4] * s, F = c[5];
  const double mx = mean.x(), my = mean.y();
  Conic out;
  out.coefficients << A, B, C, D - 2 * A * mx - B * my, E - B * mx - 2 * C * my,
      F + A * mx * mx + B * mx * my + C * my * my - D * mx - E * my;
  out.coefficients.normalize();
  return out;
}

}  // namespace limbus
