// The limbus program as a user runs it: exit status and what it prints.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/wait.h>

#include "abi_disk_file.h"
#include "bad_metadata.h"
#include "cli_util.h"
#include "limbus/io/metadata.h"
#include "limbus/version.h"
#include "test_util.h"

namespace limbus {
namespace {

std::string Sample(const std::string& name) { return test::ResourcePath("meta/" + name).string(); }

TEST(Cli, VersionNamesEveryLibrary) {
  const RunResult r = RunLimbus("--version");
  EXPECT_EQ(r.exit_status, 0);
  for (const char* lib : {"limbus 0.", "VTK 9.1", "OpenCV 4.6", "Eigen 3.4", "Ceres 2.1", "GeographicLib 2.1"})
    EXPECT_NE(r.output.find(lib), std::string::npos) << lib << " missing from:\n" << r.output;
  // The instruction set: the tests' build is the portable one (LIMBUS_ARCH empty) unless configured otherwise.
  EXPECT_NE(r.output.find("built for " + InstructionSet()), std::string::npos) << r.output;
}

TEST(Cli, GeoLonLatToPixelAndBack) {
  const RunResult r = RunLimbus("geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --lonlat 10,45 --json");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_TRUE(j["visible"].get<bool>());
  const double col = j["column"], line = j["line"];
  // CFAC < 0: east is a smaller column; LFAC < 0: north is a larger line.
  EXPECT_LT(col, 1856.0);
  EXPECT_GT(line, 1856.0);
  char pixel[128];
  std::snprintf(pixel, sizeof pixel, "%.9f,%.9f", col, line);
  const RunResult back =
      RunLimbus("geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --pixel " + pixel + " --json");
  ASSERT_EQ(back.exit_status, 0) << back.output;
  const auto k = nlohmann::json::parse(back.output);
  EXPECT_NEAR(k["lon_deg"].get<double>(), 10.0, 1e-8);
  EXPECT_NEAR(k["lat_deg"].get<double>(), 45.0, 1e-8);
}

TEST(Cli, GeoSaysNotVisibleAndOffDisk) {
  const RunResult hidden = RunLimbus("geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --lonlat 180,0");
  EXPECT_EQ(hidden.exit_status, 0);
  EXPECT_NE(hidden.output.find("not visible"), std::string::npos) << hidden.output;
  const RunResult space = RunLimbus("geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --pixel 5,5 --json");
  EXPECT_EQ(space.exit_status, 0);
  EXPECT_FALSE(nlohmann::json::parse(space.output)["on_disk"].get<bool>());
  const RunResult negative = RunLimbus("geo --meta " + Sample("goes_abi_fulldisk.json") + " --lonlat=-75.2,-10");
  EXPECT_EQ(negative.exit_status, 0) << negative.output;
  EXPECT_NE(negative.output.find("column 2711.5"), std::string::npos) << negative.output;
}

TEST(Cli, BadArgumentsGiveAMessageAndExitStatus2) {
  for (const std::string& args : std::vector<std::string>{
           "geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --lonlat 10",
           "geo --meta " + Sample("seviri_fulldisk_0deg.json") + " --lonlat 10,95",
           "geo --meta " + Sample("seviri_fulldisk_0deg.json"), "geo --meta /nonexistent/meta.json --pixel 1,1"}) {
    const RunResult r = RunLimbus(args);
    EXPECT_NE(r.exit_status, 0) << args;
    EXPECT_NE(r.output.find("error"), std::string::npos) << args << "\n" << r.output;
  }
}

TEST(Cli, EachBadMetadataFileGivesAClearMessageAndNonZeroExit) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_cli_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const auto& c : test::BadMetadataCases()) {
    const auto path = dir / (c.name + ".json");
    std::ofstream(path) << c.make(test::SampleJson());
    const RunResult r = RunLimbus("geo --meta " + path.string() + " --pixel 100,100");
    EXPECT_EQ(r.exit_status, 2) << c.name << "\n" << r.output;
    EXPECT_NE(r.output.find(path.string()), std::string::npos) << c.name << "\n" << r.output;
    for (const auto& part : c.message_parts)
      EXPECT_NE(r.output.find(part), std::string::npos) << c.name << "\n" << r.output;
  }
  std::filesystem::remove_all(dir);
}

TEST(Cli, SimulateDiskWritesImageMetadataAndTruthWithOverrides) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_sim_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A small scenario next to the outputs, pointing at the sample metadata by absolute path.
  const std::string scenario = (dir / "small_scenario.json").string();
  std::ofstream(scenario) << FrameScenarioJson(300, 900, R"("noise": {"impulse_share": 0.01})");
  const std::string image = (dir / "disk.png").string(), meta = (dir / "disk.meta.json").string(),
                    truth = (dir / "disk.truth.json").string();
  const RunResult r = RunLimbus("simulate-disk --scenario " + scenario + " --image " + image + " --meta " + meta +
                                " --truth " + truth + " --roll-arcsec 30 --pitch-arcsec=-20 --yaw-arcsec 5 " +
                                "--altitude-error-m 1500 --seed 9 --utc 2024-03-20T18:00:00Z");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::file_size(image) > 1000);
  const auto t = nlohmann::json::parse(std::ifstream(truth));
  EXPECT_DOUBLE_EQ(t["corrections"]["roll_arcsec"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(t["corrections"]["pitch_arcsec"].get<double>(), -20.0);
  EXPECT_DOUBLE_EQ(t["corrections"]["altitude_m"].get<double>(), 1500.0);
  EXPECT_EQ(t["impulse_pixels"].get<long long>(), 900);
  // The nominal metadata keeps the nominal state: no errors leak into it.
  const ImageMetadata m = LoadImageMetadata(meta);
  EXPECT_EQ(m.satellite.attitude.roll_rad, 0.0);
  EXPECT_EQ(m.utc.ToIso8601(), "2024-03-20T18:00:00Z");
  EXPECT_NEAR(m.satellite.distance_m(), 42164000.0, 1e-6);
  // Bad input: exit status 2 and a message naming the problem.
  const RunResult bad = RunLimbus("simulate-disk --scenario " + scenario + " --image " + image + " --meta " + meta +
                                  " --truth " + truth + " --roll-arcsec 99999");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.output.find("--roll-arcsec"), std::string::npos) << bad.output;
  const RunResult bad_ext = RunLimbus("simulate-disk --scenario " + scenario + " --image " + (dir / "x.jpg").string() +
                                      " --meta " + meta + " --truth " + truth);
  EXPECT_EQ(bad_ext.exit_status, 2);
  EXPECT_NE(bad_ext.output.find("unsupported image type"), std::string::npos) << bad_ext.output;
  std::filesystem::remove_all(dir);
}

