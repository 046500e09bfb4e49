#include "limbus/disk/ellipse_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <ceres/ceres.h>

#include "common/compressed_cost.h"
#include "limbus/common/enum_names.h"
#include "limbus/common/errors.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"

namespace limbus {
namespace {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

// Fits run on points moved to their centroid and scaled to unit mean
// distance (NormalisePoints), for conditioning; conics are mapped back.
using Normalisation = NormalisedPoints;

Eigen::VectorXd SampsonDistances(const Ellipse& e, const std::vector<Eigen::Vector2d>& pts) {
  Eigen::VectorXd d(static_cast<Eigen::Index>(pts.size()));
  SampsonDistances(e, pts, d.data());
  return d;
}

// Each point's exact Sampson gradient (SampsonDistancesAndGradients) with
// respect to (centre x, centre y, a, b, tilt), a row per point.
using SampsonJacobian = Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>;
SampsonJacobian SampsonGradients(const Ellipse& e, const std::vector<Eigen::Vector2d>& pts) {
  std::vector<double> distance(pts.size());
  SampsonJacobian jacobian(static_cast<Eigen::Index>(pts.size()), 5);
  SampsonDistancesAndGradients(e, pts, distance.data(), jacobian.data());
  return jacobian;
}

double RmsResidual(const Ellipse& e, const std::vector<Eigen::Vector2d>& pts) {
  return std::sqrt(SampsonDistances(e, pts).squaredNorm() / static_cast<double>(pts.size()));
}

// Gauss-Newton covariance of the geometric residuals at `e`, for the free
// parameters in `free` (the rest held); b tied to a / ratio when ratio > 0.
// The point sigma is the residual RMS corrected for the degrees of freedom.
std::optional<Matrix5d> GeometricCovariance(const Ellipse& e, const std::vector<Eigen::Vector2d>& pts,
                                            const std::vector<int>& free, double ratio, double rms_residual) {
  const int p = static_cast<int>(free.size());
  const int n = static_cast<int>(pts.size());
  if (n <= p) return std::nullopt;
  const double sigma = rms_residual * std::sqrt(static_cast<double>(n) / static_cast<double>(n - p));
  // With a tied axis ratio, b = a / ratio moves with a.
  const SampsonJacobian all = SampsonGradients(e, pts);
  Eigen::MatrixXd jacobian(static_cast<Eigen::Index>(pts.size()), p);
  for (int k = 0; k < p; ++k) {
    const int idx = free[static_cast<size_t>(k)];
    jacobian.col(k) = all.col(idx);
    if (ratio > 0 && idx == 2) jacobian.col(k) += all.col(3) / ratio;
  }
  // Columns copied out: the products then sum in the same order for any point count.
  std::vector<Eigen::VectorXd> columns;
  for (int k = 0; k < p; ++k) columns.emplace_back(jacobian.col(k));
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(p, p);
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b) jtj(a, b) = columns[static_cast<size_t>(a)].dot(columns[static_cast<size_t>(b)]);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::MatrixXd inv = lu.inverse() * sigma * sigma;
  Matrix5d out = Matrix5d::Zero();
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < p; ++b) out(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]) = inv(a, b);
  if (ratio > 0) {  // b = a / k
    out.row(3) = out.row(2) / ratio;
    out.col(3) = out.col(2) / ratio;
    out(3, 3) = out(2, 2) / (ratio * ratio);
  }
  return out;
}

// `with_covariance` false: a start for the geometric fit, which needs only the ellipse.
EllipseFit Finish(EllipseFit fit, const Conic& conic, const std::vector<Eigen::Vector2d>& pts,
                  bool with_covariance = true) {
  const auto e = EllipseFromConic(conic);
  if (!e) {
    fit.ok = false;
    fit.message = "the fitted conic is not an ellipse (hyperbola, parabola or empty)";
    return fit;
  }
  fit.ok = true;
  fit.ellipse = *e;
  if (!with_covariance) return fit;
  fit.rms_residual = RmsResidual(*e, pts);
  fit.covariance = GeometricCovariance(*e, pts, {0, 1, 2, 3, 4}, 0.0, fit.rms_residual);
  return fit;
}

