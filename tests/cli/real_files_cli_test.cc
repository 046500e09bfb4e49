// limbus meta, geo, disk and view on the real HRIT files of tests/data/realdata
// (provenance in its README), as a user runs them.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <netcdf.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.h"
#include "limbus/disk/correction_estimate.h"

namespace limbus {
namespace {

std::string Real(const std::string& name) {
  return (std::filesystem::path(LIMBUS_SOURCE_DIR) / "tests/data/realdata" / name).string();
}
const std::string kB11 = Real("IMG_DK01B11_202009201110_010.hrit.bz2");
const std::string kMsg = Real("H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__") + " " +
                         Real("H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__");

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("limbus_real_cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

nlohmann::json Json(const std::string& text) { return nlohmann::json::parse(text.substr(text.find('{'))); }

// OpenCV's image codecs (and the 140 libraries Debian's imgcodecs brings) are
// loaded only by a run that decodes a PNG, TIFF or JPEG (core/src/io/image_codecs.h):
// glibc's loader names every file it opens under LD_DEBUG=files. Without the
// codecs module beside liblimbus_core a PNG is a clear error, not a crash, and
// the HRIT file is still read.
// A copy of the program and the core in `dir` (app/limbus, core/: the program
// finds the core at $ORIGIN/../core, its build-tree RUNPATH) without the
// modules: neither core/liblimbus_codecs.so nor lib/limbus/liblimbus_render.so.
std::string ProgramWithoutModules(const std::filesystem::path& dir) {
  const std::filesystem::path exe(LIMBUS_EXE);
  const std::filesystem::path core_dir = exe.parent_path().parent_path() / "core";
  std::filesystem::create_directories(dir / "app");
  std::filesystem::create_directories(dir / "core");
  std::filesystem::copy_file(exe, dir / "app" / "limbus");
  for (const auto& entry : std::filesystem::directory_iterator(core_dir))
    if (entry.path().filename().string().rfind("liblimbus_core.so", 0) == 0)
      std::filesystem::copy(entry.path(), dir / "core" / entry.path().filename(),
                            std::filesystem::copy_options::copy_symlinks);
  return (dir / "app" / "limbus").string();
}

// The views are a module (app/viewer/render_module.h): a run that draws
// nothing loads none of VTK, one that draws loads it, and without the module
// only drawing fails, saying which file is missing.
TEST(RealFilesCli, VtkIsLoadedOnlyForViews) {
  const auto dir = TempDir("views");
  const std::string report = (dir / "r.json").string(), shot = (dir / "qa.png").string();
  const RunResult plain = RunLimbus("disk " + kB11 + " --report " + report, false, "LD_DEBUG=files");
  EXPECT_EQ(plain.exit_status, 0) << plain.output.substr(plain.output.size() -
                                                         std::min<size_t>(2000, plain.output.size()));
  EXPECT_EQ(plain.output.find("libvtk"), std::string::npos);
  EXPECT_EQ(plain.output.find("liblimbus_render"), std::string::npos);
  // The same check can fail: a QA screenshot loads them.
  const RunResult drawn =
      RunLimbus("disk " + kB11 + " --report " + report + " --screenshot " + shot, true, "LD_DEBUG=files");
  EXPECT_EQ(drawn.exit_status, 0) << drawn.output.substr(drawn.output.size() -
                                                         std::min<size_t>(2000, drawn.output.size()));
  EXPECT_NE(drawn.output.find("liblimbus_render.so"), std::string::npos);
  EXPECT_NE(drawn.output.find("libvtkRenderingOpenGL2"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(shot));

  const std::string copy = ProgramWithoutModules(dir);
  const RunResult missing =
      RunLimbus("disk " + kB11 + " --report " + report + " --screenshot " + shot, true, "", "", copy);
  EXPECT_EQ(missing.exit_status, 1) << missing.output;
  EXPECT_NE(missing.output.find("cannot load the views "), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("liblimbus_render.so"), std::string::npos) << missing.output;
  const RunResult still = RunLimbus("disk " + kB11 + " --report " + report, false, "", "", copy);
  EXPECT_EQ(still.exit_status, 0) << still.output;
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

TEST(RealFilesCli, ImageCodecsAreLoadedOnlyForImageFiles) {
  const auto dir = TempDir("codecs");
  const std::string png = (dir / "blank.png").string(), report = (dir / "r.json").string();
  ASSERT_TRUE(cv::imwrite(png, cv::Mat(64, 64, CV_8U, cv::Scalar(3))));
  const std::string meta = (dir / "m.json").string();
  ASSERT_EQ(RunLimbus("meta " + kB11 + " --out " + meta).exit_status, 0);

  const RunResult hrit = RunLimbus("disk " + kB11 + " --report " + report, false, "LD_DEBUG=files");
  EXPECT_EQ(hrit.exit_status, 0) << hrit.output.substr(hrit.output.size() - std::min<size_t>(2000, hrit.output.size()));
  EXPECT_EQ(hrit.output.find("libopencv_imgcodecs"), std::string::npos);
  EXPECT_EQ(hrit.output.find("liblimbus_codecs"), std::string::npos);
  // The same check can fail: a PNG loads them (decoded, the blank 64 x 64 image
  // is not the metadata's 2750 x 275: bad input, exit 2).
  const RunResult image = RunLimbus("disk " + png + " --meta " + meta + " --report " + report, false, "LD_DEBUG=files");
  EXPECT_EQ(image.exit_status, 2);
  EXPECT_NE(image.output.find("64 x 64"), std::string::npos);
  EXPECT_NE(image.output.find("liblimbus_codecs.so"), std::string::npos);
  EXPECT_NE(image.output.find("libopencv_imgcodecs"), std::string::npos);

  const std::string copy = ProgramWithoutModules(dir);
  const RunResult missing = RunLimbus("disk " + png + " --meta " + meta + " --report " + report, false, "", "", copy);
  EXPECT_EQ(missing.exit_status, 1) << missing.output;
  EXPECT_NE(missing.output.find("cannot load the image codecs " + (dir / "core" / "liblimbus_codecs.so").string()),
            std::string::npos)
      << missing.output;
  const RunResult still = RunLimbus("disk " + kB11 + " --report " + report, false, "", "", copy);
  EXPECT_EQ(still.exit_status, 0) << still.output;
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

TEST(RealFilesCli, MetaThenGeoPutTheSubsatellitePointAtCoffAndLoff) {
  // CGMS 03: the sub-satellite point has scan angles 0, i.e. column COFF and line LOFF
  // (1-based); limbus's pixels are 0-based and the Himawari segment starts at line 2476.
  struct Case {
    std::string files, sub_lon;
    double column, line;
  };
  // The Meteosat-9 image of 2010 lies half a pixel north and west of its GEOS grid (the
  // prologue's TypeOfEarthModel 1, EUM/MSG/ICD/105 3.1.4.2): half a column west and half a
  // line north of COFF and LOFF, columns growing westward and lines northward.
  const Case cases[] = {{kB11, "140.7", 1375.0 - 1.0, 1375.0 - 2476.0},
                        {kMsg, "0", 1856.0 - 1.0 + 0.5, 464.0 - 1.0 + 0.5}};
  const auto dir = TempDir("meta_geo");
  int n = 0;
  for (const Case& c : cases) {
    std::string meta_name = "m";
    meta_name += std::to_string(n++);
    const std::string meta = (dir / (meta_name + ".json")).string();
    const RunResult m = RunLimbus("meta " + c.files + " --out " + meta);
    ASSERT_EQ(m.exit_status, 0) << m.output;
    for (const std::string& how : {"--meta " + meta, c.files}) {
      const RunResult g = RunLimbus("geo " + how + " --lonlat " + c.sub_lon + ",0 --json");
      ASSERT_EQ(g.exit_status, 0) << g.output;
      const auto j = Json(g.output);
      EXPECT_NEAR(j["column"].get<double>(), c.column, 1e-6) << how;
      EXPECT_NEAR(j["line"].get<double>(), c.line, 1e-6) << how;
    }
  }
}

TEST(RealFilesCli, DiskReadsTheHritFileAndTheReportSaysWhereTheNavigationCameFrom) {
  const auto dir = TempDir("disk");
  const std::string report = (dir / "r.json").string(), points = (dir / "p.csv").string();
  const RunResult r = RunLimbus("disk " + kB11 + " --report " + report + " --points " + points);
  // Exit 0 or 3 (a result judged implausible) are both answers; 2 (bad input) is not.
  ASSERT_TRUE(r.exit_status == 0 || r.exit_status == 3) << r.output;
  EXPECT_NE(r.output.find("read: JMA HRIT"), std::string::npos) << r.output;
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["source"]["format"], "JMA HRIT");
  EXPECT_EQ(j["source"]["files"][0], kB11);
  std::set<std::string> fields;
  for (const auto& n : j["source"]["navigation"]) fields.insert(n["field"].get<std::string>());
  for (const char* f : {"image.utc", "image.band", "sensor", "satellite.subsatellite_lon_deg", "satellite.distance_m"})
    EXPECT_TRUE(fields.count(f)) << f;
  // The view reads the image again from the report's source files.
  const RunResult v =
      RunLimbus("view " + report + " --screenshot " + (dir / "v.png").string() + " --size 800x400", true);
  EXPECT_EQ(v.exit_status, 0) << v.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "v.png"));
}

// Issue 16's regression bounds on the real files. Both products are navigated
// by their agencies to about a pixel: 23" for Himawari's 4 km grid, 17.3" for
// SEVIRI's 3 km grid. Those are the bounds; a value may miss them only with a
// sigma that says so (the interval value +- 3 sigma must reach the navigated
// range), or with a status that says the arc does not determine it.
nlohmann::json RunDiskReport(const std::string& files, const std::string& name, RunResult* run) {
  const auto dir = TempDir(name);
  const std::string report = (dir / "r.json").string();
  *run = RunLimbus("disk " + files + " --report " + report);
  if (!std::filesystem::exists(report)) return {};
  std::ifstream in(report);
  return nlohmann::json::parse(in);
}

void ExpectWithinNavigation(const nlohmann::json& j, const char* name, double bound_arcsec) {
  const double v = j["corrections"][name].get<double>(), s = j["uncertainty"][name].get<double>();
  if (j["status"][name] == "prior") return;
  EXPECT_LE(std::fabs(v) - 3.0 * s, bound_arcsec) << name << " " << v << " +- " << s;
}

TEST(RealFilesCli, HimawariB11SegmentGivesPointingWithinItsSigmaOfThe1PxNavigation) {
  RunResult r;
  const auto j = RunDiskReport(kB11, "b11", &r);
  ASSERT_TRUE(r.exit_status == 0 || r.exit_status == 3) << r.output;
  ASSERT_FALSE(j.is_null()) << r.output;
  EXPECT_EQ(j["status"]["yaw_arcsec"], "prior");  // 70 deg of limb cannot show a tilt
  EXPECT_EQ(j["estimate"]["size"], "limb-height");
  ExpectWithinNavigation(j, "pitch_arcsec", 23.0);
  ExpectWithinNavigation(j, "roll_arcsec", 23.0);
  // The physical range for the apparent limb height of an 8.6 um limb.
  const double h = j["corrections"]["limb_height_m"].get<double>();
  EXPECT_GE(h, 0.0);
  EXPECT_LE(h, 30e3);
  EXPECT_NE(r.output.find("yaw: not estimable from this arc"), std::string::npos) << r.output;
  // Beside the estimate, the prior it could not improve on (the default yaw prior: 3 sigma 0.5 deg).
  EXPECT_NE(r.output.find("(prior 0.00\" +- 600.00\")"), std::string::npos) << r.output;
}

// The Meteosat segments' edge is the provider's mask, drawn on the image grid:
// it says where EUMETSAT put the mask, not where the Earth is, so the limb
// alone claims nothing as a correction and no polynomial maps the mask onto
// the limb.
TEST(RealFilesCli, MeteosatSegmentsAreAMaskedEdgeThatMeasuresNoCorrection) {
  RunResult r;
  const auto j = RunDiskReport(kMsg + " --measure limb", "msg", &r);
  ASSERT_TRUE(r.exit_status == 0 || r.exit_status == 3) << r.output;
  ASSERT_FALSE(j.is_null()) << r.output;
  EXPECT_EQ(j["quality"]["edge"], "masked");
  for (const char* name : kCorrectionNames) {
    EXPECT_EQ(j["status"][name], "prior") << name;
    EXPECT_EQ(j["corrections"][name], j["estimate"]["prior"][name]["mean"]) << name;
  }
  EXPECT_FALSE(j["polynomial"]["fitted"].get<bool>());
  // The mask's centre is kept as a diagnostic: within a pixel (17.3") of the grid's centre.
  ASSERT_TRUE(j["estimate"].contains("mask_centre")) << j["estimate"].dump();
  for (const char* name : {"pitch_arcsec", "roll_arcsec"})
    EXPECT_LE(std::fabs(j["estimate"]["mask_centre"][name].get<double>()), 17.3) << name;
  EXPECT_NE(r.output.find("not measured by a masked edge"), std::string::npos) << r.output;
  EXPECT_FALSE(j.contains("landmarks"));
}

// By default the coasts measure what the masked limb cannot: pitch, roll and
// yaw estimated, each said to come from the landmarks, the limb-only result
// kept beside them, and a chips file written.
// The CF netCDF of limbus disk --netcdf carries the report's corrections
// and INR shift as variables, and lat/lon exactly where its fixed grid is
// further than 1e-3 px from the corrected navigation.
void ExpectCorrectionsInNetcdf(const nlohmann::json& j, const std::string& path) {
  int nc = 0, var = 0;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR) << path;
  const auto text = [&](const char* name) {
    size_t n = 0;
    nc_inq_attlen(nc, var, name, &n);
    std::string t(n, '\0');
    nc_get_att_text(nc, var, name, t.data());
    return t;
  };
  var = NC_GLOBAL;
  EXPECT_EQ(text("history").rfind("written by limbus ", 0), 0u) << text("history");
  EXPECT_NE(text("title").find("Meteosat-9 (MSG2) IR_108"), std::string::npos) << text("title");
  double v = 0.0;
  for (const char* name : {"pitch", "roll", "yaw"}) {
    const std::string key = std::string(name) + "_arcsec";
    ASSERT_EQ(nc_inq_varid(nc, (std::string(name) + "_correction").c_str(), &var), NC_NOERR) << name;
    nc_get_var_double(nc, var, &v);
    EXPECT_NEAR(v, j["corrections"][key].get<double>(), 1e-9) << name;
    EXPECT_EQ(text("status"), j["status"][key].get<std::string>()) << name;
    EXPECT_EQ(text("applied_to_the_grid"), j["status"][key] == "estimated" ? "yes" : "no") << name;
  }
  ASSERT_EQ(nc_inq_varid(nc, "inr_east_pixels", &var), NC_NOERR);
  nc_get_var_double(nc, var, &v);
  EXPECT_NEAR(v, j["inr"]["east"]["px"].get<double>(), 1e-6);
  double grid_max_px = 0.0;
  ASSERT_EQ(nc_inq_varid(nc, "geostationary", &var), NC_NOERR);
  nc_get_att_double(nc, var, "limbus_grid_max_residual_px", &grid_max_px);
  EXPECT_EQ(nc_inq_varid(nc, "lat", &var) == NC_NOERR, grid_max_px > 1e-3) << grid_max_px;
  nc_close(nc);
}

TEST(RealFilesCli, OnTheMaskedMeteosatSegmentsTheLandmarksMeasureTheAttitude) {
  RunResult r;
  const auto dir = TempDir("msg_landmarks");
  const std::string chips = (dir / "chips.csv").string(), netcdf = (dir / "corrected.nc").string();
  const auto j = RunDiskReport(kMsg + " --chips " + chips + " --netcdf " + netcdf, "msg_landmarks", &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  EXPECT_EQ(j["landmarks"]["measure"], "both");
  for (const char* name : {"pitch_arcsec", "roll_arcsec", "yaw_arcsec"}) {
    EXPECT_EQ(j["status"][name], "estimated") << name;
    EXPECT_EQ(j["landmarks"]["determined_by"][name], "landmarks") << name;
    EXPECT_EQ(j["landmarks"]["limb_only"][name]["status"], "prior") << name;
    // The limb adds nothing here: the fused value is the landmarks' (to rounding).
    EXPECT_NEAR(j["corrections"][name].get<double>(), j["landmarks"]["solution"][name]["value"].get<double>(), 1e-6)
        << name;
  }
  ExpectWithinNavigation(j, "pitch_arcsec", 17.3);  // one IR pixel
  ExpectWithinNavigation(j, "roll_arcsec", 17.3);
  EXPECT_EQ(j["landmarks"]["determined_by"]["altitude_m"], "prior");
  std::ifstream csv(chips);
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("lon_deg,lat_deg,column,line,", 0), 0u) << header;
  long long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, j["landmarks"]["chips"]["total"].get<long long>());
  EXPECT_NE(r.output.find("landmarks pitch_arcsec"), std::string::npos) << r.output;
  ExpectCorrectionsInNetcdf(j, netcdf);
  // GMT writes gmt.history into the working directory unless told not to: limbus writes only what it is asked to.
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::current_path() / "gmt.history"));
}