TEST(Cli, DiskWritesAReportAndPointsAndExitsThreeWhenItCannot) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_disk_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string scenario = (dir / "s_scenario.json").string();
  std::ofstream(scenario) << FrameScenarioJson(400, 1100, R"("truth": {"roll_arcsec": 50, "pitch_arcsec": -80})");
  const std::string image = (dir / "d.png").string(), meta = (dir / "d.meta.json").string(),
                    truth = (dir / "t.json").string();
  ASSERT_EQ(
      RunLimbus("simulate-disk --scenario " + scenario + " --image " + image + " --meta " + meta + " --truth " + truth)
          .exit_status,
      0);
  const std::string report = (dir / "r.json").string(), points = (dir / "p.csv").string();
  const RunResult r = RunLimbus("disk " + image + " --meta " + meta + " --report " + report + " --points " + points +
                                " --fit known-ratio");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(report));
  for (const char* key : {"fitted_ellipse_aux", "reference_ellipse_aux", "fitted_ellipse_image",
                          "reference_ellipse_image", "corrections", "points", "polynomial", "time_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["fit"]["method"], "known-ratio");
  EXPECT_NEAR(j["corrections"]["roll_arcsec"].get<double>(), 50.0, 2.0);
  EXPECT_NEAR(j["corrections"]["pitch_arcsec"].get<double>(), -80.0, 2.0);
  std::ifstream csv(points);
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "column,line,aux_x_m,aux_y_m,flag,residual_m");
  long long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, j["points"]["found"].get<long long>());
  // The QA screenshot with no display: the app starts its own Xvfb.
  const std::string shot = (dir / "qa.png").string();
  const RunResult qa =
      RunLimbus("view " + report + " --screenshot " + shot + " --size 400x300", /*without_display=*/true);
  ASSERT_EQ(qa.exit_status, 0) << qa.output;
  const cv::Mat png = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_EQ(png.cols, 400);
  ASSERT_EQ(png.rows, 300);
  // Not blank: the grey disk and the coloured overlays are there.
  long long yellow = 0, green = 0, grey = 0;
  for (int n = 0; n < png.rows; ++n)
    for (int m = 0; m < png.cols; ++m) {
      const cv::Vec3b c = png.at<cv::Vec3b>(n, m);  // BGR
      yellow += c[2] > 200 && c[1] > 180 && c[0] < 80;
      green += c[1] > 180 && c[2] < 120 && c[0] < 120;
      grey += std::abs(c[0] - c[1]) < 8 && std::abs(c[1] - c[2]) < 8 && c[1] > 60 && c[1] < 250;
    }
  EXPECT_GT(grey, 20000);  // the disk
  EXPECT_GT(green, 200);   // kept edge points
  EXPECT_GT(yellow, 50);   // the fitted ellipse and legend text
  // The built-in analyses print their lines; a plugin's overlay is added by name.
  EXPECT_NE(qa.output.find("coverage: kept points in "), std::string::npos) << qa.output;
  EXPECT_NE(qa.output.find("whiskers: residual x"), std::string::npos) << qa.output;
  const RunResult with_plugin = RunLimbus("view " + report + " --screenshot " + shot +
                                              " --size 400x300 --overlay example.quadrant-rms --no-default-overlays",
                                          /*without_display=*/true);
  ASSERT_EQ(with_plugin.exit_status, 0) << with_plugin.output;
  EXPECT_NE(with_plugin.output.find("example: north quadrant"), std::string::npos) << with_plugin.output;
  EXPECT_EQ(with_plugin.output.find("coverage:"), std::string::npos) << with_plugin.output;
  const RunResult unknown = RunLimbus("view " + report + " --screenshot " + shot + " --overlay no.such", true);
  EXPECT_EQ(unknown.exit_status, 2);
  EXPECT_NE(unknown.output.find("no loaded plugin provides \"no.such\""), std::string::npos) << unknown.output;
  // A bad size is a usage error.
  EXPECT_EQ(RunLimbus("view " + report + " --screenshot " + shot + " --size 10x10").exit_status, 2);

  // A blank image the method cannot handle: exit status 3 and the reason.
  const std::string blank = (dir / "blank.png").string();
  ASSERT_TRUE(cv::imwrite(blank, cv::Mat(400, 400, CV_8U, cv::Scalar(3))));
  const RunResult no_disk = RunLimbus("disk " + blank + " --meta " + meta + " --report " + report);
  EXPECT_EQ(no_disk.exit_status, 3) << no_disk.output;
  EXPECT_NE(no_disk.output.find("no disk found"), std::string::npos) << no_disk.output;
  // Bad input: exit status 2.
  EXPECT_EQ(RunLimbus("disk " + (dir / "missing.png").string() + " --meta " + meta + " --report " + report).exit_status,
            2);
  EXPECT_EQ(RunLimbus("disk " + image + " --meta " + meta + " --report " + report + " --fit best").exit_status, 2);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

