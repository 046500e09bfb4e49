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
