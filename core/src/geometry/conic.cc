#include "limbus/geometry/conic.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "kernels/kernels.h"
#include "limbus/conventions.h"
#include "limbus/simd.h"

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

std::optional<Ellipse> ScaledAlongY(const Ellipse& e, double y_scale) {
  // (x, y) lies on e iff (x, y_scale y) lies on the result: put y = y' / y_scale into e's conic.
  Conic c = e.ToConic();
  c.coefficients[1] /= y_scale;
  c.coefficients[2] /= y_scale * y_scale;
  c.coefficients[4] /= y_scale;
  return EllipseFromConic(c);
}

std::optional<NormalisedPoints> NormalisePoints(const std::vector<Eigen::Vector2d>& in, double mean_distance) {
  if (in.empty()) return std::nullopt;
  NormalisedPoints n;
  for (const auto& p : in) {
    if (!p.allFinite()) return std::nullopt;
    n.mean += p;
  }
  n.mean /= static_cast<double>(in.size());
  double spread = 0.0;
  for (const auto& p : in) spread += (p - n.mean).norm();
  spread /= static_cast<double>(in.size());
  if (!(spread > 0.0)) return std::nullopt;
  n.scale = mean_distance / spread;
  n.points.reserve(in.size());
  for (const auto& p : in) n.points.push_back((p - n.mean) * n.scale);
  return n;
}

Conic DenormaliseConic(const Eigen::Matrix<double, 6, 1>& c, const NormalisedPoints& n) {
  const double s = n.scale, mx = n.mean.x(), my = n.mean.y();
  const double A = c[0] * s * s, B = c[1] * s * s, C = c[2] * s * s, D = c[3] * s, E = c[4] * s, F = c[5];
  Conic out;
  out.coefficients << A, B, C, D - 2 * A * mx - B * my, E - B * mx - 2 * C * my,
      F + A * mx * mx + B * mx * my + C * my * my - D * mx - E * my;
  out.coefficients.normalize();
  return out;
}

std::optional<Conic> FitConicAlgebraic(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 5) return std::nullopt;
  const auto n = NormalisePoints(points, std::sqrt(2.0));
  if (!n) return std::nullopt;
  // Scatter matrix of the design rows; its eigenvector of the smallest
  // eigenvalue minimises sum (row . c)^2 with |c| = 1.
  Eigen::Matrix<double, 6, 6> scatter = Eigen::Matrix<double, 6, 6>::Zero();
  for (const Eigen::Vector2d& q : n->points) {
    Eigen::Matrix<double, 6, 1> row;
    row << q.x() * q.x(), q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(scatter.selfadjointView<Eigen::Lower>());
  if (eig.eigenvalues()[1] <= 1e-14 * eig.eigenvalues()[5]) return std::nullopt;  // rank < 5: degenerate
  return DenormaliseConic(eig.eigenvectors().col(0), *n);
}

namespace {

// The ellipse's axes and inverse squared semi-axes, for Sampson distances.
struct SampsonFrame {
  explicit SampsonFrame(const Ellipse& e)
      : c(std::cos(e.tilt_rad)),
        s(std::sin(e.tilt_rad)),
        ia2(1.0 / (e.semi_major * e.semi_major)),
        ib2(1.0 / (e.semi_minor * e.semi_minor)),
        centre(e.centre) {}
  double operator()(const Eigen::Vector2d& p) const {
    const double dx = p.x() - centre.x(), dy = p.y() - centre.y();
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    const double f = u * u * ia2 + v * v * ib2 - 1.0;
    const double gu = u * ia2, gv = v * ib2;  // half the gradient; |.| well inside double range for any limb
    return f / (2.0 * std::sqrt(gu * gu + gv * gv));
  }
  double c, s, ia2, ib2;
  Eigen::Vector2d centre;
};

}  // namespace

double SampsonDistance(const Ellipse& e, const Eigen::Vector2d& p) { return SampsonFrame(e)(p); }

