// Paper (5)-(10): tangent rays land on the reference ellipse (9), and (7), (8)
// equal a brute-force search, for WGS84, a sphere and another oblate body,
// with the satellite on and off the equatorial plane.
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/geometry/imaging_geometry.h"

namespace limbus {
namespace {

struct Case {
  const char* name;
  BodyEllipsoid body;
  Eigen::Vector3d satellite_m;
};

std::vector<Case> Cases() {
  const double d = 42164e3;
  return {
      {"wgs84_geo_0E", BodyEllipsoid::Wgs84(), {d, 0, 0}},
      {"wgs84_geo_76E", BodyEllipsoid::Wgs84(), {d * std::cos(RadFromDeg(76)), d * std::sin(RadFromDeg(76)), 0}},
      {"wgs84_inclined_z200km", BodyEllipsoid::Wgs84(), {d * std::cos(0.3), d * std::sin(0.3), 200e3}},
      {"wgs84_far_off_plane", BodyEllipsoid::Wgs84(), {20000e3, -9000e3, 15000e3}},
      {"sphere", BodyEllipsoid::Sphere(6371e3), {d, 1000e3, 0}},
      {"mars_like", BodyEllipsoid(3396190.0, 3376200.0, "mars"), {-12000e3, 15000e3, -4000e3}},
  };
}

// Points of tangency built without (5)-(10): in the scaled space u = x/(a,a,b)
// the body is the unit sphere, and the tangency set {|u| = 1, u.p = 1} is a
// circle with centre p/|p|^2 and radius sqrt(1 - 1/|p|^2).
Eigen::Vector3d TangencyPoint(const BodyEllipsoid& body, const Eigen::Vector3d& p0, double t) {
  const Eigen::Vector3d scale(body.equatorial_radius_m(), body.equatorial_radius_m(), body.polar_radius_m());
  const Eigen::Vector3d p = p0.cwiseQuotient(scale);
  const Eigen::Vector3d e1 = p.unitOrthogonal();
  const Eigen::Vector3d e2 = p.normalized().cross(e1);
  const double rho = std::sqrt(1.0 - 1.0 / p.squaredNorm());
  const Eigen::Vector3d u = p / p.squaredNorm() + rho * (std::cos(t) * e1 + std::sin(t) * e2);
  return u.cwiseProduct(scale);
}

ImagingGeometry GeometryFor(const Case& c) {
  SatelliteState s;
  s.position_in_ecef_m = c.satellite_m;
  return ImagingGeometry(c.body, s, std::make_shared<FrameCamera>(FrameCameraParameters{1000.0, {0, 0}}));
}

TEST(ReferenceEllipse, ClosedFormCheckOnTheXAxis) {
  const BodyEllipsoid wgs = BodyEllipsoid::Wgs84();
  const double x0 = 42164e3, ae = wgs.equatorial_radius_m(), be = wgs.polar_radius_m();
  const ReferenceEllipse e = ReferenceEllipse::Compute(wgs, {x0, 0, 0});
  EXPECT_NEAR(e.semi_major_m / (ae * x0 / std::sqrt(x0 * x0 - ae * ae)), 1.0, 1e-15);
  EXPECT_NEAR(e.semi_minor_m / (be * x0 / std::sqrt(x0 * x0 - ae * ae)), 1.0, 1e-15);
  EXPECT_NEAR(e.AxisRatio(), ae / be, 1e-15);
  EXPECT_NEAR((e.aux_from_ecef * e.aux_from_ecef.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
}

TEST(ReferenceEllipse, TangentRaysLandOnEllipse9) {
  for (const Case& c : Cases()) {
    const ImagingGeometry g = GeometryFor(c);
    double worst = 0.0;
    for (int i = 0; i < 3600; ++i) {
      const Eigen::Vector3d touch = TangencyPoint(c.body, c.satellite_m, 2 * kPi * i / 3600.0);
      ASSERT_NEAR(c.body.Implicit(touch), 0.0, 1e-14) << c.name;
      ASSERT_NEAR(c.body.Normal(touch).dot(touch - c.satellite_m), 0.0, 1e-12) << c.name;  // tangent
      const auto q = g.AuxFromEcefDirection(touch - c.satellite_m);
      ASSERT_TRUE(q.has_value()) << c.name;
      worst = std::max(worst, std::abs(g.reference().Implicit(*q)));
    }
    EXPECT_LT(worst, 1e-9) << c.name;
    std::printf("[ (9)      ] %-22s worst |X'^2/a^2 + Y'^2/b^2 - 1| = %.2e\n", c.name, worst);
  }
}

TEST(ReferenceEllipse, SemiAxes7And8EqualBruteForceSearch) {
  for (const Case& c : Cases()) {
    const ImagingGeometry g = GeometryFor(c);
    auto aux = [&](double t) {
      return *g.AuxFromEcefDirection(TangencyPoint(c.body, c.satellite_m, t) - c.satellite_m);
    };
    // Coarse scan, then golden-section refinement around the best sample.
    auto maximise = [&](auto f) {
      const int n = 20000;
      int best = 0;
      for (int i = 1; i < n; ++i) best = f(2 * kPi * i / n) > f(2 * kPi * best / n) ? i : best;
      double lo = 2 * kPi * (best - 1) / n, hi = 2 * kPi * (best + 1) / n;
      const double r = (std::sqrt(5.0) - 1) / 2;
      for (int k = 0; k < 100; ++k) {
        const double m1 = hi - r * (hi - lo), m2 = lo + r * (hi - lo);
        (f(m1) > f(m2) ? hi : lo) = (f(m1) > f(m2) ? m2 : m1);
      }
      return 0.5 * (lo + hi);
    };
    const double t_x = maximise([&](double t) { return aux(t).x(); });
    const double t_y = maximise([&](double t) { return aux(t).y(); });
    const double brute_a = aux(t_x).x(), brute_b = aux(t_y).y();
    EXPECT_NEAR(brute_a / g.reference().semi_major_m, 1.0, 1e-12) << c.name;
    EXPECT_NEAR(brute_b / g.reference().semi_minor_m, 1.0, 1e-12) << c.name;
    // The extremes lie on the axes: the ellipse is centred at 0 and aligned with A and B.
    EXPECT_NEAR(aux(t_x).y() / brute_b, 0.0, 1e-6) << c.name;
    EXPECT_NEAR(aux(t_y).x() / brute_a, 0.0, 1e-6) << c.name;
    std::printf("[ (7),(8)  ] %-22s a %.6f m (brute %.6f), b %.6f m (brute %.6f)\n", c.name, g.reference().semi_major_m,
                brute_a, g.reference().semi_minor_m, brute_b);
  }
}

}  // namespace
}  // namespace limbus
