// The report formats written and read by core (io/disk_report.h,
// io/target_observations.h): a round trip returns what was written, and a
// bad field is an error naming the file, the line or field.
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/image_file.h"
#include "limbus/io/target_observations.h"
#include "limbus/simulation/disk_simulator.h"
#include "limbus/version.h"
#include "small_scenarios.h"

namespace limbus {
namespace {

std::filesystem::path TempFile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("limbus_report_io_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DiskReportIo, ReportAndPointsRoundTrip) {
  const SimulatedDisk sim = SimulateDisk(test::SmallScenario());
  const DiskPipelineOptions options;
  const DiskReport report = RunDiskPipeline(sim.image, sim.metadata, options);
  const auto points_path = std::filesystem::temp_directory_path() / "limbus_report_io_points.csv";
  WritePointsCsv(report, points_path);
  const std::vector<EdgePointRecord> read = ReadPointsCsv(points_path);
  ASSERT_EQ(read.size(), report.points.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].flag, report.points[i].flag);
    // Written with 10 significant digits: pixels to 1e-6 px, metres to 1e-9 relative.
    EXPECT_NEAR(read[i].pixel.x(), report.points[i].pixel.x(), 1e-6);
    EXPECT_NEAR(read[i].pixel.y(), report.points[i].pixel.y(), 1e-6);
    EXPECT_NEAR(read[i].residual_m, report.points[i].residual_m, 1e-9 * 6.4e6);
  }
  const DiskReportSummary written = SummariseDiskReport(report, options, "disk.png", points_path.string());
  const std::string json = DiskReportToJson(report, sim.metadata, options, "disk.png", points_path.string());
  const DiskReportSummary parsed = ParseDiskReport(json, "r.json");
  // Which build made the numbers: those of two instruction sets differ in their last digits.
  EXPECT_EQ(nlohmann::json::parse(json)["limbus_instruction_set"], InstructionSet());
  EXPECT_EQ(parsed.image_path, "disk.png");
  EXPECT_EQ(parsed.points_path, points_path.string());
  EXPECT_EQ(parsed.fit_method, written.fit_method);
  EXPECT_EQ(parsed.edge_mode, "area");
  EXPECT_EQ(parsed.points_found, written.points_found);
  EXPECT_EQ(parsed.points_kept, written.points_kept);
  EXPECT_DOUBLE_EQ(parsed.corrections.pitch_arcsec, written.corrections.pitch_arcsec);
  EXPECT_DOUBLE_EQ(parsed.corrections.altitude_m, written.corrections.altitude_m);
  EXPECT_DOUBLE_EQ(parsed.fitted_image_px.semi_major, written.fitted_image_px.semi_major);
  for (size_t k = 0; k < 6; ++k) {  // the priors the text prints beside a correction the arc cannot tell
    EXPECT_DOUBLE_EQ(parsed.prior_mean[k], written.prior_mean[k]) << k;
    EXPECT_DOUBLE_EQ(parsed.prior_sigma[k], written.prior_sigma[k]) << k;
  }
  // Both views print the same text for the same result.
  EXPECT_EQ(CorrectionTextLines(parsed), CorrectionTextLines(written));
}

// Version 2 names the keys version 1 took from the paper's symbols
// (docs/report.md, "Version 1 names"), and a version 1 report still reads.
TEST(DiskReportIo, VersionTwoHasPlainNamesAndVersionOneStillReads) {
  const SimulatedDisk sim = SimulateDisk(test::SmallScenario());
  const DiskPipelineOptions options;
  const DiskReport report = RunDiskPipeline(sim.image, sim.metadata, options);
  const auto j = nlohmann::json::parse(DiskReportToJson(report, sim.metadata, options, "disk.png", "p.csv"));
  EXPECT_EQ(j["version"], 2);
  for (const char* key : {"space_share_model", "space_share_used", "share_margin", "bracket_low", "bracket_high"})
    EXPECT_TRUE(j["segmentation"].contains(key)) << key;
  for (const char* key : {"eta_model", "eta_used", "epsilon", "b_min", "b_max"})
    EXPECT_FALSE(j["segmentation"].contains(key)) << key;
  EXPECT_TRUE(j.contains("closed_form_corrections"));
  EXPECT_FALSE(j.contains("paper_corrections"));
  EXPECT_DOUBLE_EQ(j["segmentation"]["space_share_model"].get<double>(), report.segmentation.eta_model);

  const auto old_path =
      std::filesystem::path(LIMBUS_SOURCE_DIR) / "tests/fuzz/corpus/disk_report/seviri_ir.report.json";
  std::ifstream in(old_path);
  ASSERT_TRUE(in) << old_path;
  const std::string old_json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(nlohmann::json::parse(old_json)["version"], 1);
  ASSERT_TRUE(nlohmann::json::parse(old_json).contains("paper_corrections"));
  const DiskReportSummary old = ParseDiskReport(old_json, old_path.string());
  EXPECT_GT(old.points_found, 0);
  EXPECT_GT(old.fitted_image_px.semi_major, 0.0);
}

