// limbus/ellipse_fit.h -- ellipse estimates from edge points (SPEC 1.7).
//
// Methods, all on points of the auxiliary plane (metres):
//  - kPaperConic: the paper's (19), X^2 + gXY + cY^2 + dX + eY + f = 0 by
//    linear least squares (the baseline);
//  - kKnownRatio: the paper's (25)-(27) with the axis ratio k = a/b fixed from
//    (7), (8) and a 1-D search over the tilt. (26)-(27) as printed use tan(phi)
//    where (21) needs tan(2 phi); limbus uses the exact closed form
//    c = (sin^2 + k^2 cos^2)/(cos^2 + k^2 sin^2), g = (1 - k^2) sin 2phi /
//    (cos^2 + k^2 sin^2), which satisfies (25) and g = (1 - c) tan 2phi
//    (tests/disk/ellipse_fit_test.cc). The tilt is fixed to 0 when the points cover
//    less than `min_coverage_for_tilt_rad` of position angle around the centre;
//  - kHalirFlusser: the numerically stable direct least-squares ellipse fit
//    (Halir & Flusser 1998, after Fitzgibbon et al.), always an ellipse;
//  - kGeometric: minimises the Sampson (first-order orthogonal) distance with
//    Ceres, started from Halir-Flusser; Gauss-Newton covariance. With less
//    than `min_coverage_for_tilt_rad` of position angle it fits the centre and
//    scale only (axis ratio k, tilt 0), as kKnownRatio does.
// Each result carries the ellipse, the RMS point residual (orthogonal distance,
// metres), a 5x5 covariance of (xc, yc, a, b, tilt) when it can be had, and a
// status message instead of throwing when a fit fails.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/geometry/conic.h"

namespace limbus {

enum class FitMethod { kPaperConic, kKnownRatio, kHalirFlusser, kGeometric };
std::string ToString(FitMethod method);
std::optional<FitMethod> FitMethodFromString(
    const std::string& name);  // "paper", "known-ratio", "halir-flusser", "geometric"
std::vector<FitMethod> AllFitMethods();
std::vector<std::pair<std::string, FitMethod>> FitMethodNames();  // for command-line choices

struct EllipseFitOptions {
  double known_axis_ratio = 1.0;           // k = a/b for kKnownRatio, >= 1
  double min_coverage_for_tilt_rad = kPi;  // below this, kKnownRatio fixes the tilt to 0
  bool fix_tilt_to_zero = false;           // force it
  // Where position angles are measured from for the coverage test: the
  // reference ellipse's centre (the auxiliary plane's origin) by default.
  Eigen::Vector2d coverage_centre = Eigen::Vector2d::Zero();
  // InputError unless known_axis_ratio >= 1, min_coverage_for_tilt_rad in [0, 2 pi] and the centre finite.
  void Check() const;
};

struct EllipseFit {
  bool ok = false;
  std::string message;  // why not, when !ok; notes otherwise
  FitMethod method = FitMethod::kPaperConic;
  Ellipse ellipse;
  double rms_residual = 0.0;                              // orthogonal distance, input units
  bool tilt_fixed = false;                                // kKnownRatio: tilt held at 0
  double coverage_rad = 0.0;                              // position-angle coverage of the points around the centre
  std::optional<Eigen::Matrix<double, 5, 5>> covariance;  // (xc, yc, a, b, tilt)
};

EllipseFit FitEllipse(const std::vector<Eigen::Vector2d>& points, FitMethod method,
                      const EllipseFitOptions& options = {});

// The paper's (21) as printed, for the record: both values of the +- pair,
// given (19)'s coefficients. The "+" root is the MINOR semi-axis.
std::pair<double, double> PaperSemiAxesPlusMinus(double g, double c, double d, double e, double f);

// Largest position-angle span covered by points around `centre` (2 pi minus the largest gap).
double PositionAngleCoverage(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre);

// Kanatani-Cramer-Rao lower bound: covariance of (xc, yc, a, b, tilt) for
// points at these positions on ellipse `e` with isotropic Gaussian noise of
// `sigma` (input units) along the normal.
Eigen::Matrix<double, 5, 5> EllipseCramerRaoBound(const Ellipse& e, const std::vector<Eigen::Vector2d>& points,
                                                  double sigma);

}  // namespace limbus
