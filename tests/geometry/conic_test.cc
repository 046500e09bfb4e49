// Conic <-> ellipse conversions and the exact algebraic fit.
#include "limbus/geometry/conic.h"

#include <gtest/gtest.h>

#include "limbus/conventions.h"

namespace limbus {
namespace {

TEST(Conic, EllipseConicRoundTripKeepsTheMajorAxis) {
  for (double tilt_deg : {0.0, 10.0, 45.0, 89.0, -30.0, 90.0}) {
    const Ellipse e{{3.0, -2.0}, 5.0, 2.0, RadFromDeg(tilt_deg)};
    const auto back = EllipseFromConic(e.ToConic());
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->semi_major, 5.0, 1e-12);
    EXPECT_NEAR(back->semi_minor, 2.0, 1e-12);
    EXPECT_NEAR(std::remainder(back->tilt_rad - e.tilt_rad, kPi), 0.0, 1e-12) << tilt_deg;
    EXPECT_TRUE(back->centre.isApprox(e.centre, 1e-12));
    for (double t = 0; t < 6; t += 0.5) EXPECT_NEAR(e.ToConic().Evaluate(e.PointAt(t)), 0.0, 1e-12);
  }
}

TEST(Conic, AlgebraicFitIsExactOnAnEarthSizedEllipse) {
  const Ellipse e{{-14644.3, 7321.0}, 6452858.4, 6431222.9, RadFromArcsec(-201.8)};
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 500; ++i) pts.push_back(e.PointAt(0.3 + 1.2 * i / 500.0));  // a 70 deg arc only
  const auto fit = EllipseFromConic(*FitConicAlgebraic(pts));
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(fit->centre.x(), e.centre.x(), 1e-4);
  EXPECT_NEAR(fit->centre.y(), e.centre.y(), 1e-4);
  EXPECT_NEAR(fit->semi_major, e.semi_major, 1e-4);
  EXPECT_NEAR(fit->semi_minor, e.semi_minor, 1e-4);
  // A near-circle's tilt is ill-conditioned: 1e-4 m of round-off over a - b = 21.6 km is 5e-9 rad.
  EXPECT_NEAR(fit->tilt_rad, e.tilt_rad, 1e-8);
}

// A stretch of the lines: every point of e with y scaled lies on the result,
// to the conic's round-off (a few 1e-16 of F over |grad F|, ~1e-9 m on an
// Earth-sized ellipse: measured 2.9e-9 m; tolerance 5x); untilted, only the
// y-axis and the centre's y change (measured 9.3e-10 m, one ulp of 6.4e6 m).
TEST(Conic, ScaledAlongYMovesEveryPointsLine) {
  for (double tilt_arcsec : {0.0, -201.8, 3600.0}) {
    const Ellipse e{{-14644.3, 7321.0}, 6452858.4, 6431222.9, RadFromArcsec(tilt_arcsec)};
    for (double s : {1.0 + 1.7e-4, 1.0 - 3e-4}) {
      const auto out = ScaledAlongY(e, s);
      ASSERT_TRUE(out.has_value());
      for (double t = 0; t < 6.28; t += 0.1) {
        const Eigen::Vector2d p = e.PointAt(t);
        EXPECT_NEAR(SampsonDistance(*out, {p.x(), s * p.y()}), 0.0, 1.5e-8) << tilt_arcsec << " " << t;
      }
      if (tilt_arcsec == 0.0) {
        EXPECT_NEAR(out->semi_major, e.semi_major, 5e-9);
        EXPECT_NEAR(out->semi_minor, s * e.semi_minor, 5e-9);
        EXPECT_NEAR(out->centre.y(), s * e.centre.y(), 5e-9);
        EXPECT_NEAR(out->tilt_rad, 0.0, 1e-12);
      }
    }
  }
  EXPECT_FALSE(ScaledAlongY(Ellipse{{0, 0}, 0.0, 0.0, 0.0}, 1.0).has_value());
}

// The analytic gradients of the Sampson distance against five-point central
// differences of SampsonDistance itself, on an Earth-sized tilted ellipse with
// points inside, on and outside the limb. A distance is rounded to about
// 1.5e-9 m (a few 1e-16 of F times the radius, times the scale 2); the
// stencil's error is 1.5 times that over the step plus step^4 / 30 of the fifth
// derivative: with 100 m steps (fifth derivative ~ 1 / radius^4) about 2e-11 in
// the centre and axis gradients, with 1e-3 rad of tilt (a tilt gradient of up
// to 4e4 m/rad, a fifth derivative of up to 32 times that) about 2e-6 and 4e-8.
// Tolerances 5x those (measured: 1.2e-11 and 1.6e-6).
TEST(Conic, SampsonGradientsMatchCentralDifferences) {
  const Ellipse e{{-14644.3, 7321.0}, 6452858.4, 6431222.9, RadFromArcsec(-201.8)};
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 24; ++i) {
    const double t = 2 * kPi * i / 24.0, radial = (i % 3 - 1) * 3000.0;  // 3 km in, on, 3 km out
    pts.push_back(e.PointAt(t) + radial * (e.PointAt(t) - e.centre).normalized());
  }
  std::vector<double> d(pts.size()), grad(5 * pts.size());
  SampsonDistancesAndGradients(e, pts, d.data(), grad.data(), 2.0);
  const double step[5] = {100.0, 100.0, 100.0, 100.0, 1e-3}, tolerance[5] = {1e-10, 1e-10, 1e-10, 1e-10, 1e-5};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_DOUBLE_EQ(d[i], 2.0 * SampsonDistance(e, pts[i]));
    for (int k = 0; k < 5; ++k) {
      auto at = [&](double delta) {
        Ellipse moved = e;
        double* param[5] = {&moved.centre.x(), &moved.centre.y(), &moved.semi_major, &moved.semi_minor,
                            &moved.tilt_rad};
        *param[k] += delta;
        return 2.0 * SampsonDistance(moved, pts[i]);
      };
      const double h = step[k];
      const double numeric = (at(-2 * h) - 8 * at(-h) + 8 * at(h) - at(2 * h)) / (12 * h);
      EXPECT_NEAR(grad[5 * i + static_cast<std::size_t>(k)], numeric, tolerance[k])
          << "point " << i << " parameter " << k;
    }
  }
}

TEST(Conic, DegenerateInputsAreRefused) {
  EXPECT_FALSE(FitConicAlgebraic({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).has_value());                  // too few
  EXPECT_FALSE(FitConicAlgebraic({{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}}).has_value());  // collinear
  Conic hyperbola;
  hyperbola.coefficients << 1, 0, -1, 0, 0, -1;  // x^2 - y^2 = 1
  EXPECT_FALSE(EllipseFromConic(hyperbola).has_value());
  Conic empty;
  empty.coefficients << 1, 0, 1, 0, 0, 1;  // x^2 + y^2 = -1
  EXPECT_FALSE(EllipseFromConic(empty).has_value());
}

}  // namespace
}  // namespace limbus