namespace {

// The loops of SampsonDistances and SampsonDistancesAndGradients, each value
// on its own (no sum across points): inlined where they are called and into
// an AVX2 copy (kernels/kernels.h), which the compiler vectorises two and four points a step
// with the same operations on each value, so the same bits.
[[gnu::always_inline]] inline void DistancesLoop(const SampsonFrame& frame, const Eigen::Vector2d* points,
                                                 std::size_t count, double* out, double scale) {
  for (std::size_t i = 0; i < count; ++i) out[i] = scale * frame(points[i]);
}

[[gnu::always_inline]] inline void GradientsLoop(const SampsonFrame& f, double dia2, double dib2,
                                                 const Eigen::Vector2d* points, std::size_t count, double* out,
                                                 double* gradient, double scale) {
  for (std::size_t i = 0; i < count; ++i) {
    const double dx = points[i].x() - f.centre.x(), dy = points[i].y() - f.centre.y();
    const double u = f.c * dx + f.s * dy, v = -f.s * dx + f.c * dy;
    const double big_f = u * u * f.ia2 + v * v * f.ib2 - 1.0;
    const double gu = u * f.ia2, gv = v * f.ib2, g = std::sqrt(gu * gu + gv * gv);
    const double r = big_f / (2.0 * g);
    out[i] = scale * r;
    // Per parameter (centre x, centre y, a, b, tilt), from d u, d v, d(1/a^2)
    // and d(1/b^2): d_f = 2 (gu du + gv dv) + u^2 da + v^2 db and d_g = (gu
    // (ia2 du + u da) + gv (ib2 dv + v db)) / g, written without the terms a
    // parameter's zero derivatives leave (the same values: the compiler may not
    // drop 0 * x itself). dr = (d_f / 2 - r d_g) / g: by 1 / g, one division,
    // not fifteen (the residual itself is divided, as SampsonDistances divides it).
    const double inv_g = 1.0 / g;
    auto put = [&](int k, double d_f, double d_g) {
      gradient[5 * i + static_cast<std::size_t>(k)] = scale * ((0.5 * d_f - r * (d_g * inv_g)) * inv_g);
    };
    put(0, 2.0 * (gu * -f.c + gv * f.s), gu * (f.ia2 * -f.c) + gv * (f.ib2 * f.s));    // du = -c, dv = s
    put(1, 2.0 * (gu * -f.s + gv * -f.c), gu * (f.ia2 * -f.s) + gv * (f.ib2 * -f.c));  // du = -s, dv = -c
    put(2, u * u * dia2, gu * (u * dia2));                                             // d(1/a^2)
    put(3, v * v * dib2, gv * (v * dib2));                                             // d(1/b^2)
    put(4, 2.0 * (gu * v + gv * -u), gu * (f.ia2 * v) + gv * (f.ib2 * -u));            // du = v, dv = -u
  }
}

#if LIMBUS_KERNELS_AVX2
LIMBUS_AVX2_FUNCTION void DistancesAvx2(const SampsonFrame& f, const Eigen::Vector2d* p, std::size_t n, double* out,
                                        double scale) {
  DistancesLoop(f, p, n, out, scale);
}
LIMBUS_AVX2_FUNCTION void GradientsAvx2(const SampsonFrame& f, double dia2, double dib2, const Eigen::Vector2d* p,
                                        std::size_t n, double* out, double* gradient, double scale) {
  GradientsLoop(f, dia2, dib2, p, n, out, gradient, scale);
}
#endif

}  // namespace

void SampsonDistances(const Ellipse& e, const std::vector<Eigen::Vector2d>& points, double* out, double scale) {
  const SampsonFrame frame(e);
#if LIMBUS_KERNELS_AVX2
  if (ActiveSimdLevel() == SimdLevel::kAvx2) return DistancesAvx2(frame, points.data(), points.size(), out, scale);
#endif
  DistancesLoop(frame, points.data(), points.size(), out, scale);
}

void SampsonDistancesAndGradients(const Ellipse& e, const std::vector<Eigen::Vector2d>& points, double* out,
                                  double* gradient, double scale) {
  const SampsonFrame f(e);
  // d(1/a^2)/da and d(1/b^2)/db.
  const double dia2 = -2.0 * f.ia2 / e.semi_major, dib2 = -2.0 * f.ib2 / e.semi_minor;
#if LIMBUS_KERNELS_AVX2
  if (ActiveSimdLevel() == SimdLevel::kAvx2)
    return GradientsAvx2(f, dia2, dib2, points.data(), points.size(), out, gradient, scale);
#endif
  GradientsLoop(f, dia2, dib2, points.data(), points.size(), out, gradient, scale);
}

}  // namespace limbus