EllipseFit FitPaperConic(const std::vector<Eigen::Vector2d>& pts, const Normalisation& n) {
  // (19) with the X^2 coefficient fixed to 1: rows [xy, y^2, x, y, 1] . (g c d e f) = -x^2.
  const int rows = static_cast<int>(n.points.size());
  Eigen::MatrixXd a(rows, 5);
  Eigen::VectorXd rhs(rows);
  for (int i = 0; i < rows; ++i) {
    const Eigen::Vector2d& q = n.points[static_cast<size_t>(i)];
    a.row(i) << q.x() * q.y(), q.y() * q.y(), q.x(), q.y(), 1.0;
    rhs[i] = -q.x() * q.x();
  }
  const Eigen::VectorXd sol = a.colPivHouseholderQr().solve(rhs);
  Eigen::Matrix<double, 6, 1> c;
  c << 1.0, sol[0], sol[1], sol[2], sol[3], sol[4];
  EllipseFit fit;
  fit.method = FitMethod::kPaperConic;
  return Finish(fit, DenormaliseConic(c, n), pts);
}

// (c, g) of (19) for axis ratio k and tilt phi, exactly.
std::pair<double, double> KnownRatioCoefficients(double k, double phi) {
  const double cs = std::cos(phi), sn = std::sin(phi), k2 = k * k;
  const double den = cs * cs + k2 * sn * sn;
  return {(sn * sn + k2 * cs * cs) / den, (1.0 - k2) * std::sin(2 * phi) / den};
}

// The residual's a d is evaluated apart: Eigen makes that temporary anyway,
// and inside the sum GCC 12 took the temporary's free for a use after free
// (-Wuse-after-free, an error in scripts/build) in one unity batch.
EllipseFit FitKnownRatio(const std::vector<Eigen::Vector2d>& pts, const Normalisation& n, const EllipseFitOptions& o) {
  EllipseFit fit;
  fit.method = FitMethod::kKnownRatio;
  const double k = o.known_axis_ratio;
  const int rows = static_cast<int>(n.points.size());
  Eigen::MatrixXd a(rows, 3);
  for (int i = 0; i < rows; ++i)
    a.row(i) << n.points[static_cast<size_t>(i)].x(), n.points[static_cast<size_t>(i)].y(), 1.0;
  const Eigen::Matrix3d ata = a.transpose() * a;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  Eigen::VectorXd xx(rows), xy(rows), yy(rows);
  for (int i = 0; i < rows; ++i) {
    const Eigen::Vector2d& q = n.points[static_cast<size_t>(i)];
    xx[i] = q.x() * q.x();
    xy[i] = q.x() * q.y();
    yy[i] = q.y() * q.y();
  }
  const Eigen::Vector3d at_xx = a.transpose() * xx, at_xy = a.transpose() * xy, at_yy = a.transpose() * yy;
  auto solve = [&](double phi, Eigen::Vector3d* def) {
    const auto [c, g] = KnownRatioCoefficients(k, phi);
    const Eigen::Vector3d d = ldlt.solve(-(at_xx + g * at_xy + c * at_yy));
    if (def) *def = d;
    const Eigen::VectorXd ad = a * d;                  // apart (above)
    return (xx + g * xy + c * yy + ad).squaredNorm();  // f(phi), the paper's residual sum
  };
  // Coverage decides whether the tilt can be estimated at all.
  fit.coverage_rad = PositionAngleCoverage(pts, o.coverage_centre);
  double phi = 0.0;
  if (o.fix_tilt_to_zero || fit.coverage_rad < o.min_coverage_for_tilt_rad || k <= 1.0 + 1e-12) {
    fit.tilt_fixed = true;
  } else {
    // f(phi) has period pi: a coarse scan, then golden-section refinement.
    const int steps = 180;
    int best = 0;
    double best_value = solve(-kPi / 2, nullptr);
    for (int i = 1; i < steps; ++i) {
      const double v = solve(-kPi / 2 + kPi * i / steps, nullptr);
      if (v < best_value) best_value = v, best = i;
    }
    double lo = -kPi / 2 + kPi * (best - 1) / steps, hi = -kPi / 2 + kPi * (best + 1) / steps;
    const double r = (std::sqrt(5.0) - 1) / 2;
    double m1 = hi - r * (hi - lo), m2 = lo + r * (hi - lo), f1 = solve(m1, nullptr), f2 = solve(m2, nullptr);
    for (int it = 0; it < 80; ++it) {
      if (f1 < f2) {
        hi = m2, m2 = m1, f2 = f1, m1 = hi - r * (hi - lo), f1 = solve(m1, nullptr);
      } else {
        lo = m1, m1 = m2, f1 = f2, m2 = lo + r * (hi - lo), f2 = solve(m2, nullptr);
      }
    }
    phi = 0.5 * (lo + hi);
    if (phi <= -kPi / 2) phi += kPi;
  }
  Eigen::Vector3d d;
  solve(phi, &d);
  const auto [c, g] = KnownRatioCoefficients(k, phi);
  Eigen::Matrix<double, 6, 1> coeffs;
  coeffs << 1.0, g, c, d[0], d[1], d[2];
  return [&] {
    EllipseFit f = fit;
    const auto e = EllipseFromConic(DenormaliseConic(coeffs, n));
    if (!e) {
      f.ok = false;
      f.message = "the known-ratio conic is not an ellipse";
      return f;
    }
    f.ok = true;
    f.ellipse = *e;
    if (f.tilt_fixed) f.ellipse.tilt_rad = 0.0;
    f.rms_residual = RmsResidual(f.ellipse, pts);
    const std::vector<int> free = f.tilt_fixed ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 1, 2, 4};
    f.covariance = GeometricCovariance(f.ellipse, pts, free, k, f.rms_residual);
    if (f.tilt_fixed) {
      std::ostringstream msg;
      msg << "tilt fixed to 0: the points cover " << DegFromRad(f.coverage_rad) << " deg of position angle (< "
          << DegFromRad(o.min_coverage_for_tilt_rad) << " deg needed)";
      f.message = msg.str();
    }
    return f;
  }();
}

