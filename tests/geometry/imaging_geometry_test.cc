// Paper (11)-(15): pixel <-> auxiliary plane <-> ground <-> lon/lat, and
// round trips for both sensor models with non-zero attitude and mounting.
#include "limbus/geometry/imaging_geometry.h"

#include <random>

#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "test_util.h"

namespace limbus {
namespace {

SatelliteState Perturbed(SatelliteState s) {
  s.attitude = {RadFromArcsec(95.0), RadFromArcsec(-70.0), RadFromArcsec(420.0)};
  s.mounting = {RadFromArcsec(-12.0), RadFromArcsec(30.0), RadFromArcsec(-200.0)};
  return s;
}

std::vector<ImagingGeometry> Geometries() {
  std::vector<ImagingGeometry> out;
  for (const char* name : {"seviri_fulldisk_0deg.json", "goes_abi_fulldisk.json", "elektro_l_fulldisk_76e.json"}) {
    const ImageMetadata m = test::LoadSample(name);
    out.emplace_back(m.body, Perturbed(m.satellite), m.sensor);
  }
  // A frame camera at GEO distance seeing the whole disk in 1200 x 1200 px.
  const double f = 600.0 / std::tan(RadFromDeg(9.5));
  out.emplace_back(BodyEllipsoid::Wgs84(), Perturbed(SatelliteState::FromSubsatellitePoint(RadFromDeg(140.7), 42164e3)),
                   std::make_shared<FrameCamera>(FrameCameraParameters{f, {599.5, 599.5}}));
  return out;
}

TEST(ImagingGeometry, PixelGroundPixelRoundTripWithin1e6Px) {
  for (const ImagingGeometry& g : Geometries()) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Pixels around the disk centre, out to beyond the limb.
    const Eigen::Vector2d centre =
        g.PixelFromGroundPoint(g.satellite().position_in_ecef_m.normalized() * g.body().equatorial_radius_m()).pixel;
    const Eigen::Vector2d edge = *g.sensor().PixelFromViewDirection(
        g.ecef_from_sensor().transpose() *
        (g.body().EcefFromGeodetic(
             {std::atan2(g.satellite().position_in_ecef_m.y(), g.satellite().position_in_ecef_m.x()) + RadFromDeg(80),
              0, 0}) -
         g.satellite().position_in_ecef_m));
    const double radius_px = (edge - centre).norm() * 1.1;
    int on_disk = 0;
    double worst = 0.0, worst_aux = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector2d pixel = centre + radius_px * Eigen::Vector2d(u(rng), u(rng));
      const auto ground = g.GroundPointFromPixel(pixel);
      if (ground) {
        ++on_disk;
        const PixelLookup back = g.PixelFromGroundPoint(*ground);
        ASSERT_EQ(back.visibility, Visibility::kVisible) << g.sensor().Describe();
        worst = std::max(worst, (back.pixel - pixel).norm());
        // Through lon/lat (15) too.
        const auto geo = g.GeodeticFromPixel(pixel);
        worst = std::max(worst, (g.PixelFromGeodetic(*geo).pixel - pixel).norm());
        // Through the auxiliary plane: (13)-(14) gives back the same ground point.
        const auto via_aux = g.GroundPointFromAux(*g.AuxFromPixel(pixel));
        ASSERT_TRUE(via_aux.has_value());
        EXPECT_LT((*via_aux - *ground).norm(), 1e-5);
      }
      const auto q = g.AuxFromPixel(pixel);
      ASSERT_TRUE(q.has_value());
      worst_aux = std::max(worst_aux, (*g.PixelFromAux(*q) - pixel).norm());
    }
    EXPECT_GT(on_disk, 10000) << g.sensor().Describe();
    EXPECT_LT(worst, 1e-6) << g.sensor().Describe();
    EXPECT_LT(worst_aux, 1e-6) << g.sensor().Describe();
    std::printf("[ round    ] %s: worst pixel->ground->pixel %.2e px, pixel->aux->pixel %.2e px\n",
                g.sensor().Describe().c_str(), worst, worst_aux);
  }
}

