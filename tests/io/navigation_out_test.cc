// The corrected navigation (io/navigation_out.h) against what the
// corrections mean by definition: the INR shift of a pitch and a roll in the
// units of the CGMS grid (LRIT/HRIT Global Specification 4.4: a pixel is
// 2^16 / CFAC degrees of scan), and the scale epsilon as the simulator and the
// estimate define it (SPEC 1.8: it multiplies the scan function's r_y).
#include "limbus/io/navigation_out.h"

#include <cmath>

#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/io/image_input.h"
#include "test_util.h"

namespace limbus {
namespace {

CorrectionEstimate Estimate(size_t k, double value) {
  CorrectionEstimate est;
  est.value = {0.0, 0.0, 0.0, 0.0, 1.0, 0.0};
  est.sigma = {1.0, 1.0, 1.0, 1.0, 1e-4, 1.0};
  est.status.fill(ParameterStatus::kPrior);
  est.value[k] = value;
  est.status[k] = ParameterStatus::kEstimated;
  return est;
}

TEST(NavigationOut, InrShiftOfAPitchAndARollInTheGridsUnits) {
  const ImageInput msg =
      ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)});
  const ImageMetadata& nominal = *msg.metadata;
  const double cfac = std::abs(dynamic_cast<const CgmsGeosSensor&>(*nominal.sensor).parameters().cfac);
  const double urad_per_px = 1e6 * RadFromDeg(65536.0 / cfac);  // SEVIRI VIS/IR: 83.84 urad, 3.0 km at the SSP
  const double height_km = (nominal.satellite.distance_m() - nominal.body.equatorial_radius_m()) / 1000.0;
  const double urad = 1e6 * RadFromArcsec(10.0);  // 48.48 urad
  // A pitch of +10" moves the Earth west (conventions.h): east is negative; a SEVIRI column runs west.
  const InrShift pitch = InrShiftOf(Estimate(0, 10.0), nominal);
  EXPECT_NEAR(pitch.east_urad, -urad, 1e-9);
  EXPECT_NEAR(pitch.east_km, -urad * 1e-6 * height_km, 1e-9);
  EXPECT_NEAR(pitch.east_px, -urad / urad_per_px, 1e-4);
  EXPECT_NEAR(pitch.image_shift_px.x(), urad / urad_per_px, 1e-4);
  EXPECT_NEAR(pitch.image_shift_px.y(), 0.0, 1e-4);
  EXPECT_EQ(pitch.east_status, "estimated");
  EXPECT_EQ(pitch.north_status, "prior");
  // A roll of +10" moves it south; a SEVIRI line runs north.
  const InrShift roll = InrShiftOf(Estimate(1, 10.0), nominal);
  EXPECT_NEAR(roll.north_urad, -urad, 1e-9);
  EXPECT_NEAR(roll.north_px, -urad / urad_per_px, 1e-4);
  EXPECT_NEAR(roll.image_shift_px.y(), -urad / urad_per_px, 1e-4);
  EXPECT_NEAR(roll.image_shift_px.x(), 0.0, 1e-4);
}

// The pixel a ground point is seen at when the scan's y is epsilon times the
// nominal (the simulator's definition: the sensor-frame direction's y / eps).
Eigen::Vector2d ScaledScanPixel(const ImagingGeometry& nominal, const Eigen::Vector3d& ecef_m,
                                const Eigen::Vector3d& satellite_m, double eps) {
  Eigen::Vector3d d = nominal.ecef_from_sensor().transpose() * (ecef_m - satellite_m);
  d.y() /= eps;
  return *nominal.sensor().PixelFromViewDirection(d);
}

TEST(NavigationOut, EpsilonIsAppliedAsTheGridsLineScale) {
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  const ImageInput msg =
      ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)});
  const double eps = 1.0005;  // five of the prior's 1-sigma (disk_pipeline.h: 1e-4)
  for (const ImageInput* in : {&b11, &msg}) {
    const ImageMetadata& nominal = *in->metadata;
    const CorrectedNavigation corrected = CorrectNavigation(nominal, Estimate(4, eps));
    ASSERT_EQ(corrected.applied.size(), 1u);
    EXPECT_EQ(corrected.applied[0].rfind("scale_epsilon", 0), 0u);
    const ImagingGeometry seen = nominal.Geometry(), fixed = corrected.metadata.Geometry();
    double worst = 0.0, uncorrected = 0.0;
    for (int l = 0; l < nominal.height_px; l += 23)
      for (int c = 0; c < nominal.width_px; c += 23) {
        const std::optional<Geodetic> g = seen.GeodeticFromPixel(Eigen::Vector2d(c, l));
        if (!g) continue;
        const Eigen::Vector3d x = nominal.body.EcefFromGeodetic(*g);
        const Eigen::Vector2d truth = ScaledScanPixel(seen, x, nominal.satellite.position_in_ecef_m, eps);
        worst = std::max(worst, (fixed.PixelFromGeodetic(*g).pixel - truth).norm());
        uncorrected = std::max(uncorrected, (Eigen::Vector2d(c, l) - truth).norm());
      }
    // LFAC / eps scales the scan angle t, epsilon the direction's tan(t): (2/3) t^3 (eps - 1) apart, t at most
    // the Earth's angular radius (8.7 deg): 0.014 SEVIRI pixels, 0.02 Himawari 2 km ones for 5e-4.
    const double edge_rad = std::asin(nominal.body.equatorial_radius_m() / nominal.satellite.distance_m());
    const double lfac = dynamic_cast<const CgmsGeosSensor&>(*nominal.sensor).parameters().lfac;
    const double bound_px = 2.0 / 3.0 * std::pow(edge_rad, 3) * (eps - 1.0) / RadFromDeg(65536.0 / std::abs(lfac));
    std::printf(
        "%s: epsilon %.4f as LFAC / epsilon: %.2e px at most from the scaled scan, bound %.4f (%.3f px "
        "uncorrected)\n",
        in->format.c_str(), eps, worst, bound_px, uncorrected);
    EXPECT_LT(worst, bound_px);
    EXPECT_NE(corrected.applied[0].find("within"), std::string::npos);
    EXPECT_GT(uncorrected, 0.1);  // the test can tell: at 900 lines from the centre 5e-4 is 0.45 px
  }
}

TEST(NavigationOut, WhatCannotBeAppliedIsListedWithWhy) {
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  CorrectionEstimate est = Estimate(5, 12000.0);  // a limb height: the limb's, not the navigation's
  const CorrectedNavigation limb = CorrectNavigation(*b11.metadata, est);
  EXPECT_TRUE(limb.applied.empty());
  ASSERT_EQ(limb.not_applied.size(), 1u);
  EXPECT_NE(limb.not_applied[0].find("a property of the limb"), std::string::npos);
  ImageMetadata frame = *b11.metadata;  // a frame camera has one focal length: no line scale for epsilon
  frame.sensor = std::make_shared<FrameCamera>(FrameCameraParameters{20000.0, Eigen::Vector2d(700.0, 700.0)});
  const CorrectedNavigation cam = CorrectNavigation(frame, Estimate(4, 1.0005));
  ASSERT_EQ(cam.not_applied.size(), 1u);
  EXPECT_NE(cam.not_applied[0].find("one focal length"), std::string::npos);
}

}  // namespace
}  // namespace limbus