TEST(DiskReportIo, BadPointsCsvNamesFileLineAndColumn) {
  const std::string header = "column,line,aux_x_m,aux_y_m,flag,residual_m\n";
  const auto nan_row = TempFile("nan.csv", header + "1,2,3,4,kept,5\nnan,2,3,4,kept,5\n");
  const std::string nan_error = ErrorOf([&] { ReadPointsCsv(nan_row); });
  EXPECT_NE(nan_error.find(nan_row.string() + ": line 3: column 'column'"), std::string::npos) << nan_error;
  const auto text = TempFile("text.csv", header + "1,2,3,4,kept,abc\n");
  EXPECT_NE(ErrorOf([&] { ReadPointsCsv(text); }).find("column 'residual_m'"), std::string::npos);
  const auto flag = TempFile("flag.csv", header + "1,2,3,4,maybe,5\n");
  EXPECT_NE(ErrorOf([&] { ReadPointsCsv(flag); }).find("column 'flag'"), std::string::npos);
  const auto cells = TempFile("cells.csv", header + "1,2,3\n");
  EXPECT_NE(ErrorOf([&] { ReadPointsCsv(cells); }).find("expected 6 comma-separated cells"), std::string::npos);
  const auto no_header = TempFile("header.csv", "1,2,3,4,kept,5\n");
  EXPECT_NE(ErrorOf([&] { ReadPointsCsv(no_header); }).find("line 1"), std::string::npos);
}

TEST(DiskReportIo, ReportWithAWrongFieldTypeNamesTheField) {
  const std::string error =
      ErrorOf([] { ParseDiskReport(R"({"format": "limbus-disk-report", "image": 3})", "bad.json"); });
  EXPECT_NE(error.find("bad.json: field 'image'"), std::string::npos) << error;
}

TEST(DiskPipelineOptions, CheckNamesTheFieldAndRange) {
  EXPECT_NO_THROW(DiskPipelineOptions().Check());
  DiskPipelineOptions o;
  o.limb_height_m = std::nan("");
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("'limb_height_m': expected a number in [0, 200000] m"), std::string::npos);
  o = {};
  o.polynomial_degree = 6;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("'polynomial_degree'"), std::string::npos);
  // The pipeline checks them too: a library user gets the CLI's error.
  const SimulatedDisk sim = SimulateDisk(test::SmallScenario());
  EXPECT_THROW(RunDiskPipeline(sim.image, sim.metadata, o), InputError);
}