// The eigenvalues of C1^-1 M, Halir and Flusser's reduced scatter matrix
// (M positive semi-definite, C1 symmetric: all three are real), from the
// characteristic cubic by the trigonometric method. A pair that rounding
// would make complex is taken as the double root it is near. (Eigen's
// general EigenSolver did this and more, and took a third of this file's
// compile time, 30 s of GCC's.)
std::array<double, 3> ReducedEigenvalues(const Eigen::Matrix3d& m) {
  const double trace = m.trace();
  const double minors = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) + m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0) +
                        m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  // lambda = t + s turns lambda^3 - trace lambda^2 + minors lambda - det into t^3 + p t + q.
  const double s = trace / 3.0, p = minors - 3.0 * s * s, q = -2.0 * s * s * s + minors * s - m.determinant();
  if (!(p < 0.0)) {  // one real root (p > 0 only by rounding) or a triple one
    const double root = std::cbrt(-0.5 * q + std::sqrt(std::max(0.0, 0.25 * q * q + p * p * p / 27.0))) +
                        std::cbrt(-0.5 * q - std::sqrt(std::max(0.0, 0.25 * q * q + p * p * p / 27.0)));
    return {root + s, root + s, root + s};
  }
  const double r = 2.0 * std::sqrt(-p / 3.0);
  const double angle = std::acos(std::clamp(3.0 * q / (p * r), -1.0, 1.0)) / 3.0;
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) out[static_cast<size_t>(k)] = s + r * std::cos(angle - 2.0 * kPi * k / 3.0);
  return out;
}

// The eigenvector of `m` for eigenvalue `lambda`: orthogonal to every row of
// m - lambda I, the largest of their three cross products.
Eigen::Vector3d EigenvectorFor(const Eigen::Matrix3d& m, double lambda) {
  const Eigen::Matrix3d a = m - lambda * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d r0 = a.row(0), r1 = a.row(1), r2 = a.row(2);
  const Eigen::Vector3d c[3] = {r0.cross(r1), r0.cross(r2), r1.cross(r2)};
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (c[k].squaredNorm() > c[best].squaredNorm()) best = k;
  return c[best];
}

