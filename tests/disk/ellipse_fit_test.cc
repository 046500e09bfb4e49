// Every fit recovers a known ellipse exactly without noise; the known-ratio
// fit and its tilt fallback; the paper's printed formulas checked.
#include "limbus/disk/ellipse_fit.h"

#include <random>

#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/geometry/conic.h"

namespace limbus {
namespace {

// An Earth-disk-like ellipse in the auxiliary plane (metres).
const Ellipse kTruth{{-14644.3, 7321.0}, 6452858.4, 6431222.9, RadFromArcsec(-400.0)};

std::vector<Eigen::Vector2d> Arc(const Ellipse& e, double from, double to, int n, double sigma = 0.0,
                                 unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double t = from + (to - from) * i / n;
    const Eigen::Vector2d p = e.PointAt(t);
    const Eigen::Vector2d normal = (p - e.centre).normalized();
    out.push_back(p + sigma * noise(rng) * normal);
  }
  return out;
}

TEST(EllipseFit, EveryMethodRecoversAKnownEllipseWithoutNoise) {
  const auto pts = Arc(kTruth, 0.0, 2 * kPi, 2000);
  EllipseFitOptions o;
  o.known_axis_ratio = kTruth.semi_major / kTruth.semi_minor;
  for (FitMethod m : AllFitMethods()) {
    const EllipseFit f = FitEllipse(pts, m, o);
    ASSERT_TRUE(f.ok) << ToString(m) << ": " << f.message;
    EXPECT_NEAR(f.ellipse.centre.x(), kTruth.centre.x(), 1e-3) << ToString(m);
    EXPECT_NEAR(f.ellipse.centre.y(), kTruth.centre.y(), 1e-3) << ToString(m);
    EXPECT_NEAR(f.ellipse.semi_major, kTruth.semi_major, 1e-3) << ToString(m);
    EXPECT_NEAR(f.ellipse.semi_minor, kTruth.semi_minor, 1e-3) << ToString(m);
    EXPECT_NEAR(ArcsecFromRad(f.ellipse.tilt_rad), ArcsecFromRad(kTruth.tilt_rad), 1e-3) << ToString(m);
    EXPECT_LT(f.rms_residual, 1e-3) << ToString(m);
  }
}

// Halir-Flusser's eigenvector comes from the reduced matrix's characteristic
// cubic: on an exact ellipse its smallest eigenvalue is 0 beside two of the
// scatter's size, and on a short arc the three come close. Exact points on
// arcs down to 20 deg, any tilt and an almost circular ellipse still give the
// ellipse back (an error of the cubic's roots would show as a conic off the
// points).
TEST(EllipseFit, HalirFlusserIsExactOnShortArcsAndAnyTilt) {
  for (double tilt_deg : {-60.0, 0.0, 0.01, 35.0, 89.0}) {
    for (double arc_deg : {360.0, 90.0, 20.0}) {
      for (double ratio : {1.0034, 1.5}) {
        const Ellipse truth{kTruth.centre, kTruth.semi_major, kTruth.semi_major / ratio, RadFromDeg(tilt_deg)};
        const auto pts = Arc(truth, 0.3, 0.3 + RadFromDeg(arc_deg), 400);
        const EllipseFit f = FitEllipse(pts, FitMethod::kHalirFlusser);
        const std::string where = "tilt " + std::to_string(tilt_deg) + " deg, arc " + std::to_string(arc_deg) +
                                  " deg, ratio " + std::to_string(ratio);
        ASSERT_TRUE(f.ok) << where << ": " << f.message;
        // The points lie on the fitted ellipse: within 10 um on 6400 km (1.6e-12).
        // Measured: at most 1.2 um (the 20 deg arcs), at most 37 nm on the longer ones;
        // the rounding of a double at 6400 km is 0.6 nm.
        EXPECT_LT(f.rms_residual, 1e-5) << where;
      }
    }
  }
}

TEST(EllipseFit, NoisyFitsAreUnbiasedAndNearTheCramerRaoBound) {
  // 3.5 km of noise along the normal (a SEVIRI pixel at the limb), 3000 points.
  const double sigma = 3500.0;
  const auto clean = Arc(kTruth, 0.0, 2 * kPi, 3000);
  const Eigen::Matrix<double, 5, 5> crb = EllipseCramerRaoBound(kTruth, clean, sigma);
  const double crb_centre = std::sqrt(crb(0, 0));
  double sum_sq = 0.0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const EllipseFit f = FitEllipse(Arc(kTruth, 0.0, 2 * kPi, 3000, sigma, 100 + t), FitMethod::kGeometric);
    ASSERT_TRUE(f.ok);
    sum_sq += std::pow(f.ellipse.centre.x() - kTruth.centre.x(), 2);
    if (t == 0) {
      ASSERT_TRUE(f.covariance.has_value());
      EXPECT_NEAR(std::sqrt((*f.covariance)(0, 0)) / crb_centre, 1.0, 0.1);  // its own covariance agrees
    }
  }
  const double rms = std::sqrt(sum_sq / trials);
  // 40 trials: the RMS itself scatters by about 1/sqrt(80) = 11 %.
  EXPECT_LT(rms / crb_centre, 1.4);
  EXPECT_GT(rms / crb_centre, 0.6);
}