TEST(RealFilesCli, HimawariNightBandsAreNightOrSayHowLittleTheySee) {
  for (const char* band : {"B05", "B06"}) {
    RunResult r;
    const auto j = RunDiskReport(Real(std::string("IMG_DK01") + band + "_202009201110_010.hrit.bz2"), band, &r);
    if (r.exit_status == 3 && j.is_null()) {
      EXPECT_NE(r.output.find("night"), std::string::npos) << r.output;
      continue;
    }
    ASSERT_FALSE(j.is_null()) << r.output;
    ExpectWithinNavigation(j, "pitch_arcsec", 23.0);
    ExpectWithinNavigation(j, "roll_arcsec", 23.0);
  }
}

TEST(RealFilesCli, BadRealInputsExitTwoNamingTheFile) {
  const std::string compressed = Real("H-000-MSG3__-MSG3________-WV_073___-000008___-201311271015-C_");
  const auto dir = TempDir("bad");
  const std::string report = (dir / "r.json").string();
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"disk " + compressed + " --report " + report, "xRITDecompress"},
      {"disk " + kB11 + " " + kMsg + " --report " + report, "mixed images"},
      {"disk " + std::string(LIMBUS_SOURCE_DIR) + "/tests/data/baselines/disk_input.png --report " + report,
       "give --meta"},
      {"meta " + compressed, "compressed"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunLimbus(c.args);
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.needle), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(report)) << c.args;
  }
}