EllipseFit FitHalirFlusser(const std::vector<Eigen::Vector2d>& pts, const Normalisation& n, bool with_covariance) {
  EllipseFit fit;
  fit.method = FitMethod::kHalirFlusser;
  Eigen::Matrix3d s1 = Eigen::Matrix3d::Zero(), s2 = Eigen::Matrix3d::Zero(), s3 = Eigen::Matrix3d::Zero();
  for (const auto& q : n.points) {
    const Eigen::Vector3d d1(q.x() * q.x(), q.x() * q.y(), q.y() * q.y()), d2(q.x(), q.y(), 1.0);
    s1 += d1 * d1.transpose();
    s2 += d1 * d2.transpose();
    s3 += d2 * d2.transpose();
  }
  const Eigen::Matrix3d t = -s3.inverse() * s2.transpose();
  const Eigen::Matrix3d m = s1 + s2 * t;
  Eigen::Matrix3d reduced;  // C1^-1 M with C1 = [[0 0 2], [0 -1 0], [2 0 0]]
  reduced.row(0) = m.row(2) / 2.0;
  reduced.row(1) = -m.row(1);
  reduced.row(2) = m.row(0) / 2.0;
  // The ellipse's eigenvector is the one with 4 a c - b^2 > 0; should rounding
  // give more than one, the one of the smallest algebraic residual (|lambda|).
  std::optional<Eigen::Vector3d> chosen;
  double chosen_lambda = 0.0;
  for (double lambda : ReducedEigenvalues(reduced)) {
    if (!std::isfinite(lambda)) continue;
    const Eigen::Vector3d v = EigenvectorFor(reduced, lambda);
    if (4 * v[0] * v[2] - v[1] * v[1] > 0 && (!chosen || std::abs(lambda) < std::abs(chosen_lambda)))
      chosen = v, chosen_lambda = lambda;
  }
  if (!chosen) {
    fit.message = "Halir-Flusser: no elliptic eigenvector (degenerate points)";
    return fit;
  }
  const Eigen::Vector3d a1 = *chosen;
  const Eigen::Vector3d a2 = t * a1;
  Eigen::Matrix<double, 6, 1> c;
  c << a1, a2;
  return Finish(fit, DenormaliseConic(c, n), pts, with_covariance);
}

// Every point's Sampson distance in one Ceres block, its Jacobian exact
// (SampsonDistancesAndGradients): x = (centre x, centre y, a, b, tilt) with
// N = 5; with N = 3, x = (centre x, centre y, a), b = a / ratio and tilt 0.
// (Jets point by point took 12 M instructions of the fit's 32 M on the
// SEVIRI-like sample.)
template <int N>
class SampsonCost final : public ceres::SizedCostFunction<ceres::DYNAMIC, N> {
  static_assert(N == 3 || N == 5, "the full ellipse or its known-ratio circle");

 public:
  SampsonCost(const std::vector<Eigen::Vector2d>& points, double ratio) : points_(points), ratio_(ratio) {
    this->set_num_residuals(static_cast<int>(points_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* x = parameters[0];
    const Ellipse e =
        N == 5 ? Ellipse{{x[0], x[1]}, x[2], x[3], x[4]} : Ellipse{{x[0], x[1]}, x[2], x[2] / ratio_, 0.0};
    if (!(e.semi_major != 0.0 && e.semi_minor != 0.0 && std::isfinite(e.semi_major) && std::isfinite(e.semi_minor)))
      return false;
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      SampsonDistances(e, points_, residuals);
      return true;
    }
    if constexpr (N == 5) {
      SampsonDistancesAndGradients(e, points_, residuals, jacobians[0]);
    } else {
      gradient_.resize(5 * points_.size());
      SampsonDistancesAndGradients(e, points_, residuals, gradient_.data());
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const double* g = gradient_.data() + 5 * i;
        double* row = jacobians[0] + 3 * i;
        row[0] = g[0], row[1] = g[1], row[2] = g[2] + g[3] / ratio_;
      }
    }
    return true;
  }

 private:
  const std::vector<Eigen::Vector2d>& points_;
  double ratio_;
  mutable std::vector<double> gradient_;  // scratch: Ceres evaluates the one block on one thread
};

// Small dense problems (3 or 5 parameters): QR, tight tolerances, one thread.
bool SolveGeometric(ceres::Problem& problem, std::string* message) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-16;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (summary.IsSolutionUsable()) return true;
  *message = "geometric fit did not converge: " + summary.BriefReport();
  return false;
}

