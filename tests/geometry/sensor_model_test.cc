// The CGMS sensor model against PROJ's +proj=geos (the public reference
// implementation), both sweeps, and round trips of both sensor models.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <proj.h>

#include "limbus/conventions.h"
#include "limbus/geometry/imaging_geometry.h"
#include "test_util.h"

namespace limbus {
namespace {

class ProjGeos {
 public:
  ProjGeos(double lon0_deg, double height_m, Sweep sweep) {
    ctx_ = proj_context_create();
    char definition[256];
    std::snprintf(definition, sizeof definition, "+proj=geos +lon_0=%.12f +h=%.6f +sweep=%s +ellps=WGS84", lon0_deg,
                  height_m, sweep == Sweep::kY ? "y" : "x");
    pj_ = proj_create(ctx_, definition);
  }
  ~ProjGeos() {
    proj_destroy(pj_);
    proj_context_destroy(ctx_);
  }
  bool ok() const { return pj_ != nullptr; }
  // lon/lat (rad) -> geos x, y (m); nullopt when PROJ says "not visible".
  std::optional<Eigen::Vector2d> Forward(double lon_rad, double lat_rad) const {
    proj_errno_reset(pj_);
    const PJ_COORD c = proj_trans(pj_, PJ_FWD, proj_coord(lon_rad, lat_rad, 0, 0));
    if (proj_errno(pj_) != 0 || !std::isfinite(c.xy.x) || c.xy.x == HUGE_VAL) return std::nullopt;
    return Eigen::Vector2d(c.xy.x, c.xy.y);
  }
  std::optional<Eigen::Vector2d> Inverse(double x_m, double y_m) const {
    proj_errno_reset(pj_);
    const PJ_COORD c = proj_trans(pj_, PJ_INV, proj_coord(x_m, y_m, 0, 0));
    if (proj_errno(pj_) != 0 || !std::isfinite(c.lp.lam) || c.lp.lam == HUGE_VAL) return std::nullopt;
    return Eigen::Vector2d(c.lp.lam, c.lp.phi);
  }

 private:
  PJ_CONTEXT* ctx_ = nullptr;
  PJ* pj_ = nullptr;
};

struct ProjCase {
  const char* sample;
  Sweep sweep;
};

void PrintTo(const ProjCase& c, std::ostream* os) { *os << c.sample; }

class CgmsAgainstProj : public ::testing::TestWithParam<ProjCase> {};

// PROJ's geos x is the CGMS scan angle x times h; PROJ's y is minus CGMS y
// times h (CGMS y is positive south), see conventions.h.
TEST_P(CgmsAgainstProj, PixelsAndLonLatAgreeOnTenThousandPointsEachWay) {
  const ImageMetadata meta = test::LoadSample(GetParam().sample);
  const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(meta.sensor.get());
  ASSERT_NE(cgms, nullptr);
  ASSERT_EQ(cgms->parameters().sweep, GetParam().sweep);
  const ImagingGeometry g = meta.Geometry();
  const double lon0_deg =
      DegFromRad(std::atan2(meta.satellite.position_in_ecef_m.y(), meta.satellite.position_in_ecef_m.x()));
  const double h = meta.satellite.distance_m() - meta.body.equatorial_radius_m();
  const ProjGeos proj(lon0_deg, h, GetParam().sweep);
  ASSERT_TRUE(proj.ok());
  auto proj_pixel = [&](const Eigen::Vector2d& xy_m) {
    return cgms->PixelFromScanAngles({xy_m.x() / h, -xy_m.y() / h});
  };

  std::mt19937_64 rng(20241212);
  // 1. pixel -> lon/lat, over the whole frame (on and off the disk).
  std::uniform_real_distribution<double> col(-0.5, meta.width_px - 0.5), line(-0.5, meta.height_px - 0.5);
  int on_disk = 0, decisions_differ = 0;
  double worst_px = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector2d pixel(col(rng), line(rng));
    const Eigen::Vector2d scan = cgms->ScanAnglesFromPixel(pixel);
    const auto ours = g.GeodeticFromPixel(pixel);
    const auto theirs = proj.Inverse(scan.x() * h, -scan.y() * h);
    if (ours.has_value() != theirs.has_value()) {
      ++decisions_differ;
      continue;
    }
    if (!ours) continue;
    ++on_disk;
    // Their lon/lat, through our forward model, must land on the same pixel.
    const PixelLookup back = g.PixelFromGeodetic({(*theirs)[0], (*theirs)[1], 0});
    ASSERT_EQ(back.visibility, Visibility::kVisible);
    worst_px = std::max(worst_px, (back.pixel - pixel).norm());
    // And our lon/lat through PROJ's forward model.
    const auto xy = proj.Forward(ours->lon_rad, ours->lat_rad);
    ASSERT_TRUE(xy.has_value());
    worst_px = std::max(worst_px, (proj_pixel(*xy) - pixel).norm());
  }
  EXPECT_EQ(decisions_differ, 0);
  EXPECT_GT(on_disk, 5000);
  EXPECT_LT(worst_px, 1e-6);
  const double worst_pixel_to_lonlat_px = worst_px;