// Issue 11: on a GOES-R netCDF (an ABI-like full disk on a quarter of the 2 km
// grid, rendered by the simulator in the file's navigation) limbus disk reads
// only the limb band's chunks, and gives the report it gives when made to read
// the whole file (a QA view needs it whole). When the file's navigation is 0.5
// deg off the rendered disk the band misses the limb: the image is read whole
// again and the note says why.
TEST(Cli, DiskReadsANetcdfsLimbBandAloneAndTheWholeFileWhenTheBandMissesTheLimb) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / "limbus_cli_band";
  fs::remove_all(dir);
  fs::create_directories(dir);
  test::Grid g = test::QuarterFullDiskGrid();
  cv::Mat pixels;
  const std::string file = test::WriteSimulatedAbiDisk("cli_disk", &g, &pixels, dir).string();
  const auto corrections = [](const std::string& report) {
    std::ifstream in(report);
    return nlohmann::json::parse(in)["corrections"];
  };
  const std::string band_report = (dir / "band.json").string(), whole_report = (dir / "whole.json").string();
  // The limb alone: the landmarks (the default for a product) need the whole image.
  const RunResult band = RunLimbus("disk " + file + " --measure limb --report " + band_report);
  ASSERT_EQ(band.exit_status, 0) << band.output;
  EXPECT_NE(band.output.find("read only the wanted pixels' chunks"), std::string::npos) << band.output;
  const RunResult whole = RunLimbus(
      "disk " + file + " --measure limb --report " + whole_report + " --screenshot " + (dir / "whole.png").string(),
      true);
  ASSERT_EQ(whole.exit_status, 0) << whole.output;
  EXPECT_EQ(whole.output.find("read only the wanted pixels' chunks"), std::string::npos) << whole.output;
  EXPECT_EQ(corrections(band_report), corrections(whole_report));

  g.x_offset += RadFromDeg(0.5);  // the navigation now puts the disk 39 px off where it was drawn
  const std::string off = test::WriteAbiFile("cli_off", g, dir).string();
  const RunResult missed = RunLimbus("disk " + off + " --measure limb --report " + (dir / "off.json").string());
  EXPECT_TRUE(missed.exit_status == 0 || missed.exit_status == 3) << missed.output;
  EXPECT_NE(missed.output.find("read the whole image: the limb band read first did not do"), std::string::npos)
      << missed.output;
}

TEST(Cli, PluginsListsWhatIsLoadedAndEachRejection) {
  const RunResult r = RunLimbus("plugins", false, std::string("LIMBUS_PLUGIN_PATH=") + TEST_PLUGIN_DIR);
  ASSERT_EQ(r.exit_status, 0) << r.output;
  for (const char* text :
       {"limbus.builtin 1 (ABI 1) (built in): limbus.residual-whiskers [overlay], limbus.limb-coverage [analysis]",
        "example 1.0 (ABI 1) ", "test 0 (ABI 1) ",
        "limbus_test_abi_mismatch.so: ABI version mismatch: expected 1, found 2",
        "limbus_test_missing_symbol.so: missing symbol limbus_plugin_entry", "not_a_library.so: cannot load: "})
    EXPECT_NE(r.output.find(text), std::string::npos) << text << " missing from:\n" << r.output;
  // A missing directory in the path is not an error.
  EXPECT_EQ(RunLimbus("plugins", false, "LIMBUS_PLUGIN_PATH=/nonexistent:").exit_status, 0);
}

// Baseline images, rendered headless (the app starts Xvfb) and compared as
// the count of pixels whose largest channel difference exceeds 30 of 255.
// Threshold 250 pixels, measured (512 x 512 disk view): the same render
// repeated, and with llvmpipe forced to 128-bit vectors
// (LP_NATIVE_VECTOR_WIDTH=128, as on an older CPU), differ in 0 pixels (the
// target view too); moving the fitted ellipse by 0.25 px changes 2290, by
// 1 px 4986; Mesa's other rasteriser (GALLIUM_DRIVER=softpipe) 2788. So 250 is 10x below the
// smallest change worth catching and far above the noise seen; the
// baselines belong to Debian 12's Mesa llvmpipe. Regenerate them with
// LIMBUS_UPDATE_BASELINES=1 and look at them before committing.
struct PixelDiff {
  long long differing = -1;  // -1: the sizes differ or an image is missing
};
PixelDiff ComparePng(const std::string& a_path, const std::string& b_path) {
  const cv::Mat a = cv::imread(a_path, cv::IMREAD_COLOR), b = cv::imread(b_path, cv::IMREAD_COLOR);
  PixelDiff d;
  if (a.empty() || b.empty() || a.size() != b.size()) return d;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat worst = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  d.differing = cv::countNonZero(worst > 30);
  return d;
}
constexpr long long kBaselineThresholdPx = 250;