TEST(ImagingGeometry, AuxPlaneUsesMTimesP0NotMM0P0) {
  // With a large attitude the paper's literal "M M0 P0" would move the
  // satellite; the correct P0' = M P0 keeps the nadir pixel at the aux origin.
  const ImageMetadata m = test::LoadSample("seviri_fulldisk_0deg.json");
  SatelliteState s = m.satellite;
  s.attitude = {RadFromDeg(0.5), RadFromDeg(-0.3), RadFromDeg(1.0)};
  const ImagingGeometry g(m.body, s, m.sensor);
  const Eigen::Vector3d centre_dir = g.ecef_from_sensor().transpose() * (-s.position_in_ecef_m);
  const auto q = g.AuxFromEcefDirection(g.ecef_from_sensor() * centre_dir);
  ASSERT_TRUE(q.has_value());
  EXPECT_LT(q->norm(), 1e-6);
  EXPECT_NEAR(g.satellite_in_aux_m().z(), s.position_in_ecef_m.norm(), 1e-6);
}

TEST(ImagingGeometry, SpacePixelsHaveNoGroundPoint) {
  const ImageMetadata m = test::LoadSample("seviri_fulldisk_0deg.json");
  const ImagingGeometry g = m.Geometry();
  EXPECT_FALSE(g.GroundPointFromPixel({0, 0}).has_value());
  EXPECT_FALSE(g.GeodeticFromPixel({3711, 1856}).has_value());
  EXPECT_TRUE(g.GeodeticFromPixel({1856, 1856}).has_value());
  // Behind the limb: the antipode of the sub-satellite point.
  EXPECT_EQ(g.PixelFromGeodetic({kPi, 0, 0}).visibility, Visibility::kHidden);
}

TEST(BodyEllipsoid, SurfaceLatitude15MatchesGeographicLib) {
  for (const BodyEllipsoid& body :
       {BodyEllipsoid::Wgs84(), BodyEllipsoid::Sphere(6371e3), BodyEllipsoid(3396190.0, 3376200.0)}) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> lon(-kPi, kPi), lat(-kPi / 2 + 1e-6, kPi / 2 - 1e-6);
    double worst = 0;
    for (int i = 0; i < 5000; ++i) {
      const Geodetic in{lon(rng), lat(rng), 0.0};
      const Eigen::Vector3d p = body.EcefFromGeodetic(in);
      EXPECT_NEAR(body.Implicit(p), 0.0, 1e-14);
      const Geodetic a = body.GeodeticFromSurfacePoint(p), b = body.GeodeticFromEcef(p);
      worst = std::max({worst, std::abs(a.lat_rad - b.lat_rad), std::abs(a.lat_rad - in.lat_rad),
                        std::abs(std::remainder(a.lon_rad - in.lon_rad, 2 * kPi))});
      EXPECT_NEAR(b.height_m, 0.0, 1e-6);
    }
    EXPECT_LT(worst, 1e-12) << body.name();
  }
}

TEST(BodyEllipsoid, RayIntersectionPicksTheNearSide) {
  const BodyEllipsoid wgs = BodyEllipsoid::Wgs84();
  const Eigen::Vector3d origin(42164e3, 0, 0);
  const auto l = wgs.IntersectRay(origin, {-1, 0, 0});
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(*l, 42164e3 - wgs.equatorial_radius_m(), 1e-6);
  EXPECT_FALSE(wgs.IntersectRay(origin, {1, 0, 0}).has_value());
  EXPECT_FALSE(wgs.IntersectRay(origin, {-1, 0.2, 0}).has_value());  // misses
  EXPECT_THROW(BodyEllipsoid(1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(BodyEllipsoid(std::nan(""), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace limbus