TEST(TargetReportIo, RoundTrip) {
  TargetReport r;
  r.observations = "obs.json";
  for (int i = 0; i < 3; ++i) {
    TargetRay ray;
    ray.camera_position_m = Eigen::Vector3d(7e6 + i, 1e5 * i, 2e5);
    ray.direction = Eigen::Vector3d(1, 0.1 * i, 0).normalized();
    r.rays.push_back(ray);
    r.time_s.push_back(8.5 * i);
  }
  r.collinearity = CollinearityResult{Eigen::Vector3d(1, 2, 3), 3, 0.5};
  r.sines = SinesResult{Eigen::Vector3d(4, 5, 6), 1, 2, 2};
  OptimalResult o;
  o.position_m = Eigen::Vector3d(7, 8, 9);
  o.covariance_m2 << 4, 1, 0, 1, 9, 2, 0, 2, 16;
  o.shared_rotation_rad = Eigen::Vector3d(1e-5, -2e-5, 3e-4);
  o.rejected_rays = {2};
  o.whitened_residuals = {0.5, 1.5, 9.0};
  o.chi2 = 2.5;
  r.optimal = o;
  r.truth_m = Eigen::Vector3d(7.5, 8.5, 9.5);
  const TargetReport back = ParseTargetReport(TargetReportToJson(r), "t.json");
  EXPECT_EQ(back.observations, "obs.json");
  ASSERT_EQ(back.rays.size(), 3u);
  EXPECT_EQ(back.rays[2].camera_position_m, r.rays[2].camera_position_m);
  EXPECT_EQ(back.rays[1].direction, r.rays[1].direction);
  EXPECT_EQ(back.time_s, r.time_s);
  ASSERT_TRUE(back.collinearity && back.sines && back.optimal && back.truth_m);
  EXPECT_EQ(back.collinearity->rays_used, 3);
  EXPECT_EQ(back.sines->pairs_degenerate, 2);
  EXPECT_EQ(back.optimal->covariance_m2, o.covariance_m2);
  EXPECT_NEAR((back.optimal->shared_rotation_rad - o.shared_rotation_rad).norm(), 0.0, 1e-18);
  EXPECT_EQ(back.optimal->rejected_rays, o.rejected_rays);
  EXPECT_EQ(back.optimal->whitened_residuals, o.whitened_residuals);
  EXPECT_EQ(*back.truth_m, *r.truth_m);
  // A report of one method reads back with the others absent.
  r.sines.reset();
  r.optimal.reset();
  const TargetReport one = ParseTargetReport(TargetReportToJson(r), "t.json");
  EXPECT_TRUE(one.collinearity && !one.sines && !one.optimal);
}

TEST(ImageFileIo, OnlyPngAndTiffReachADecoder) {
  // The fuzzer's finding: bytes OpenCV gave to its DICOM reader, which aborted.
  std::ifstream in(std::string(LIMBUS_SOURCE_DIR) + "/tests/fuzz/corpus/image/regression-dicom-abort.bin",
                   std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4u);
  bytes.erase(bytes.begin(), bytes.begin() + 4);  // the harness's parameter bytes
  EXPECT_NE(ErrorOf([&] { DecodeGreyImage(bytes, "x.dcm"); }).find("x.dcm: not a PNG or TIFF file"), std::string::npos);
  // A real PNG still decodes.
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(16, 16, CV_16U, cv::Scalar(1000)), png);
  EXPECT_EQ(DecodeGreyImage(png, "ok.png").depth(), CV_16U);
}

}  // namespace
}  // namespace limbus

namespace limbus {
namespace {

// The verdict an analyst reads first (issue 40), from the statuses, the
// quality and the INR shift: east = -pitch, north = -roll (conventions.h).
TEST(ReportIo, TheVerdictSaysWhatWasMeasuredAndWhereTheEarthLies) {
  DiskReportSummary s;
  s.status = {"estimated", "estimated", "prior", "prior", "prior", "prior"};
  s.inr_east = {-0.58, 0.05, -1.74, -48.5};
  s.inr_north = {0.35, 0.11, 1.05, 29.3};
  EXPECT_EQ(VerdictLine(s),
            "VERDICT: MEASURED (pitch, roll): the Earth lies 0.35 +- 0.11 px (1.05 km) north and 0.58 +- 0.05 px "
            "(1.74 km) west of the nominal navigation at the sub-satellite point");
  s.status[1] = "prior";  // the roll not measured: only the east-west shift is said
  EXPECT_EQ(VerdictLine(s),
            "VERDICT: PARTLY MEASURED (pitch): the Earth lies 0.58 +- 0.05 px (1.74 km) west of the nominal "
            "navigation at the sub-satellite point");
  EXPECT_TRUE(ShiftMeasured(s));
  s.status[0] = "prior";
  s.edge = "masked";
  EXPECT_EQ(VerdictLine(s).rfind("VERDICT: NOT MEASURED: the edge is the provider's mask", 0), 0u) << VerdictLine(s);
  EXPECT_FALSE(ShiftMeasured(s));
  s.quality_ok = false;
  s.quality_errors = {"the disk is 40 % larger than the reference"};
  EXPECT_EQ(VerdictLine(s), "VERDICT: IMPLAUSIBLE: the disk is 40 % larger than the reference");
}

}  // namespace
}  // namespace limbus
