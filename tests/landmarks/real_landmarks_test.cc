// The landmarks on the real files of tests/data/realdata (provenance in its
// README): the same scan seen by two channels, clouds, night, a polar
// segment, and the masked Meteosat-9 segments whose limb measures nothing.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "limbus/jobs/disk_job.h"
#include "limbus/jobs/landmark_job.h"
#include "test_util.h"

namespace limbus {
namespace {

std::vector<std::filesystem::path> Files(std::initializer_list<std::string> names) {
  std::vector<std::filesystem::path> out;
  for (const std::string& n : names) out.push_back(test::RealFile(n));
  return out;
}

const std::string kMsg2Epi = "H-000-MSG2__-MSG2________-_________-EPI______-201010111400-__";
const std::string kMsg2Hrv12 = "H-000-MSG2__-MSG2________-HRV______-000012___-201010111400-__";
const std::string kMsg2Hrv13 = "H-000-MSG2__-MSG2________-HRV______-000013___-201010111400-__";
std::string Msg4(const std::string& what, const std::string& slot) {
  return "H-000-MSG4__-MSG4________-" + what + "-" + slot + "-__";
}

LandmarkReport LandmarksOf(const std::vector<std::filesystem::path>& files) {
  ImageInput input = ReadImageInput(files);
  const ImageMetadata meta = MetadataFor("", &input);
  return MeasureLandmarks(input.image, meta, LandmarkOptions{}, LandmarkPriorsFrom(DiskPipelineOptions{}));
}

// SEVIRI's IR pixel is 2^16 / 13642337 deg = 17.3" of scan angle, the HRV's a third of it.
constexpr double kIrPixelArcsec = 3600.0 * 65536.0 / 13642337.0;
constexpr double kVisPixelArcsec = kIrPixelArcsec;  // VIS006 and IR_108 share the 3 km grid

// Meteosat-9, 2010-10-11 14:00: IR_108 segments 4+5 (a masked limb) through
// `limbus disk`'s job, and the HRV segments 12+13 of the same scan (no limb)
// through the landmarks alone. SEVIRI's Level 1.5 processing registers the
// HRV to the VIS/IR grid to a fraction of a pixel, so the two channels'
// corrections agree within their combined 2 sigma plus 0.1 VIS pixel; the
// agencies state the navigation to about a pixel, so both lie within one IR
// pixel of zero.
TEST(RealLandmarks, Meteosat9IrAndHrvOfOneScanAgreeAndLieWithinAPixelOfZero) {
  DiskJob job;
  job.files = Files({test::kMsg4, test::kMsg5, test::kMsgPro, kMsg2Epi});
  const DiskRun ir = RunDiskJob(job);
  ASSERT_TRUE(ir.failure.empty()) << ir.failure;
  EXPECT_EQ(ir.measure, Measure::kBoth);  // the default for a product with its own navigation
  ASSERT_TRUE(ir.landmarks.has_value());
  const LandmarkSolution& a = ir.landmarks->solution;
  ASSERT_TRUE(a.measured) << a.why;
  // The masked limb measures nothing: the report's pitch and roll are now the landmarks'.
  EXPECT_EQ(ir.report.edge.edge, EdgeType::kMasked);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(ir.landmarks->limb.status[k], ParameterStatus::kPrior) << kCorrectionNames[k];
    EXPECT_EQ(ir.report.estimate.status[k], ParameterStatus::kEstimated) << kCorrectionNames[k];
    EXPECT_EQ(ir.landmarks->fused.determined_by[k], DeterminedBy::kLandmarks) << kCorrectionNames[k];
    EXPECT_DOUBLE_EQ(ir.report.estimate.value[k], a.value_arcsec[k]);
  }
  const LandmarkSolution b = LandmarksOf(Files({kMsg2Hrv12, kMsg2Hrv13, test::kMsgPro, kMsg2Epi})).solution;
  ASSERT_TRUE(b.measured) << b.why;
  for (size_t k = 0; k < 2; ++k) {
    const double combined = std::hypot(a.sigma_arcsec[k], b.sigma_arcsec[k]);
    EXPECT_LE(std::abs(a.value_arcsec[k] - b.value_arcsec[k]), 2.0 * combined + 0.1 * kVisPixelArcsec)
        << kCorrectionNames[k] << ": IR " << a.value_arcsec[k] << " +- " << a.sigma_arcsec[k] << ", HRV "
        << b.value_arcsec[k] << " +- " << b.sigma_arcsec[k];
    EXPECT_LT(std::abs(a.value_arcsec[k]), kIrPixelArcsec) << kCorrectionNames[k];
    EXPECT_LT(std::abs(b.value_arcsec[k]), kIrPixelArcsec) << kCorrectionNames[k];
    EXPECT_LT(a.sigma_arcsec[k], 0.25 * kIrPixelArcsec) << kCorrectionNames[k];  // a measurement, not the prior
  }
  EXPECT_LE(std::abs(a.value_arcsec[2] - b.value_arcsec[2]), 2.0 * std::hypot(a.sigma_arcsec[2], b.sigma_arcsec[2]));
}

// Meteosat-11, 2021-05-26: at 00:00 the VIS006 segment is dark (every chip
// that is not masked or crowded is night) and says so; at 06:00 the Sun is
// up over East Africa and Arabia only and the coasts near it are cloudy: too
// few clear chips (2 of 286), and the reason counts them; the HRV segment 12 of 06:00
// (Europe and North Africa, at 1 km) measures, within a pixel of zero.
TEST(RealLandmarks, Meteosat11NightAndCloudsAreRefusedWithTheReasonAndTheHrvMeasures) {
  const LandmarkReport night =
      LandmarksOf(Files({Msg4("VIS006___", "000004___-202105260000"), Msg4("_________", "PRO______-202105260000"),
                         Msg4("_________", "EPI______-202105260000")}));
  EXPECT_FALSE(night.solution.measured);
  int fitted = 0, dark = 0;
  for (const LandmarkChip& c : night.chips) {
    if (c.flag != ChipFlag::kMasked && c.flag != ChipFlag::kCrowded) ++fitted;
    if (c.flag == ChipFlag::kNight) ++dark;
  }
  EXPECT_GT(dark, 100);
  EXPECT_EQ(dark, fitted);
  EXPECT_NE(night.solution.why.find(std::to_string(dark) + " night"), std::string::npos) << night.solution.why;

  const LandmarkReport dawn =
      LandmarksOf(Files({Msg4("VIS006___", "000004___-202105260600"), Msg4("_________", "PRO______-202105260600"),
                         Msg4("_________", "EPI______-202105260600")}));
  ASSERT_FALSE(dawn.solution.measured);
  EXPECT_NE(dawn.solution.why.find("clear chips of"), std::string::npos) << dawn.solution.why;
  EXPECT_NE(dawn.solution.why.find("night"), std::string::npos) << dawn.solution.why;
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(dawn.solution.status[k], ParameterStatus::kPrior);

  const LandmarkSolution hrv =
      LandmarksOf(Files({Msg4("HRV______", "000012___-202105260600"), Msg4("_________", "PRO______-202105260600"),
                         Msg4("_________", "EPI______-202105260600")}))
          .solution;
  ASSERT_TRUE(hrv.measured) << hrv.why;
  for (size_t k = 0; k < 2; ++k) EXPECT_LT(std::abs(hrv.value_arcsec[k]), kIrPixelArcsec) << kCorrectionNames[k];
}

// The Himawari-8 B11 polar segment (Antarctica, 2020-09-20 11:10, sea ice
// and night): its 16 chips leave too few clear ones, and every correction
// says so (in the Monte Carlo, clear, the same coasts measure the roll but
// the pitch only to 0.2 px: they run east-west).
TEST(RealLandmarks, TheHimawariPolarSegmentSaysItsFewCoastsDoNotDetermineTheCorrections) {
  const LandmarkReport r = LandmarksOf(Files({test::kB11}));
  EXPECT_GT(r.chips.size(), 5u);
  ASSERT_FALSE(r.solution.measured);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.solution.status[k], ParameterStatus::kPrior);
    EXPECT_NE(r.solution.not_determined_why[k].find("clear chips of"), std::string::npos);
  }
}

}  // namespace
}  // namespace limbus