TEST(RenderBaseline, DiskAndTargetScenesMatchTheirBaselines) {
  const auto data = test::SourceDir() / "tests" / "data" / "baselines";
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_baseline_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const bool update = std::getenv("LIMBUS_UPDATE_BASELINES") != nullptr;
  struct Case {
    const char *report, *size, *baseline;
  };
  // A square simulated disk, the 10:1 Himawari strip and the 4:1 Meteosat band
  // (reports of the real files in tests/data/realdata, written from this folder
  // so their relative paths resolve), and the target view.
  for (const Case& c :
       {Case{"disk_report.json", "512x512", "disk_view.png"}, Case{"strip_report.json", "1600x600", "strip_view.png"},
        Case{"band_report.json", "1600x600", "band_view.png"},
        Case{"target_report.json", "800x400", "target_view.png"}}) {
    const std::string out = (dir / c.baseline).string(), layout = out + ".layout.json";
    const RunResult r = RunLimbus(
        "view " + (data / c.report).string() + " --screenshot " + out + " --size " + c.size + " --layout " + layout,
        /*without_display=*/true);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    // Issue 12: nothing is drawn over the image.
    const auto l = nlohmann::json::parse(std::ifstream(layout));
    std::map<std::string, std::array<int, 4>> rects;
    for (const auto& v : l["viewports"]) rects[v["name"]] = v["rect"].get<std::array<int, 4>>();
    if (std::string(c.report) != "target_report.json") {
      ASSERT_TRUE(rects.count("image")) << l.dump();
      const auto im = rects["image"];
      for (const auto& [name, q] : rects) {
        if (name == "image") continue;
        EXPECT_FALSE(q[0] < im[2] && im[0] < q[2] && q[1] < im[3] && im[1] < q[3])
            << c.report << ": " << name << " overlaps the image";
      }
    }
    if (update) {
      std::filesystem::copy_file(out, data / c.baseline, std::filesystem::copy_options::overwrite_existing);
      continue;
    }
    const PixelDiff d = ComparePng(out, (data / c.baseline).string());
    EXPECT_GE(d.differing, 0) << c.baseline << ": missing or of another size";
    EXPECT_LE(d.differing, kBaselineThresholdPx) << c.baseline << ": " << d.differing << " pixels differ; see " << out;
  }
  // The comparison can fail: the fitted ellipse moved by a quarter pixel.
  nlohmann::json report = nlohmann::json::parse(std::ifstream(data / "disk_report.json"));
  report["fitted_ellipse_image"]["centre_px"][0] = report["fitted_ellipse_image"]["centre_px"][0].get<double>() + 0.25;
  report["image"] = (data / "disk_input.png").string();
  report["points_file"] = (data / "disk_points.csv").string();
  const std::string moved = (dir / "moved.json").string(), moved_png = (dir / "moved.png").string();
  std::ofstream(moved) << report.dump();
  ASSERT_EQ(RunLimbus("view " + moved + " --screenshot " + moved_png + " --size 512x512", true).exit_status, 0);
  if (!update) {
    const PixelDiff d = ComparePng(moved_png, (data / "disk_view.png").string());
    EXPECT_GT(d.differing, kBaselineThresholdPx) << "a 0.25 px shift of the fitted ellipse went unnoticed";
    std::cout << "0.25 px shift of the fitted ellipse: " << d.differing << " pixels differ (threshold "
              << kBaselineThresholdPx << ")\n";
  }
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

// Issue 12: what cannot be drawn is said, in the view and on stderr, and the
// rest is drawn: a report without its points file, a points file of another
// image, an image that cannot be found.
TEST(Cli, ViewSaysWhatIsMissingAndDrawsTheRest) {
  const auto data = test::SourceDir() / "tests" / "data" / "baselines";
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_view_missing_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const nlohmann::json base = nlohmann::json::parse(std::ifstream(data / "disk_report.json"));
  struct Case {
    std::string name, expected;
    std::function<void(nlohmann::json&)> change;
  };
  const Case cases[] = {
      {"nopoints", "no points file: the report was written without --points", [](auto& r) { r.erase("points_file"); }},
      {"otherpoints", "not this report's points?",
       [&](auto& r) { r["points_file"] = (data / "strip_points.csv").string(); }},
      {"noimage", "the image cannot be read", [](auto& r) { r["image"] = "/nonexistent/limbus.png"; }},
      // Issue 39, U8: a points file deleted since, or one that is no points file, is said; the rest is drawn.
      {"deletedpoints", "the points file cannot be read",
       [](auto& r) { r["points_file"] = "/nonexistent/limbus_points.csv"; }},
      {"dotpoints", "the points file cannot be read", [](auto& r) { r["points_file"] = "."; }},
      {"nochips", "the chips file cannot be read", [](auto& r) {
         r["landmarks"] = {{"chips_file", "/nonexistent/limbus_chips.csv"}};
       }}};
  for (const Case& c : cases) {
    nlohmann::json r = base;
    r["image"] = (data / "disk_input.png").string();
    r["points_file"] = (data / "disk_points.csv").string();
    c.change(r);
    const std::string report = (dir / (c.name + ".json")).string(), png = (dir / (c.name + ".png")).string();
    std::ofstream(report) << r.dump();
    const RunResult v = RunLimbus("view " + report + " --screenshot " + png + " --size 400x400", true);
    EXPECT_EQ(v.exit_status, 0) << c.name << ": " << v.output;
    EXPECT_NE(v.output.find(c.expected), std::string::npos) << c.name << ": " << v.output;
    EXPECT_TRUE(std::filesystem::exists(png)) << c.name;
  }
}

// `limbus view DIR` of a day of reports: the series screenshot, its layout,
// and the weighted means printed (24 reports edited from the baseline report:
// pitch 10" + hour with sigma 2", so the mean is 21.5" +- 2/sqrt(24)").
TEST(Cli, ViewOfAFolderOfReportsDrawsTheDayAndPrintsItsMeans) {
  const auto data = test::SourceDir() / "tests" / "data" / "baselines";
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_view_series_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "day");
  nlohmann::json base = nlohmann::json::parse(std::ifstream(data / "disk_report.json"));
  for (int hour = 0; hour < 24; ++hour) {
    nlohmann::json r = base;
    char utc[32], name[32];
    std::snprintf(utc, sizeof utc, "2024-06-12T%02d:15:00Z", hour);
    std::snprintf(name, sizeof name, "r%02d.json", hour);
    r["image_utc"] = utc;
    r["corrections"]["pitch_arcsec"] = 10.0 + hour;
    r["uncertainty"]["pitch_arcsec"] = 2.0;
    r["status"]["pitch_arcsec"] = "estimated";
    std::ofstream(dir / "day" / name) << r.dump();
  }
  const std::string png = (dir / "day.png").string(), layout = (dir / "day.layout.json").string();
  const RunResult v = RunLimbus(
      "view " + (dir / "day").string() + " --screenshot " + png + " --layout " + layout + " --size 900x900", true);
  ASSERT_EQ(v.exit_status, 0) << v.output;
  EXPECT_NE(v.output.find("24 reports, 2024-06-12T00:15:00"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("pitch (arcsec): weighted mean 21.5 +- 0.41 over 24 estimated"), std::string::npos)
      << v.output;
  EXPECT_TRUE(std::filesystem::exists(png));
  const auto l = nlohmann::json::parse(std::ifstream(layout));
  EXPECT_EQ(l["viewports"].size(), 6u);  // five charts and the text
}

std::string FileText(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Issue 42: `batch --channel` keeps one channel's HRIT segments of a folder,
// and an image given in a manifest has the id it has in a folder, so that a
// run resumes the other's.
TEST(Cli, BatchChannelAndOneIdHoweverTheImageIsGiven) {
  const auto real = test::SourceDir() / "tests" / "data" / "realdata";
  const auto dir = test::FreshDir("limbus_bchan_");
  const RunResult ir =
      RunLimbus("batch " + real.string() + " --channel IR_108 --measure limb --out " + (dir / "ir").string());
  EXPECT_EQ(ir.exit_status, 0) << ir.output;
  EXPECT_NE(ir.output.find("1 images: 1 done"), std::string::npos) << ir.output;  // the Meteosat-9 pair alone
  // Platform, channel, instrument and the slot the segments' names file them under (14:00; mid-scan is 14:06).
  EXPECT_NE(FileText(dir / "ir" / "summary.csv").find(",Meteosat-9 (MSG2),IR_108,SEVIRI,2010-10-11T14:00:00Z,"),
            std::string::npos)
      << FileText(dir / "ir" / "summary.csv");
  const std::string b11 = (real / "IMG_DK01B11_202009201110_010.hrit.bz2").string();
  const RunResult folder = RunLimbus("batch " + b11 + " --measure limb --out " + (dir / "b").string());
  EXPECT_EQ(folder.exit_status, 0) << folder.output;
  std::ofstream(dir / "list.txt") << b11 << "  # the same image, in a manifest\n";
  const RunResult manifest =
      RunLimbus("batch " + (dir / "list.txt").string() + " --measure limb --out " + (dir / "b").string());
  EXPECT_NE(manifest.output.find("1 already done"), std::string::npos) << manifest.output;
  std::filesystem::remove_all(dir);
}

// Two images measured by their coasts at once (the Meteosat-11 06:00 VIS006
// and HRV segments, --threads 2): every netCDF and GMT call runs on one thread
// (io/netcdf_thread.h). Before, libnetcdf (not thread-safe) was entered from
// both workers, and HDF5 printed 66 "HDF5-DIAG: Error detected" stacks for the
// attributes libnetcdf probes, from the thread it had not been quietened on.
TEST(Cli, BatchOfTwoLandmarkImagesOnTwoThreadsPrintsNoHdf5Diagnostics) {
  const auto real = test::SourceDir() / "tests" / "data" / "realdata";
  const auto dir = test::FreshDir("limbus_bnc_");
  std::ofstream list(dir / "list.txt");
  for (const char* channel : {"VIS006___-000004", "HRV______-000012"})
    list << (real / ("H-000-MSG4__-MSG4________-" + std::string(channel) + "___-202105260600-__")).string() << " "
         << (real / "H-000-MSG4__-MSG4________-_________-PRO______-202105260600-__").string() << " "
         << (real / "H-000-MSG4__-MSG4________-_________-EPI______-202105260600-__").string() << "\n";
  list.close();
  const RunResult r =
      RunLimbus("batch " + (dir / "list.txt").string() + " --threads 2 --out " + (dir / "out").string());
  EXPECT_NE(r.output.find("2 images: 2 done"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << r.output.substr(0, 2000);
  std::filesystem::remove_all(dir);
}

// Issue 13: `limbus batch` over the real files (nine images: four
// geo-referenced, the Meteosat-11 HRV window with its east limb among them;
// five failing with their reasons: the wavelet-compressed one, the
// Meteosat-11 and Himawari night images, the Meteosat-9 HRV window inside the disk).
// Resumable: a second run redoes nothing and writes the same summary. Sharded:
// 1/3, 2/3, 3/3 cover every image once and their merge is the single run's.
TEST(Cli, BatchIsResumableShardableAndMergesToTheSingleRun) {
  const auto real = test::SourceDir() / "tests" / "data" / "realdata";
  const auto dir = test::FreshDir("limbus_batch_");
  const std::string all = (dir / "all").string();
  const RunResult first = RunLimbus("batch " + real.string() + " --out " + all + " --threads 2");
  EXPECT_EQ(first.exit_status, 3) << first.output;  // some images failed
  EXPECT_NE(first.output.find("9 images: 4 done, 0 already done, 0 implausible, 5 failed"), std::string::npos)
      << first.output;
  const std::string summary = FileText(dir / "all" / "summary.csv");
  for (const char* text :
       {"IMG_DK01B11_202009201110,ok,,JMA (Himawari/MTSAT) at 140.70E,B11,AHI,2020-09-20T11:10:00Z,2020-09-20T11:19:",
        ",failed,", "xRITDecompress", "night", ",Meteosat-9 (MSG2),IR_108,",
        ",inr_east_px,sigma_inr_east_px,inr_east_km,inr_east_urad,inr_north_px,"})
    EXPECT_NE(summary.find(text), std::string::npos) << text << " not in\n" << summary;
  // Issue 42: every row as wide as the header (a failed one too); one group per platform and channel, each
  // mean over at least one estimate or none (null), never one over zero images.
  std::istringstream rows(summary);
  std::string header, row;
  std::getline(rows, header);
  const auto fields = [](const std::string& line) {
    int n = 1;
    bool quoted = false;
    for (char c : line) quoted = c == '"' ? !quoted : quoted, n += (c == ',' && !quoted);
    return n;
  };
  while (std::getline(rows, row)) EXPECT_EQ(fields(row), fields(header)) << row;
  const auto json = nlohmann::json::parse(std::ifstream(dir / "all" / "summary.json"));
  std::set<std::pair<std::string, std::string>> keys;
  std::size_t grouped = 0;
  for (const auto& g : json["groups"]) {
    EXPECT_TRUE(keys.insert({g["platform"].get<std::string>(), g["channel"].get<std::string>()}).second) << g.dump();
    grouped += g["reports"].get<std::size_t>();
    for (auto m = g["means"].begin(); m != g["means"].end(); ++m)
      EXPECT_TRUE(m->is_null() || (*m)["n"].get<int>() >= 1) << m.key();
  }
  EXPECT_EQ(grouped, json["reports"].get<std::size_t>());
  EXPECT_GE(keys.size(), 3u);  // Himawari-8 B11, Meteosat-9 IR_108, Meteosat-11 HRV at least
  const RunResult again = RunLimbus("batch " + real.string() + " --out " + all + " --threads 1");
  EXPECT_NE(again.output.find("4 already done"), std::string::npos) << again.output;
  EXPECT_EQ(FileText(dir / "all" / "summary.csv"), summary);
  std::string merge_dirs;
  std::set<std::string> seen;
  for (int k = 1; k <= 3; ++k) {
    const auto shard = dir / ("shard" + std::to_string(k));
    RunLimbus("batch " + real.string() + " --out " + shard.string() + " --shard " + std::to_string(k) + "/3");
    for (const auto& e : std::filesystem::directory_iterator(shard)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("summary", 0) == 0) continue;
      EXPECT_TRUE(seen.insert(name).second) << name << " in two shards";
    }
    merge_dirs += " " + shard.string();
  }
  EXPECT_EQ(seen.size(), 9u);  // 4 reports and 5 failure notes: every image once
  const RunResult merged = RunLimbus("batch --merge" + merge_dirs + " --out " + (dir / "merged").string());
  ASSERT_EQ(merged.exit_status, 3) << merged.output;  // as the single run: some images failed
  EXPECT_EQ(FileText(dir / "merged" / "summary.csv"), summary);
  // A merge of an incomplete set of shards is refused, naming what is missing.
  const RunResult two = RunLimbus("batch --merge " + (dir / "shard1").string() + " " + (dir / "shard3").string() +
                                  " --out " + (dir / "bad").string());
  EXPECT_EQ(two.exit_status, 2) << two.output;
  EXPECT_NE(two.output.find("shard 2/3 is missing"), std::string::npos) << two.output;
  {  // a hand-edited shard record is named
    const auto path = dir / "shard3" / "summary.json";
    auto j = nlohmann::json::parse(std::ifstream(path));
    j["shard"]["n"] = "three";
    std::ofstream(path) << j.dump();
    const RunResult edited = RunLimbus("batch --merge" + merge_dirs + " --out " + (dir / "bad").string());
    EXPECT_EQ(edited.exit_status, 2) << edited.output;
    EXPECT_NE(edited.output.find("field 'shard.n': expected a whole number"), std::string::npos) << edited.output;
  }
  // Issue 39, U5: a folder that does not exist, or a file, is said as such (not "the run did not finish").
  const RunResult none = RunLimbus("batch --merge " + (dir / "nowhere").string() + " --out " + (dir / "m2").string());
  EXPECT_EQ(none.exit_status, 2) << none.output;
  EXPECT_NE(none.output.find("nowhere: no such folder to merge"), std::string::npos) << none.output;
  const RunResult file =
      RunLimbus("batch --merge " + (dir / "all" / "summary.csv").string() + " --out " + (dir / "m3").string());
  EXPECT_EQ(file.exit_status, 2) << file.output;
  EXPECT_NE(file.output.find("a file, not the output folder of a batch run"), std::string::npos) << file.output;
  std::filesystem::remove(dir / "shard2" / "summary.json");  // as a shard killed before it finished
  const RunResult killed = RunLimbus("batch --merge" + merge_dirs + " --out " + (dir / "bad").string());
  EXPECT_EQ(killed.exit_status, 2) << killed.output;
  EXPECT_NE(killed.output.find("shard2: no summary.json"), std::string::npos) << killed.output;
}

namespace {

// Each image's truth (its .truth.json's corrections) beside the batch
// summary's value, sigma and status: the normalised errors of the estimated ones.
struct DayScore {
  std::map<std::string, std::vector<double>> z;  // per correction name
  int done = 0, failed = 0;
  std::vector<std::string> reasons;
};

DayScore ScoreDay(const std::filesystem::path& day, const std::filesystem::path& out) {
  DayScore score;
  const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  for (const auto& im : summary["images"]) {
    if (im["status"] != "ok") {
      ++score.failed;
      score.reasons.push_back(im["reason"].get<std::string>());
      continue;
    }
    ++score.done;
    const std::string id = im["id"].get<std::string>();  // day-NNN.png
    const auto truth = nlohmann::json::parse(std::ifstream(day / (id.substr(0, id.size() - 4) + ".truth.json")));
    for (const char* name : {"pitch_arcsec", "roll_arcsec", "yaw_arcsec", "altitude_m", "scale_epsilon"}) {
      if (im[name]["status"] != "estimated") continue;
      const double err = im[name]["value"].get<double>() - truth["corrections"][name].get<double>();
      score.z[name].push_back(err / im[name]["sigma"].get<double>());
    }
  }
  return score;
}

double RmsOf(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

// A simulated infrared day (12 images 2 h apart at half SEVIRI resolution)
// with a drift of every correction: each estimated correction against its
// image's truth and the day's epsilon mean against the truth's mean.
// Bounds: no estimate more than 5 of its sigmas off (a confident wrong number),
// the RMS normalised error under 2 (a sigma understated by half would show),
// the daily mean within 3 of its sigmas. Figures in docs/guide.md (A simulated day).
TEST(Cli, ASimulatedDayScoresAgainstEachImagesTruth) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_day_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string scenario = (dir / "day.json").string();
  std::filesystem::create_directories(dir);
  std::ofstream(scenario) << R"({"format": "limbus-disk-scenario", "version": 1,
 "metadata": {"format": "limbus-image-metadata", "version": 1,
   "image": {"width_px": 1856, "height_px": 1856, "band": "infrared", "utc": "2024-03-20T00:00:00Z"},
   "sensor": {"model": "cgms_geos", "sweep": "y", "coff": 928, "loff": 928, "cfac": -6821168.5, "lfac": -6821168.5},
   "satellite": {"subsatellite_lon_deg": 0.0, "distance_m": 42164000.0}},
 "truth": {"roll_arcsec": 40.0, "pitch_arcsec": -30.0, "yaw_arcsec": 100.0, "distance_error_m": 2000.0},
 "scene": {"space_level": 0.01, "disk_level": 0.8, "limb_darkening": 0.35},
 "noise": {"additive_sigma": 0.01, "multiplicative_sigma": 0.02},
 "render": {"bits": 16, "supersampling": 4, "psf_sigma_px": 0.5}})";
  const RunResult sim = RunLimbus("simulate-day --scenario " + scenario + " --out " + (dir / "day").string() +
                                  " --images 12 --interval-min 120 --pitch-drift 2 --roll-drift -1.5 --yaw-drift 5 "
                                  "--altitude-drift 100 --epsilon-drift 2e-6");
  ASSERT_EQ(sim.exit_status, 0) << sim.output;
  const RunResult run = RunLimbus("batch " + (dir / "day").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(run.exit_status, 0) << run.output;
  const DayScore score = ScoreDay(dir / "day", dir / "out");
  EXPECT_EQ(score.done, 12);
  for (const char* name : {"pitch_arcsec", "roll_arcsec", "yaw_arcsec", "altitude_m", "scale_epsilon"}) {
    const auto& z = score.z.at(name);
    EXPECT_EQ(z.size(), 12u) << name << " not estimated on every image of a full disk";
    double largest = 0;
    for (double v : z) {
      EXPECT_LT(std::abs(v), 5.0) << name;
      largest = std::max(largest, std::abs(v));
    }
    EXPECT_LT(RmsOf(z), 2.0) << name;
    std::printf("[ day     ] %-14s RMS error/sigma %.2f, largest %.2f sigma\n", name, RmsOf(z), largest);
  }
  // The day's epsilon: the summary's inverse-variance mean against the truth's mean.
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"));
  double truth_mean = 0;
  for (int k = 0; k < 12; ++k) truth_mean += 1.0 + 2e-6 * 2.0 * k;
  truth_mean /= 12;
  ASSERT_EQ(summary["groups"].size(), 1u);  // one simulated imager, one channel: one group
  const auto& eps = summary["groups"][0]["means"]["scale_epsilon"];
  EXPECT_EQ(eps["n"].get<int>(), 12);
  EXPECT_LT(std::abs(eps["weighted_mean"].get<double>() - truth_mean), 3.0 * eps["sigma"].get<double>());
  std::printf("[ day     ] daily epsilon %.8f +- %.1e, truth %.8f\n", eps["weighted_mean"].get<double>(),
              eps["sigma"].get<double>(), truth_mean);
}

// Batch extras: each image's points file and QA screenshot beside its report
// (rendered headless: a private Xvfb when there is no display); an image
// missing one of them is redone on the next run, the others are skipped.
TEST(Cli, BatchWritesPointsAndScreenshotsAndRedoesWhatIsMissing) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_bextra_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto scenario = test::SourceDir() / "tests" / "data" / "scenarios" / "day_visible_464.json";
  ASSERT_EQ(RunLimbus("simulate-day --scenario " + scenario.string() + " --out " + (dir / "day").string() +
                      " --images 2 --interval-min 120")
                .exit_status,
            0);
  const std::string run =
      "batch " + (dir / "day").string() + " --out " + (dir / "out").string() + " --points --screenshots --size 320x240";
  const RunResult first = RunLimbus(run, true);
  ASSERT_EQ(first.exit_status, 0) << first.output;
  for (const char* id : {"day-001.png", "day-002.png"}) {
    const auto stem = dir / "out" / id;
    const cv::Mat qa = cv::imread(stem.string() + ".qa.png", cv::IMREAD_UNCHANGED);
    EXPECT_EQ(qa.cols, 320) << id;
    EXPECT_EQ(qa.rows, 240) << id;
    EXPECT_GT(FileText(stem.string() + ".points.csv").size(), 1000u) << id;
    const auto report = nlohmann::json::parse(std::ifstream(stem.string() + ".report.json"));
    EXPECT_NE(report.dump().find(std::string(id) + ".points.csv"), std::string::npos) << id;
  }
  std::filesystem::remove(dir / "out" / "day-002.png.qa.png");
  const RunResult again = RunLimbus(run, true);
  EXPECT_NE(again.output.find("2 images: 1 done, 1 already done"), std::string::npos) << again.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "day-002.png.qa.png"));
}