  // 2. lon/lat -> pixel over the globe: identical visibility decisions.
  std::uniform_real_distribution<double> lon(-kPi, kPi), sin_lat(-1.0, 1.0);
  int visible = 0;
  decisions_differ = 0;
  worst_px = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double lam = lon(rng), phi = std::asin(sin_lat(rng));
    const PixelLookup ours = g.PixelFromGeodetic({lam, phi, 0});
    const auto theirs = proj.Forward(lam, phi);
    if ((ours.visibility == Visibility::kVisible) != theirs.has_value()) {
      ++decisions_differ;
      continue;
    }
    if (!theirs) continue;
    ++visible;
    worst_px = std::max(worst_px, (ours.pixel - proj_pixel(*theirs)).norm());
  }
  EXPECT_EQ(decisions_differ, 0);
  EXPECT_GT(visible, 3000);
  EXPECT_LT(worst_px, 1e-6);
  std::printf("[ PROJ     ] %s: %d on-disk pixels, worst disagreement %.3g px; %d visible lon/lat, worst %.3g px\n",
              GetParam().sample, on_disk, worst_pixel_to_lonlat_px, visible, worst_px);
}

INSTANTIATE_TEST_SUITE_P(BothSweeps, CgmsAgainstProj,
                         ::testing::Values(ProjCase{"seviri_fulldisk_0deg.json", Sweep::kY},
                                           ProjCase{"elektro_l_fulldisk_76e.json", Sweep::kY},
                                           ProjCase{"goes_abi_fulldisk.json", Sweep::kX}),
                         [](const ::testing::TestParamInfo<ProjCase>& p) {
                           return std::string(p.param.sweep == Sweep::kY ? "SweepY" : "SweepX") +
                                  std::to_string(p.index);
                         });

TEST(CgmsGeosSensor, DirectionRoundTripIsExactForBothSweeps) {
  for (Sweep sweep : {Sweep::kX, Sweep::kY}) {
    const CgmsGeosSensor s({1856, 1856, -13642337, -13642337, sweep});
    double worst = 0;
    for (double m = -100; m <= 3800; m += 97.3) {
      for (double n = -100; n <= 3800; n += 101.1) {
        const Eigen::Vector3d d = s.ViewDirectionFromPixel({m, n});
        EXPECT_NEAR(d.norm(), 1.0, 1e-15);
        const auto back = s.PixelFromViewDirection(d);
        ASSERT_TRUE(back.has_value());
        worst = std::max(worst, (*back - Eigen::Vector2d(m, n)).norm());
      }
    }
    EXPECT_LT(worst, 1e-9) << ToString(sweep);
  }
}

TEST(CgmsGeosSensor, SweepsDifferOffTheAxesOnly) {
  const CgmsGeosSensor y({0, 0, 1e7, 1e7, Sweep::kY});
  const CgmsGeosSensor x({0, 0, 1e7, 1e7, Sweep::kX});
  const Eigen::Vector2d on_axis(500, 0), off_axis(500, 500);
  EXPECT_TRUE(x.ViewDirectionFromPixel(on_axis).isApprox(y.ViewDirectionFromPixel(on_axis), 1e-15));
  EXPECT_GT((x.ViewDirectionFromPixel(off_axis) - y.ViewDirectionFromPixel(off_axis)).norm(), 1e-6);
}

TEST(CgmsGeosSensor, RejectsZeroScaleFactorsAndDirectionsBehind) {
  EXPECT_THROW(CgmsGeosSensor({0, 0, 0, 1, Sweep::kY}), std::invalid_argument);
  EXPECT_THROW(CgmsGeosSensor({0, 0, 1, 0, Sweep::kY}), std::invalid_argument);
  const CgmsGeosSensor s({0, 0, 1e7, 1e7, Sweep::kY});
  EXPECT_FALSE(s.PixelFromViewDirection({0, 0, -1}).has_value());
  EXPECT_FALSE(s.PixelFromViewDirection({0, 0, 0}).has_value());
}

TEST(FrameCamera, PixelDirectionRoundTripAndAxes) {
  const FrameCamera cam({3000.0, {511.5, 383.5}});
  EXPECT_TRUE(cam.ViewDirectionFromPixel({511.5, 383.5}).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  EXPECT_GT(cam.ViewDirectionFromPixel({600, 383.5}).x(), 0.0);  // columns grow along +x
  EXPECT_GT(cam.ViewDirectionFromPixel({511.5, 400}).y(), 0.0);  // lines grow along +y
  for (double m = 0; m < 1024; m += 31) {
    for (double n = 0; n < 768; n += 29) {
      const auto back = cam.PixelFromViewDirection(cam.ViewDirectionFromPixel({m, n}));
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - Eigen::Vector2d(m, n)).norm(), 1e-9);
    }
  }
  EXPECT_THROW(FrameCamera({0.0, {0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace limbus