// With too little of the limb, only the centre and the scale are asked of the
// points: b = a / k and tilt 0 (the paper's advice for a mostly unlit disk).
EllipseFit FitGeometricKnownRatio(const std::vector<Eigen::Vector2d>& pts, const Normalisation& n,
                                  const EllipseFitOptions& o, double coverage) {
  EllipseFit fit;
  fit.method = FitMethod::kGeometric;
  fit.tilt_fixed = true;
  fit.coverage_rad = coverage;
  EllipseFitOptions ko = o;
  ko.fix_tilt_to_zero = true;
  const EllipseFit start = FitKnownRatio(pts, n, ko);
  if (!start.ok) {
    fit.message = "geometric fit: no starting ellipse (" + start.message + ")";
    return fit;
  }
  double x[3] = {(start.ellipse.centre.x() - n.mean.x()) * n.scale, (start.ellipse.centre.y() - n.mean.y()) * n.scale,
                 start.ellipse.semi_major * n.scale};
  ceres::Problem problem;
  problem.AddResidualBlock(new CompressedCost<3>(std::make_unique<SampsonCost<3>>(n.points, o.known_axis_ratio)),
                           nullptr, x);
  if (!SolveGeometric(problem, &fit.message)) return fit;
  const double a = std::abs(x[2]) / n.scale;
  fit.ok = true;
  fit.ellipse = {{x[0] / n.scale + n.mean.x(), x[1] / n.scale + n.mean.y()}, a, a / o.known_axis_ratio, 0.0};
  fit.rms_residual = RmsResidual(fit.ellipse, pts);
  fit.covariance = GeometricCovariance(fit.ellipse, pts, {0, 1, 2}, o.known_axis_ratio, fit.rms_residual);
  std::ostringstream msg;
  msg << "axis ratio fixed to the reference's and tilt to 0: the points cover " << DegFromRad(coverage)
      << " deg of position angle (< " << DegFromRad(o.min_coverage_for_tilt_rad) << " deg needed)";
  fit.message = msg.str();
  return fit;
}

EllipseFit FitGeometric(const std::vector<Eigen::Vector2d>& pts, const Normalisation& n, const EllipseFitOptions& o) {
  const double coverage = PositionAngleCoverage(pts, o.coverage_centre);
  if (o.fix_tilt_to_zero || coverage < o.min_coverage_for_tilt_rad) return FitGeometricKnownRatio(pts, n, o, coverage);
  const EllipseFit start = FitHalirFlusser(pts, n, false);
  EllipseFit fit;
  fit.method = FitMethod::kGeometric;
  fit.coverage_rad = coverage;  // FitEllipse would take it again when left 0 (atan2 and a sort of every point)
  if (!start.ok) {
    fit.message = "geometric fit: no starting ellipse (" + start.message + ")";
    return fit;
  }
  // Solve in the normalised frame for conditioning.
  const Ellipse& e0 = start.ellipse;
  double x[5] = {(e0.centre.x() - n.mean.x()) * n.scale, (e0.centre.y() - n.mean.y()) * n.scale,
                 e0.semi_major * n.scale, e0.semi_minor * n.scale, e0.tilt_rad};
  ceres::Problem problem;
  problem.AddResidualBlock(new CompressedCost<5>(std::make_unique<SampsonCost<5>>(n.points, 0.0)), nullptr, x);
  if (!SolveGeometric(problem, &fit.message)) return fit;
  Ellipse e{{x[0] / n.scale + n.mean.x(), x[1] / n.scale + n.mean.y()},
            std::abs(x[2]) / n.scale,
            std::abs(x[3]) / n.scale,
            x[4]};
  if (e.semi_minor > e.semi_major) {
    std::swap(e.semi_major, e.semi_minor);
    e.tilt_rad += kPi / 2;
  }
  e.tilt_rad = std::remainder(e.tilt_rad, kPi);
  if (e.tilt_rad <= -kPi / 2) e.tilt_rad += kPi;
  fit.ok = true;
  fit.ellipse = e;
  fit.rms_residual = RmsResidual(e, pts);
  fit.covariance = GeometricCovariance(e, pts, {0, 1, 2, 3, 4}, 0.0, fit.rms_residual);
  return fit;
}