// The visible day of the Slurm test (tests/batch/slurm_day_test.sh) scored:
// lit to 92 % unlit, the noon image refused (the Sun behind the satellite
// lights the whole limb at grazing incidence), pitch and roll never a
// confident wrong number.
TEST(Cli, AVisibleDayFromLitToUnlitFailsOnlyWhereTheLimbIsUnusable) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_vday_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto scenario = test::SourceDir() / "tests" / "data" / "scenarios" / "day_visible_464.json";
  const RunResult sim = RunLimbus("simulate-day --scenario " + scenario.string() + " --out " + (dir / "day").string() +
                                  " --images 24 --interval-min 40 --start 2024-03-20T06:00:00Z --pitch-drift 2");
  ASSERT_EQ(sim.exit_status, 0) << sim.output;
  const auto truth_csv = FileText(dir / "day" / "truth.csv");
  EXPECT_NE(truth_csv.find("day-024,2024-03-20T21:20:00Z"), std::string::npos) << truth_csv;
  const RunResult run = RunLimbus("batch " + (dir / "day").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_status, 3) << run.output;
  const DayScore score = ScoreDay(dir / "day", dir / "out");
  EXPECT_EQ(score.done, 23);
  ASSERT_EQ(score.failed, 1);
  EXPECT_NE(score.reasons[0].find("grazing incidence"), std::string::npos) << score.reasons[0];
  for (const char* name : {"pitch_arcsec", "roll_arcsec"}) {
    EXPECT_EQ(score.z.at(name).size(), 23u) << name;
    for (double v : score.z.at(name)) EXPECT_LT(std::abs(v), 5.0) << name;
  }
}