// limbus batch runs the same job: a masked Meteosat pair's report carries the
// landmarks block its fused corrections come from; --measure limb leaves it out.
TEST(RealFilesCli, BatchReportsCarryTheLandmarksTheirCorrectionsComeFrom) {
  const auto in = TempDir("batch_landmarks_in");
  for (const char* name : {"H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__",
                           "H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__",
                           "H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__"})
    std::filesystem::copy_file(Real(name), in / name);
  for (const std::string measure : {"", "limb"}) {
    const auto out = TempDir("batch_landmarks_out" + measure);
    const RunResult r =
        RunLimbus("batch " + in.string() + " --out " + out.string() + (measure.empty() ? "" : " --measure " + measure));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    std::ifstream report(out / "H-000-MSG2__-MSG2________-IR_108___-_-201010111400-__.report.json");
    ASSERT_TRUE(report) << r.output;
    const auto j = nlohmann::json::parse(report);
    if (measure.empty()) {
      EXPECT_EQ(j["landmarks"]["determined_by"]["pitch_arcsec"], "landmarks");
      EXPECT_EQ(j["status"]["pitch_arcsec"], "estimated");
    } else {
      EXPECT_FALSE(j.contains("landmarks"));
      EXPECT_EQ(j["status"]["pitch_arcsec"], "prior");
    }
  }
}