// The geometric fit hands Ceres its problem compressed (compressed_cost.h:
// 4 or 6 residuals for 3000): its ellipse must still be the minimum of the
// full sum of squared Sampson distances, where their gradient J^T r vanishes
// in every free direction: all five on a whole limb; on a short arc (the
// known-ratio fit, tilt 0) the centre and a with b = a / ratio.
TEST(EllipseFit, GeometricFitIsTheFullProblemsMinimum) {
  EllipseFitOptions o;
  o.known_axis_ratio = kTruth.semi_major / kTruth.semi_minor;
  for (const double to : {2 * kPi, 1.2}) {
    const auto pts = Arc(kTruth, -0.3, to, 3000, 3500.0, 11);
    const EllipseFit f = FitEllipse(pts, FitMethod::kGeometric, o);
    ASSERT_TRUE(f.ok) << f.message;
    ASSERT_EQ(f.tilt_fixed, to < 2.0);
    std::vector<double> r(pts.size()), j(5 * pts.size());
    SampsonDistancesAndGradients(f.ellipse, pts, r.data(), j.data());
    Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor> jac =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>>(j.data(),
                                                                                    static_cast<long>(pts.size()), 5);
    const Eigen::Map<const Eigen::VectorXd> res(r.data(), static_cast<long>(pts.size()));
    int free = 5;
    if (f.tilt_fixed) {  // the free directions: centre x, centre y, a (b following)
      jac.col(2) += jac.col(3) / o.known_axis_ratio;
      free = 3;
    }
    // Each free direction's gradient against its scale |J_k| |r|: 0 at the
    // minimum to the solver's tolerances (1e-14 in cost), far below 1e-6.
    const Eigen::Matrix<double, 5, 1> gradient = jac.transpose() * res;
    for (int k = 0; k < free; ++k)
      EXPECT_LT(std::abs(gradient[k]) / (jac.col(k).norm() * res.norm()), 1e-6) << "parameter " << k << ", to " << to;
  }
}

TEST(EllipseFit, KnownRatioFixesTheTiltWhenCoverageIsShort) {
  EllipseFitOptions o;
  o.known_axis_ratio = kTruth.semi_major / kTruth.semi_minor;
  const auto short_arc = Arc(kTruth, 0.2, 0.2 + RadFromDeg(120), 800);
  const EllipseFit f = FitEllipse(short_arc, FitMethod::kKnownRatio, o);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_TRUE(f.tilt_fixed);
  EXPECT_EQ(f.ellipse.tilt_rad, 0.0);
  EXPECT_NE(f.message.find("tilt fixed to 0"), std::string::npos);
  EXPECT_NEAR(f.coverage_rad, RadFromDeg(120), RadFromDeg(1));
  EXPECT_NEAR(f.ellipse.semi_major / f.ellipse.semi_minor, o.known_axis_ratio, 1e-12);
  const EllipseFit full = FitEllipse(Arc(kTruth, 0.0, 2 * kPi, 800), FitMethod::kKnownRatio, o);
  EXPECT_FALSE(full.tilt_fixed);
}

TEST(EllipseFit, PaperFormulas21And26To27AsPrinted) {
  const Conic conic = kTruth.ToConic();
  const auto& k = conic.coefficients;
  const double g = k[1] / k[0], c = k[2] / k[0], d = k[3] / k[0], e = k[4] / k[0], f = k[5] / k[0];
  // (20): centre.
  EXPECT_NEAR((e * g - 2 * c * d) / (4 * c - g * g), kTruth.centre.x(), 1e-3);
  EXPECT_NEAR((d * g - 2 * e) / (4 * c - g * g), kTruth.centre.y(), 1e-3);
  // (21): the "+" root is the minor semi-axis, the "-" root the major.
  const auto [plus, minus] = PaperSemiAxesPlusMinus(g, c, d, e, f);
  EXPECT_NEAR(plus, kTruth.semi_minor, 1e-3);
  EXPECT_NEAR(minus, kTruth.semi_major, 1e-3);
  // (21): phi = 0.5 atan(g / (1 - c)) -- right up to the branch of atan.
  EXPECT_NEAR(std::remainder(0.5 * std::atan(g / (1 - c)) - kTruth.tilt_rad, kPi / 2), 0.0, 1e-12);
  // (25) holds; (27) holds with tan(2 phi), not with tan(phi) as printed.
  const double ratio = kTruth.semi_major / kTruth.semi_minor;
  const double lambda = std::pow((ratio * ratio - 1) / (ratio * ratio + 1), 2);
  EXPECT_NEAR((1 - c) * (1 - c) + g * g, (1 + c) * (1 + c) * lambda, 1e-15);
  EXPECT_NEAR(g, (1 - c) * std::tan(2 * kTruth.tilt_rad), 1e-15);
  EXPECT_GT(std::abs(g - (1 - c) * std::tan(kTruth.tilt_rad)), 0.4 * std::abs(g));
}

TEST(EllipseFit, DegenerateCasesReportInsteadOfThrowing) {
  EXPECT_FALSE(FitEllipse({{0, 0}, {1, 0}}, FitMethod::kGeometric).ok);
  // Points on a hyperbola: the paper's conic fit says it is not an ellipse.
  std::vector<Eigen::Vector2d> hyperbola;
  for (double t = -2; t <= 2; t += 0.1) hyperbola.push_back({std::cosh(t), std::sinh(t)});
  const EllipseFit f = FitEllipse(hyperbola, FitMethod::kPaperConic);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.message.find("not an ellipse"), std::string::npos);
  // Halir-Flusser always returns an ellipse, even here.
  EXPECT_TRUE(FitEllipse(hyperbola, FitMethod::kHalirFlusser).ok);
}

TEST(EllipseFit, OptionsCheckThemselves) {
  EllipseFitOptions o;
  EXPECT_NO_THROW(o.Check());
  o.known_axis_ratio = 0.9;  // a/b < 1 is not an axis ratio of a/b with a the major axis
  EXPECT_THROW(FitEllipse(Arc(kTruth, 0.0, 2 * kPi, 100), FitMethod::kKnownRatio, o), InputError);
  o.known_axis_ratio = 1.0;
  o.min_coverage_for_tilt_rad = 7.0;  // beyond 2 pi
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace limbus
