// The metadata sidecar: the samples load, every bad case names its field,
// and writing then reading gives the same geometry.
#include "limbus/io/metadata.h"

#include <gtest/gtest.h>

#include "bad_metadata.h"
#include "limbus/conventions.h"
#include "test_util.h"

namespace limbus {
namespace {

TEST(Metadata, SamplesLoad) {
  const ImageMetadata seviri = test::LoadSample("seviri_fulldisk_0deg.json");
  EXPECT_EQ(seviri.width_px, 3712);
  EXPECT_EQ(seviri.band, Band::kInfrared);
  EXPECT_EQ(seviri.scans.lines_per_scan, 3);
  EXPECT_EQ(seviri.scans.ScanOfLine(7), 2);
  EXPECT_EQ(seviri.utc.ToIso8601(), "2024-03-20T12:00:00Z");
  const ImageMetadata goes = test::LoadSample("goes_abi_fulldisk.json");
  EXPECT_NEAR(DegFromRad(std::atan2(goes.satellite.position_in_ecef_m.y(), goes.satellite.position_in_ecef_m.x())),
              -75.2, 1e-12);
  const ImageMetadata elektro = test::LoadSample("elektro_l_fulldisk_76e.json");
  EXPECT_EQ(elektro.body.name(), "WGS84");
}

TEST(Metadata, EachBadCaseNamesTheFileAndField) {
  for (const auto& c : test::BadMetadataCases()) {
    const std::string text = c.make(test::SampleJson());
    try {
      ParseImageMetadata(text, "bad_" + c.name + ".json");
      ADD_FAILURE() << c.name << ": no error for\n" << text;
    } catch (const MetadataError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad_" + c.name + ".json"), std::string::npos) << msg;
      for (const auto& part : c.message_parts) EXPECT_NE(msg.find(part), std::string::npos) << c.name << ": " << msg;
    }
  }
}

TEST(Metadata, WriteThenReadKeepsTheGeometry) {
  ImageMetadata m = test::LoadSample("goes_abi_fulldisk.json");
  m.satellite.attitude = {RadFromArcsec(11), RadFromArcsec(-22), RadFromArcsec(33)};
  m.body = BodyEllipsoid(6378000.0, 6357000.0, "test-body");
  const ImageMetadata back = ParseImageMetadata(ImageMetadataToJson(m), "roundtrip.json");
  EXPECT_EQ(back.width_px, m.width_px);
  EXPECT_EQ(back.body.polar_radius_m(), 6357000.0);
  EXPECT_TRUE(back.satellite.EcefFromSensor().isApprox(m.satellite.EcefFromSensor(), 1e-15));
  const Eigen::Vector2d pixel(1000.25, 2000.75);
  EXPECT_TRUE(back.Geometry().ViewDirectionInEcef(pixel).isApprox(m.Geometry().ViewDirectionInEcef(pixel), 1e-15));
}

TEST(UtcTime, ParsesAndCountsDaysSinceJ2000) {
  EXPECT_DOUBLE_EQ(UtcTime::Parse("2000-01-01T12:00:00Z").DaysSinceJ2000(), 0.0);
  EXPECT_DOUBLE_EQ(UtcTime::Parse("2024-03-20T00:00:00Z").DaysSinceJ2000(), 8844.5);
  EXPECT_EQ(UtcTime::Parse("2024-02-29T23:59:59.5Z").ToIso8601(), "2024-02-29T23:59:59.500Z");
  EXPECT_THROW(UtcTime::Parse("2023-02-29T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(UtcTime::Parse("2024-03-20 00:00:00"), std::invalid_argument);
  EXPECT_THROW(UtcTime::Parse("2024-03-20T00:00:00Zjunk"), std::invalid_argument);
}

}  // namespace
}  // namespace limbus