// docs/report.md is the reference of the report's keys: every key a report
// carries (arrays' elements as `name[].key`) must be named there in backticks,
// and every points-file column too. Real files, since their reports carry the
// most keys: a limb (source, navigation, edge texture) and a masked edge (the
// mask's centre).
void CollectKeys(const nlohmann::json& j, const std::string& path, std::set<std::string>* keys) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const std::string p = path.empty() ? k : path + "." + k;
      keys->insert(p);
      CollectKeys(v, p, keys);
    }
  } else if (j.is_array()) {
    for (const auto& v : j) CollectKeys(v, path + "[]", keys);
  }
}

TEST(Docs, ReportReferenceNamesEveryKeyOfTheReports) {
  std::ifstream doc_file(std::filesystem::path(LIMBUS_SOURCE_DIR) / "docs/report.md");
  ASSERT_TRUE(doc_file) << "docs/report.md";
  const std::string doc((std::istreambuf_iterator<char>(doc_file)), std::istreambuf_iterator<char>());
  std::set<std::string> named;
  for (std::size_t a = doc.find('`'); a != std::string::npos; a = doc.find('`', a + 1)) {
    const std::size_t b = doc.find('`', a + 1);
    if (b == std::string::npos) break;
    named.insert(doc.substr(a + 1, b - a - 1));
    a = b;
  }
  const auto dir = TempDir("docs");
  const std::string points = (dir / "p.csv").string();
  std::set<std::string> keys;
  for (const auto& [files, report] :
       {std::pair{kB11 + " --points " + points, "b11.json"}, std::pair{kMsg, "msg.json"}}) {
    const RunResult r = RunLimbus("disk " + files + " --report " + (dir / report).string());
    ASSERT_TRUE(r.exit_status == 0 || r.exit_status == 3) << r.output;
    std::ifstream in(dir / report);
    CollectKeys(nlohmann::json::parse(in), "", &keys);
  }
  // The landmarks' own report and the chips file, on the HRV window (no limb).
  const std::string chips = (dir / "chips.csv").string();
  const RunResult lm = RunLimbus("landmarks " + Real("H-000-MSG2__-MSG2________-HRV______-000012___-201010111400-__") +
                                 " " + Real("H-000-MSG2__-MSG2________-HRV______-000013___-201010111400-__") +
                                 " --report " + (dir / "lm.json").string() + " --chips " + chips);
  ASSERT_TRUE(lm.exit_status == 0 || lm.exit_status == 3) << lm.output;
  std::ifstream lm_in(dir / "lm.json");
  CollectKeys(nlohmann::json::parse(lm_in), "", &keys);
  ASSERT_TRUE(keys.count("landmarks.determined_by.pitch_arcsec") && keys.count("landmarks.solution.yaw_arcsec.value"));
  ASSERT_TRUE(keys.count("estimate.mask_centre.pitch_arcsec") && keys.count("source.navigation[].field"));
  for (const auto& k : keys) EXPECT_TRUE(named.count(k)) << "docs/report.md does not name the report key " << k;
  std::ifstream csv(points);
  std::string header;
  std::getline(csv, header);
  std::stringstream columns(header);
  for (std::string c; std::getline(columns, c, ',');)
    EXPECT_TRUE(named.count(c)) << "docs/report.md does not name the points column " << c;
  std::ifstream chips_csv(chips);
  std::getline(chips_csv, header);
  std::stringstream chip_columns(header);
  for (std::string c; std::getline(chip_columns, c, ',');)
    EXPECT_TRUE(named.count(c)) << "docs/report.md does not name the chips column " << c;
}