// Killed part way (SIGKILL: no clean-up runs), a batch leaves only complete
// reports, and run again it ends with the uninterrupted run's summary.
TEST(Cli, ABatchKilledPartWayResumesToTheSameSummary) {
  const auto b11 = test::SourceDir() / "tests" / "data" / "realdata" / "IMG_DK01B11_202009201110_010.hrit.bz2";
  const auto dir = test::FreshDir("limbus_batch_kill_");
  const std::string manifest = (dir / "day.txt").string();
  {
    // Sixteen images: copies of the segment (a manifest refuses one file on two lines).
    std::ofstream m(manifest);
    for (int i = 0; i < 16; ++i) {
      const auto copy = dir / "copies" / std::to_string(i) / b11.filename();
      std::filesystem::create_directories(copy.parent_path());
      std::filesystem::copy_file(b11, copy);
      m << copy.string() << "\n";
    }
  }
  RunLimbus("batch " + manifest + " --out " + (dir / "whole").string() + " --threads 2");
  const std::string whole = FileText(dir / "whole" / "summary.csv");
  ASSERT_FALSE(whole.empty());
  const std::string out = (dir / "killed").string();
  // SIGKILL once the first report is there (polled every 50 ms, for 30 s at
  // most): part way whatever the machine's speed. A fixed 0.6 s killed the
  // ASan build under load before it had made the output folder.
  const std::string kill_after_first =
      std::string("sh -c '") + LIMBUS_EXE + " batch " + manifest + " --out " + out +
      " --threads 1 >/dev/null 2>&1 & pid=$!; for i in $(seq 600); do ls " + out +
      "/*.report.json >/dev/null 2>&1 && break; sleep 0.05; done; kill -KILL $pid; wait $pid'";
  ASSERT_NE(std::system(kill_after_first.c_str()), -1);
  ASSERT_TRUE(std::filesystem::exists(out)) << "the killed batch made no output folder in 30 s";
  int reports = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 12 || name.substr(name.size() - 12) != ".report.json") continue;
    ++reports;
    EXPECT_TRUE(nlohmann::json::accept(FileText(e.path()))) << name << " is half-written";
  }
  std::cout << "killed after " << reports << " of 16 reports\n";
  const RunResult resumed = RunLimbus("batch " + manifest + " --out " + out + " --threads 2");
  EXPECT_EQ(resumed.exit_status, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(std::to_string(reports) + " already done"), std::string::npos) << resumed.output;
  EXPECT_EQ(FileText(dir / "killed" / "summary.csv"), whole);
}

