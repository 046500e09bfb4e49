// Pins every sign and axis stated in limbus/conventions.h to a number.
#include "limbus/conventions.h"

#include <gtest/gtest.h>

#include "limbus/geometry/imaging_geometry.h"
#include "test_util.h"

namespace limbus {
namespace {

// SEVIRI-like sample: CFAC = LFAC = -13642337, so one pixel is
// 2^16 / 13642337 deg = 17.2938 arcsec and 60 arcsec is 3.4695 px.
constexpr double kSeviriArcsecPerPx = 65536.0 / 13642337.0 * 3600.0;

Eigen::Vector2d SubsatellitePixel(const ImageMetadata& meta) {
  const ImagingGeometry g = meta.Geometry();
  const Eigen::Vector3d nadir_point = g.body().EcefFromGeodetic({0.0, 0.0, 0.0});
  const PixelLookup hit = g.PixelFromGroundPoint(nadir_point);
  EXPECT_EQ(hit.visibility, Visibility::kVisible);
  return hit.pixel;
}

TEST(Conventions, CrossMatrixAndRotationVectorAreRightHanded) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((CrossMatrix(a) * b - a.cross(b)).norm(), 1e-15);
  // A quarter turn about +z takes +x to +y.
  EXPECT_LT((RotationFromVector({0, 0, kPi / 2}) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  // Small rotations: u + w x u to second order.
  const Eigen::Vector3d w = Eigen::Vector3d(2.0, -1.0, 3.0) * 1e-6;
  EXPECT_LT((RotationFromVector(w) * b - (b + w.cross(b))).norm(), 1e-11);
  EXPECT_EQ(RotationFromVector(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}

TEST(Conventions, OrbitFrameAtLongitudeZeroIsEastSouthNadir) {
  const SatelliteState s = SatelliteState::FromSubsatellitePoint(0.0, 42164e3);
  const Eigen::Matrix3d ecef_from_orbit = s.EcefFromOrbit();
  EXPECT_TRUE(ecef_from_orbit.col(0).isApprox(Eigen::Vector3d(0, 1, 0), 1e-15));   // east
  EXPECT_TRUE(ecef_from_orbit.col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-15));  // south
  EXPECT_TRUE(ecef_from_orbit.col(2).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-15));  // nadir
  EXPECT_NEAR(ecef_from_orbit.determinant(), 1.0, 1e-15);
}

TEST(Conventions, AuxiliaryPlaneAxesAreEastNorthUp) {
  const ReferenceEllipse e = ReferenceEllipse::Compute(BodyEllipsoid::Wgs84(), {0.0, 42164e3, 0.0});  // 90 E
  EXPECT_TRUE(e.A().isApprox(Eigen::Vector3d(-1, 0, 0), 1e-15));  // east at 90 E is -X
  EXPECT_TRUE(e.B().isApprox(Eigen::Vector3d(0, 0, 1), 1e-15));   // north
  EXPECT_TRUE(e.S().isApprox(Eigen::Vector3d(0, 1, 0), 1e-15));   // toward the satellite
}

TEST(Conventions, PositiveRollOf60ArcsecMovesSeviriDiskCentreByMinus3p47Lines) {
  ImageMetadata meta = test::LoadSample("seviri_fulldisk_0deg.json");
  const Eigen::Vector2d nominal = SubsatellitePixel(meta);
  EXPECT_NEAR(nominal.x(), 1856.0, 1e-9);
  EXPECT_NEAR(nominal.y(), 1856.0, 1e-9);
  meta.satellite.attitude.roll_rad = RadFromArcsec(60.0);
  const Eigen::Vector2d shift = SubsatellitePixel(meta) - nominal;
  // The Earth moves south (+y scan angle); LFAC < 0 turns that into fewer lines.
  EXPECT_NEAR(shift.y(), -60.0 / kSeviriArcsecPerPx, 1e-9);
  EXPECT_NEAR(shift.y(), -3.4695, 1e-4);
  EXPECT_NEAR(shift.x(), 0.0, 1e-9);
}

TEST(Conventions, PositivePitchOf60ArcsecMovesSeviriDiskCentreWestByPlus3p47Columns) {
  ImageMetadata meta = test::LoadSample("seviri_fulldisk_0deg.json");
  const Eigen::Vector2d nominal = SubsatellitePixel(meta);
  meta.satellite.attitude.pitch_rad = RadFromArcsec(60.0);
  const Eigen::Vector2d shift = SubsatellitePixel(meta) - nominal;
  // The Earth moves west (-x scan angle); CFAC < 0 turns that into more columns.
  EXPECT_NEAR(shift.x(), 60.0 / kSeviriArcsecPerPx, 1e-9);
  EXPECT_NEAR(shift.y(), 0.0, 1e-9);
}

TEST(Conventions, PositiveYawMovesAPointNorthOfTheCentreWest) {
  ImageMetadata meta = test::LoadSample("seviri_fulldisk_0deg.json");
  const Eigen::Vector3d north_point = meta.body.EcefFromGeodetic({0.0, RadFromDeg(40.0), 0.0});
  auto direction_in_sensor = [&](const ImageMetadata& m) {
    const ImagingGeometry g = m.Geometry();
    return Eigen::Vector3d(g.ecef_from_sensor().transpose() * (north_point - g.satellite().position_in_ecef_m));
  };
  const Eigen::Vector3d before = direction_in_sensor(meta);
  EXPECT_NEAR(before.x(), 0.0, 1e-6);
  EXPECT_LT(before.y(), 0.0);  // north of the centre is -y (south is +y)
  const double yaw_rad = RadFromArcsec(600.0);
  meta.satellite.attitude.yaw_rad = yaw_rad;
  const Eigen::Vector3d after = direction_in_sensor(meta);
  EXPECT_LT(after.x(), 0.0);  // west
  // The rotation about the boresight is exactly the yaw angle.
  EXPECT_NEAR(std::atan2(-after.x(), -after.y()), yaw_rad, 1e-12);
}

TEST(Conventions, ParentFromChildIsYawPitchRollAboutMovingAxes) {
  const RollPitchYaw a{RadFromDeg(10), RadFromDeg(20), RadFromDeg(30)};
  const Eigen::Matrix3d m = ParentFromChild(a);
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(a.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(a.pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(a.roll_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(m.isApprox(rz * ry * rx, 1e-15));
  // A right-hand rotation: +90 deg roll takes +y to +z.
  const Eigen::Vector3d y_rolled = ParentFromChild({RadFromDeg(90), 0, 0}) * Eigen::Vector3d::UnitY();
  EXPECT_TRUE(y_rolled.isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
}

TEST(Conventions, GoesSampleIsNorthUpEastRight) {
  const ImageMetadata meta = test::LoadSample("goes_abi_fulldisk.json");
  const ImagingGeometry g = meta.Geometry();
  const double lon0 = RadFromDeg(-75.2);
  const PixelLookup north = g.PixelFromGeodetic({lon0, RadFromDeg(30), 0});
  const PixelLookup east = g.PixelFromGeodetic({lon0 + RadFromDeg(30), 0, 0});
  const PixelLookup centre = g.PixelFromGeodetic({lon0, 0, 0});
  EXPECT_LT(north.pixel.y(), centre.pixel.y());
  EXPECT_GT(east.pixel.x(), centre.pixel.x());
  EXPECT_NEAR(centre.pixel.x(), 2711.5, 1e-9);
}

}  // namespace
}  // namespace limbus