constexpr EnumName<FitMethod> kFitMethodNames[] = {{"paper", FitMethod::kPaperConic},
                                                   {"known-ratio", FitMethod::kKnownRatio},
                                                   {"halir-flusser", FitMethod::kHalirFlusser},
                                                   {"geometric", FitMethod::kGeometric}};

}  // namespace

std::string ToString(FitMethod m) { return NameOf(kFitMethodNames, m); }
std::optional<FitMethod> FitMethodFromString(const std::string& name) { return ValueOf(kFitMethodNames, name); }
std::vector<std::pair<std::string, FitMethod>> FitMethodNames() { return NamesOf(kFitMethodNames); }

std::vector<FitMethod> AllFitMethods() {
  std::vector<FitMethod> out;
  for (const auto& entry : kFitMethodNames) out.push_back(entry.value);
  return out;
}

void EllipseFitOptions::Check() const {
  if (!(known_axis_ratio >= 1.0) || !std::isfinite(known_axis_ratio))
    throw InputError("ellipse fit option 'known_axis_ratio': expected a finite number >= 1, got " +
                     std::to_string(known_axis_ratio));
  if (!(min_coverage_for_tilt_rad >= 0.0 && min_coverage_for_tilt_rad <= 2 * kPi))
    throw InputError("ellipse fit option 'min_coverage_for_tilt_rad': expected [0, 2 pi], got " +
                     std::to_string(min_coverage_for_tilt_rad));
  if (!coverage_centre.allFinite()) throw InputError("ellipse fit option 'coverage_centre': expected finite numbers");
}

std::pair<double, double> PaperSemiAxesPlusMinus(double g, double c, double d, double e, double f) {
  const double num = 2.0 * (c * d * d + f * g * g + e * e - e * d * g - 4.0 * c * f);
  const double root = std::sqrt((1 - c) * (1 - c) + g * g);
  const double den_plus = (4 * c - g * g) * (1 + c + root), den_minus = (4 * c - g * g) * (1 + c - root);
  return {std::sqrt(num / den_plus), std::sqrt(num / den_minus)};
}

double PositionAngleCoverage(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre) {
  if (points.size() < 2) return 0.0;
  std::vector<double> angles;
  angles.reserve(points.size());
  for (const auto& p : points) angles.push_back(std::atan2(p.y() - centre.y(), p.x() - centre.x()));
  SortValues(angles);
  double gap = angles.front() + 2 * kPi - angles.back();
  for (size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  return 2 * kPi - gap;
}

EllipseFit FitEllipse(const std::vector<Eigen::Vector2d>& points, FitMethod method, const EllipseFitOptions& options) {
  options.Check();
  EllipseFit fit;
  fit.method = method;
  if (points.size() < 6) {
    fit.message = "need at least 6 points, got " + std::to_string(points.size());
    return fit;
  }
  const auto n = NormalisePoints(points, 1.0);
  if (!n) {
    fit.message = "points are not finite or all equal";
    return fit;
  }
  EllipseFit out;
  switch (method) {
    case FitMethod::kPaperConic:
      out = FitPaperConic(points, *n);
      break;
    case FitMethod::kKnownRatio:
      out = FitKnownRatio(points, *n, options);
      break;
    case FitMethod::kHalirFlusser:
      out = FitHalirFlusser(points, *n, true);
      break;
    case FitMethod::kGeometric:
      out = FitGeometric(points, *n, options);
      break;
  }
  if (out.coverage_rad == 0.0) out.coverage_rad = PositionAngleCoverage(points, options.coverage_centre);
  return out;
}

Eigen::Matrix<double, 5, 5> EllipseCramerRaoBound(const Ellipse& e, const std::vector<Eigen::Vector2d>& points,
                                                  double sigma) {
  const SampsonJacobian jacobian = SampsonGradients(e, points);
  Matrix5d fisher = Matrix5d::Zero();
  for (Eigen::Index i = 0; i < jacobian.rows(); ++i) {
    const Vector5d grad = jacobian.row(i).transpose();
    fisher += grad * grad.transpose();
  }
  return fisher.inverse() * sigma * sigma;
}

}  // namespace limbus