TEST(Cli, TargetsSimulateWritesThePapersLayoutAndSolveReadsItsObservations) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_targets_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string report = (dir / "t2.json").string(), obs = (dir / "obs.json").string();
  const RunResult r = RunLimbus("targets simulate --table 2 --variants 20 --seed 5 --report " + report +
                                " --write-obs " + obs + " --obs-area B --obs-target 13");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  for (const char* text : {"Table 2 of Tkachenko 2018: 20 Monte Carlo variants, seed 5", "Area A (10 km), sines",
                           "Area B (20 km), optimal", "ratio limbus/paper", "at target 7"})
    EXPECT_NE(r.output.find(text), std::string::npos) << text << " missing from:\n" << r.output;
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  for (const char* area : {"A", "B"})
    for (const char* method : {"collinearity", "sines", "optimal"})
      for (const char* axis : {"sigma_x", "sigma_y", "sigma_z"}) {
        const auto& m = j["areas"][area][method][axis];
        ASSERT_EQ(m.size(), 4u) << area << " " << method << " " << axis;
        for (const auto& row : m) {
          ASSERT_EQ(row.size(), 4u);
          for (const auto& v : row) EXPECT_GT(v.get<double>(), 0.5);
        }
      }
  // The paper's numbers travel beside ours, in the same layout.
  EXPECT_DOUBLE_EQ(j["areas"]["B"]["paper"]["sigma_z"][0][3].get<double>(), 45.1);

  const std::string solved = (dir / "solved.json").string();
  const RunResult s = RunLimbus("targets solve " + obs + " --report " + solved);
  ASSERT_EQ(s.exit_status, 0) << s.output;
  EXPECT_NE(s.output.find("area B, target 13, variant 1"), std::string::npos) << s.output;
  std::ifstream sin(solved);
  const auto k = nlohmann::json::parse(sin);
  ASSERT_EQ(k["rays"].size(), 12u);
  for (const char* method : {"collinearity", "sines", "optimal"}) {
    Eigen::Vector3d p, t;
    for (int i = 0; i < 3; ++i) {
      p[i] = k["estimates"][method]["position_m"][i].get<double>();
      t[i] = k["truth_m"][i].get<double>();
    }
    EXPECT_LT((p - t).norm(), 100.0) << method;  // ~5 sigma of table 2's errors
  }
  EXPECT_EQ(k["estimates"]["optimal"]["covariance_m2"].size(), 3u);
  // The viewer takes the report, or the observations themselves, headless.
  for (const std::string& input : {solved, obs}) {
    const std::string png = (dir / "scene.png").string();
    const RunResult v = RunLimbus("view " + input + " --screenshot " + png + " --size 400x200", true);
    ASSERT_EQ(v.exit_status, 0) << v.output;
    const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
    EXPECT_EQ(img.cols, 400);
    EXPECT_EQ(img.rows, 200);
    std::filesystem::remove(png);
  }

  // Bad input: the file and the field are named, exit status 2.
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad)
      << R"({"exposures": [{"camera_position_m": [7e6, 0, 0], "direction": [1, 0, 0], "direction_sigma_arcsec": 5}]})";
  const RunResult b = RunLimbus("targets solve " + bad);
  EXPECT_EQ(b.exit_status, 2);
  EXPECT_NE(b.output.find("exposures[0].position_sigma_m"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find(bad), std::string::npos) << b.output;
  EXPECT_EQ(RunLimbus("targets solve " + (dir / "missing.json").string()).exit_status, 2);
  EXPECT_EQ(RunLimbus("targets simulate --table 3").exit_status, 2);
  EXPECT_EQ(RunLimbus("targets simulate --variants 0").exit_status, 2);
  EXPECT_EQ(RunLimbus("targets solve " + obs + " --method best").exit_status, 2);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace limbus