// Where the size measures the limb height (the default for HRIT), a
// --limb-height-m given is the limb height's prior mean, and a note says so.
TEST(RealFilesCli, LimbHeightGivenWhereTheLimbHeightIsEstimatedIsItsPriorMean) {
  RunResult r;
  const auto j = RunDiskReport(kB11 + " --limb-height-m 20000", "limb_prior", &r);
  ASSERT_FALSE(j.is_null()) << r.output;
  EXPECT_EQ(j["estimate"]["size"], "limb-height");
  EXPECT_EQ(j["estimate"]["prior"]["limb_height_m"]["mean"].get<double>(), 20000.0);
  EXPECT_EQ(j["options"]["limb_height_m"].get<double>(), 20000.0);
  EXPECT_NE(r.output.find("--limb-height-m 20000 m is the limb height's prior mean"), std::string::npos) << r.output;
  const auto plain = RunDiskReport(kB11, "limb_prior_default", &r);
  EXPECT_EQ(plain["estimate"]["prior"]["limb_height_m"]["mean"].get<double>(), 10000.0);  // LimbHeightPrior (IR)
}

// An HRV window inside the disk has no limb: said so (exit 3), not "too few edge points".
TEST(RealFilesCli, AnHrvWindowInsideTheDiskSaysItHasNoLimb) {
  RunResult r;
  RunDiskReport(Real("H-000-MSG2__-MSG2________-HRV______-000012___-201010111400-__"), "hrv", &r);
  EXPECT_EQ(r.exit_status, 3) << r.output;
  EXPECT_NE(r.output.find("no limb in this image"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace limbus
