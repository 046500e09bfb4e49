// The simulator on scenes whose answer is known: edge position, lighting,
// impulses, cropping, scan offsets, determinism and bad scenario files.
#include "limbus/simulation/disk_simulator.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "limbus/conventions.h"
#include "limbus/geometry/sun.h"
#include "limbus/simulation/disk_series.h"
#include "small_scenarios.h"
#include "test_util.h"

namespace limbus {
namespace {

using test::FlatBrightDisk;
using test::SmallScenario;

double Value(const cv::Mat& im, int col, int line) {
  return im.depth() == CV_16U ? im.at<std::uint16_t>(line, col) / 65535.0 : im.at<std::uint8_t>(line, col) / 255.0;
}

// The 50 % crossing of a box-filtered edge, located by area: along a line of
// pixels from fully inside (value 1) to fully outside (value 0), the summed
// values measure how far the edge lies from the first pixel's outer side.
double EdgeByArea(const cv::Mat& im, int fixed, int from, int to, bool along_row) {
  const int dir = to > from ? 1 : -1;
  double sum = 0.0;
  for (int k = from; k != to; k += dir) sum += along_row ? Value(im, k, fixed) : Value(im, fixed, k);
  return from - 0.5 * dir + dir * sum;
}

// Worst distance of the 50 % crossing from the true limb at 720 places.
double WorstEdgeError(const SimulatedDisk& sim) {
  const ImagingGeometry truth = sim.truth.true_metadata.Geometry();
  const Ellipse limb = sim.truth.apparent_limb_px.ellipse;
  double worst = 0.0;
  for (int k = 0; k < 720; ++k) {
    const double t = 2 * kPi * k / 720;
    const Eigen::Vector2d p = limb.PointAt(t);
    const Eigen::Vector2d out = p - limb.centre;
    const bool along_row = std::abs(out.x()) > std::abs(out.y());  // edge within 45 deg of a column
    const int fixed = static_cast<int>(std::lround(along_row ? p.y() : p.x()));
    const int dir = (along_row ? out.x() : out.y()) > 0 ? 1 : -1;
    const int start = static_cast<int>(std::lround(along_row ? p.x() : p.y())) - 4 * dir;
    const double edge = EdgeByArea(sim.image, fixed, start, start + 9 * dir, along_row);
    const Eigen::Vector2d a = along_row ? Eigen::Vector2d(start, fixed) : Eigen::Vector2d(fixed, start);
    const Eigen::Vector2d b =
        along_row ? Eigen::Vector2d(start + 9 * dir, fixed) : Eigen::Vector2d(fixed, start + 9 * dir);
    // Independent check of the true limb: bisection on "does this pixel's ray
    // meet the body" in the TRUE geometry.
    Eigen::Vector2d in = a, outside = b;
    for (int it = 0; it < 60; ++it) {
      const Eigen::Vector2d mid = 0.5 * (in + outside);
      (truth.GroundPointFromPixel(mid) ? in : outside) = mid;
    }
    worst = std::max(worst, std::abs(edge - (along_row ? in.x() : in.y())));
  }
  return worst;
}

TEST(DiskSimulator, FlatDiskEdgeLiesWithinTwoHundredthsOfAPixelOfTheTrueLimbAllAround) {
  DiskScenario sc = FlatBrightDisk();
  const double worst = WorstEdgeError(SimulateDisk(sc));
  EXPECT_LT(worst, 0.02);
  // Why the limb is integrated analytically: the 4 x 4 grid alone quantises
  // an axis-aligned edge to a quarter pixel.
  sc.render.analytic_limb = false;
  const double worst_grid = WorstEdgeError(SimulateDisk(sc));
  EXPECT_GT(worst_grid, 0.05);
  std::printf(
      "[ edge     ] flat disk: worst |50%% crossing - true limb| = %.4f px with the analytic limb, %.4f px with 4x4 "
      "only\n",
      worst, worst_grid);
}

TEST(DiskSimulator, TruthCorrectionsAreTheTrueErrors) {
  const SimulatedDisk sim = SimulateDisk(FlatBrightDisk());
  EXPECT_DOUBLE_EQ(sim.truth.roll_arcsec, 100.0);
  EXPECT_DOUBLE_EQ(sim.truth.pitch_arcsec, -60.0);
  EXPECT_DOUBLE_EQ(sim.truth.yaw_arcsec, 300.0);
  EXPECT_DOUBLE_EQ(sim.truth.altitude_m, 5000.0);
  EXPECT_DOUBLE_EQ(sim.truth.scale_epsilon, 1.0);
  // Pitch -60" moves the Earth east (+X'); roll +100" moves it south (-Y'); yaw tilts the ellipse.
  const Ellipse& aux = sim.truth.apparent_limb_aux_m.ellipse;
  EXPECT_GT(aux.centre.x(), 0.0);
  EXPECT_LT(aux.centre.y(), 0.0);
  EXPECT_NEAR(ArcsecFromRad(aux.tilt_rad), 300.0, 10.0);
  // A farther satellite sees a smaller disk in the nominal auxiliary plane.
  EXPECT_LT(aux.semi_major, sim.truth.reference_aux_m.ellipse.semi_major);
  EXPECT_LT(sim.truth.apparent_limb_aux_m.max_deviation, 1e-3);  // exactly a conic
}

TEST(DiskSimulator, LitShareMatchesTheSunGeometryAtThreeTimesOfDay) {
  for (const char* utc : {"2024-03-20T12:00:00Z", "2024-03-20T17:30:00Z", "2024-03-20T20:10:00Z"}) {
    DiskScenario sc = SmallScenario(Band::kVisible);
    sc.nominal.utc = UtcTime::Parse(utc);
    sc.scene.night_level = 0.0;
    sc.scene.space_level = 0.0;
    const SimulatedDisk sim = SimulateDisk(sc);
    // Independent: pixel centres of the true geometry, lit where the surface normal faces the Sun.
    const ImagingGeometry truth = sim.truth.true_metadata.Geometry();
    const Eigen::Vector3d sun = SunDirectionInEcef(sc.nominal.utc);
    long long disk = 0, lit = 0, bright = 0;
    for (int n = 0; n < sim.image.rows; ++n) {
      for (int m = 0; m < sim.image.cols; ++m) {
        const auto g = truth.GroundPointFromPixel(Eigen::Vector2d(m, n));
        if (!g) continue;
        ++disk;
        lit += truth.body().Normal(*g).dot(sun) > 0.0;
        bright += Value(sim.image, m, n) > 0.0;
      }
    }
    const double expected = static_cast<double>(lit) / static_cast<double>(disk);
    EXPECT_NEAR(sim.truth.lit_share, expected, 1e-3) << utc;
    // The image itself: lit pixels are the non-black ones (within the terminator's pixel width).
    EXPECT_NEAR(static_cast<double>(bright) / static_cast<double>(disk), expected, 0.01) << utc;
    std::printf("[ lit      ] %s: lit share %.4f (independent %.4f), angle to Sun %.1f deg\n", utc, sim.truth.lit_share,
                expected, DegFromRad(sim.truth.sun_satellite_angle_rad));
  }
}

TEST(DiskSimulator, ImpulseCountMatchesTheRequest) {
  DiskScenario sc = SmallScenario();
  sc.scene.space_level = 0.05;
  sc.noise.impulse_share = 0.0123;
  const SimulatedDisk sim = SimulateDisk(sc);
  const long long expected = std::llround(0.0123 * 928 * 928);
  EXPECT_EQ(sim.truth.impulse_pixels, expected);
  long long extreme = 0;
  for (int n = 0; n < sim.image.rows; ++n)
    for (int m = 0; m < sim.image.cols; ++m) {
      const auto v = sim.image.at<std::uint16_t>(n, m);
      extreme += v == 0 || v == 65535;
    }
  EXPECT_EQ(extreme, expected);
}

TEST(DiskSimulator, CropIsTheSameWindowOfTheFullImage) {
  DiskScenario full = SmallScenario();
  const SimulatedDisk a = SimulateDisk(full);
  DiskScenario cropped = full;
  cropped.crop = CropWindow{300, 150, 600, 500};  // clips the disk on the east and south sides
  const SimulatedDisk b = SimulateDisk(cropped);
  ASSERT_EQ(b.image.cols, 600);
  ASSERT_EQ(b.image.rows, 500);
  EXPECT_EQ(cv::norm(b.image, a.image(cv::Rect(300, 150, 600, 500)), cv::NORM_INF), 0.0);
  EXPECT_EQ(b.metadata.width_px, 600);
  const Eigen::Vector2d shift = a.truth.apparent_limb_px.ellipse.centre - b.truth.apparent_limb_px.ellipse.centre;
  EXPECT_NEAR(shift.x(), 300.0, 1e-6);
  EXPECT_NEAR(shift.y(), 150.0, 1e-6);
  // The cropped metadata describes the same rays for the same scene points.
  const Eigen::Vector2d p(40.25, 60.5);
  EXPECT_TRUE(b.metadata.Geometry().ViewDirectionInEcef(p).isApprox(
      a.metadata.Geometry().ViewDirectionInEcef(p + Eigen::Vector2d(300, 150)), 1e-14));
  cropped.crop = CropWindow{0, 1, 10, 10};
  EXPECT_THROW(SimulateDisk(cropped), ScenarioError);  // line not on a scan boundary
}

TEST(DiskSimulator, ScanOffsetsMoveTheirScansOnly) {
  DiskScenario sc = FlatBrightDisk();
  sc.truth.attitude_error = {};
  const SimulatedDisk plain = SimulateDisk(sc);
  const int scan = 100;  // lines 300..302, near the disk's widest part
  sc.truth.scan_offsets_px.assign(scan + 1, Eigen::Vector2d::Zero());
  sc.truth.scan_offsets_px[scan] = Eigen::Vector2d(0.75, 0.0);
  const SimulatedDisk shifted = SimulateDisk(sc);
  for (int line : {299, 300, 302, 303}) {
    // West-side edge (columns grow westward): find it from inside.
    const int from = 470, to = 928 - 1;
    int start = from;
    while (start < to && Value(plain.image, start + 5, line) > 0.999) ++start;
    const double e0 = EdgeByArea(plain.image, line, start, start + 10, true);
    const double e1 = EdgeByArea(shifted.image, line, start, start + 10, true);
    const bool in_scan = line / 3 == scan;
    // The scan looks 0.75 px further along +column, so the edge lands 0.75 px earlier.
    EXPECT_NEAR(e1 - e0, in_scan ? -0.75 : 0.0, 0.02) << "line " << line;
  }
}

TEST(DiskSimulator, SameSeedSameBytesOtherSeedOtherBytes) {
  DiskScenario sc = SmallScenario();
  sc.noise = {0.01, 0.02, 0.05, {{30.0, 4.0, 1.0}}};
  sc.scene.stars = 10;
  const SimulatedDisk a = SimulateDisk(sc), b = SimulateDisk(sc);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.truth.ToJson(), b.truth.ToJson());
  sc.seed = 2;
  EXPECT_GT(cv::norm(a.image, SimulateDisk(sc).image, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.truth.stars_placed, 10);
  ASSERT_EQ(a.truth.clutter_centres_px.size(), 1u);
  // The clutter square straddles the limb: its centre is on the true limb.
  const Eigen::Vector2d c = a.truth.clutter_centres_px[0];
  EXPECT_LT(std::abs(a.truth.apparent_limb_px.ellipse.Implicit(c)), 1e-3);
}

TEST(DiskSimulator, AtmosphereRaisesTheApparentLimb) {
  DiskScenario sc = FlatBrightDisk();
  sc.scene.atmosphere_height_m = 10000.0;
  const SimulatedDisk sim = SimulateDisk(sc);
  const double grow = sim.truth.apparent_limb_aux_m.ellipse.semi_major - sim.truth.body_limb_aux_m.ellipse.semi_major;
  // The aux-plane semi-axis is a D / sqrt(D^2 - a^2); raising a by h adds
  // h D^3 / (D^2 - a^2)^1.5 to first order (the second-order term is < 2 m).
  const double d = sim.truth.true_distance_m, a = 6378137.0;
  EXPECT_NEAR(grow, 10000.0 * d * d * d / std::pow(d * d - a * a, 1.5), 5.0);
}

TEST(DiskSimulator, TextureModulatesTheDiskByLongitude) {
  // Equirectangular texture: west hemisphere 0, east hemisphere 1.
  const auto path = std::filesystem::temp_directory_path() / ("limbus_texture_" + std::to_string(::getpid()) + ".png");
  cv::Mat tex(90, 180, CV_8U, cv::Scalar(0));
  tex(cv::Rect(90, 0, 90, 90)).setTo(255);
  ASSERT_TRUE(cv::imwrite(path.string(), tex));
  DiskScenario sc = FlatBrightDisk();
  sc.truth = {};
  sc.scene.disk_level = 0.8;
  sc.scene.texture_path = path.string();
  sc.scene.texture_strength = 0.75;
  sc.render.bits = 8;
  sc.render.supersampling = 2;  // a texture asks for the grid in every disk pixel
  const SimulatedDisk sim = SimulateDisk(sc);
  std::filesystem::remove(path);
  EXPECT_EQ(sim.image.depth(), CV_8U);
  const ImagingGeometry g = sim.metadata.Geometry();
  const Eigen::Vector2d east = g.PixelFromGeodetic({RadFromDeg(30), RadFromDeg(10), 0}).pixel;
  const Eigen::Vector2d west = g.PixelFromGeodetic({RadFromDeg(-30), RadFromDeg(10), 0}).pixel;
  EXPECT_NEAR(Value(sim.image, static_cast<int>(std::lround(east.x())), static_cast<int>(std::lround(east.y()))), 0.8,
              1.0 / 255);
  EXPECT_NEAR(Value(sim.image, static_cast<int>(std::lround(west.x())), static_cast<int>(std::lround(west.y()))), 0.2,
              1.0 / 255);
}

// NASA's Blue Marble from Debian's xplanet-images (scripts/setup-deps installs it).
constexpr const char* kBlueMarble = "/usr/share/xplanet/images/earth.jpg";

double ValueAt(const SimulatedDisk& sim, double lat_deg, double lon_deg) {
  const Eigen::Vector2d p =
      sim.metadata.Geometry().PixelFromGeodetic({RadFromDeg(lon_deg), RadFromDeg(lat_deg), 0}).pixel;
  return Value(sim.image, static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

TEST(DiskSimulator, AnEarthTextureMakesTheVisibleOceanDarkAndTheInfraredIceCold) {
  ASSERT_TRUE(std::filesystem::exists(kBlueMarble)) << kBlueMarble << " is missing: run scripts/setup-deps";
  DiskScenario sc = FlatBrightDisk();
  sc.truth = {};
  sc.scene.texture_path = kBlueMarble;
  sc.scene.texture_map = TextureMap::kEarth;
  sc.scene.texture_strength = 1.0;
  sc.render.supersampling = 2;
  const SimulatedDisk ir = SimulateDisk(sc);
  // Places of one kind over several degrees, far from coasts: the Gulf of Guinea and the South
  // Atlantic (open ocean), the Libyan desert, Antarctica's ice sheet (75 deg from the sub-satellite
  // point, inside the 81 deg of the view). Infrared: the ocean warm and uniform (0.92), land by its
  // colour in [0.78, 1], ice cold (0.6).
  EXPECT_NEAR(ValueAt(ir, -76.0, 5.0), 0.6, 0.02);
  EXPECT_NEAR(ValueAt(ir, 0.0, -5.0), 0.92, 0.01);
  EXPECT_NEAR(ValueAt(ir, -30.0, -15.0), 0.92, 0.01);
  const double sahara_ir = ValueAt(ir, 25.0, 22.0);
  EXPECT_GE(sahara_ir, 0.78);
  EXPECT_LE(sahara_ir, 1.0);
  sc.nominal.band = Band::kVisible;
  sc.nominal.utc = UtcTime::Parse("2024-03-20T12:00:00Z");  // the Sun near the sub-satellite point
  sc.scene.night_level = 0.0;
  const SimulatedDisk vis = SimulateDisk(sc);
  // Visible: albedo is the picture's luminance; the desert is several times the dark ocean.
  const double ocean = ValueAt(vis, 0.0, -5.0), desert = ValueAt(vis, 25.0, 22.0);
  EXPECT_LT(ocean, 0.15);
  EXPECT_GT(desert, 3.0 * ocean);
}

TEST(DiskSimulator, AMissingEarthTextureNamesTheFieldAndThePackage) {
  DiskScenario sc = FlatBrightDisk();
  sc.scene.texture_path = "/nonexistent/earth.jpg";
  sc.scene.texture_map = TextureMap::kEarth;
  try {
    SimulateDisk(sc);
    ADD_FAILURE() << "no error for a missing texture";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'scene.texture'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/nonexistent/earth.jpg"), std::string::npos) << msg;
    EXPECT_NE(msg.find("xplanet-images"), std::string::npos) << msg;
  }
}

TEST(DiskSimulator, CloudsChangeTheLimbWithinAFewPixelsAndFollowTheSeed) {
  DiskScenario sc = FlatBrightDisk();
  sc.truth = {};
  sc.scene.clouds.cover = 0.5;
  sc.scene.clouds.infrared_level = 0.4;
  sc.render.supersampling = 2;
  const SimulatedDisk a = SimulateDisk(sc);
  // Along the true limb, 3 px inside it: brightness between the cloud level (0.4) and clear (1.0),
  // both present, changing between samples 3 px apart (about 35 km of limb at this quarter resolution).
  const Ellipse limb = a.truth.apparent_limb_px.ellipse;
  std::vector<double> v;
  for (int k = 0; k < 2000; ++k) {
    const double phi = 2 * kPi * k / 2000;
    const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
    const Eigen::Vector2d p = limb.centre + u * (limb.semi_major - 3.0);
    v.push_back(Value(a.image, static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))));
  }
  int clear = 0, cloudy = 0;
  double step = 0.0;
  for (size_t k = 0; k < v.size(); ++k) {
    clear += v[k] > 0.9;
    cloudy += v[k] < 0.6;
    step += std::abs(v[(k + 1) % v.size()] - v[k]);
  }
  EXPECT_GT(clear, 100);
  EXPECT_GT(cloudy, 100);
  // Mean change between neighbours (limb circumference ~2850 px, so ~1.4 px apart): above 1 % of the
  // 0.6 contrast; a field smooth at the 4000 km scale only would change by ~1e-3 per step.
  EXPECT_GT(step / static_cast<double>(v.size()), 0.006);
  const SimulatedDisk again = SimulateDisk(sc);
  EXPECT_EQ(cv::norm(a.image, again.image, cv::NORM_INF), 0.0);
  sc.seed += 1;
  const SimulatedDisk other = SimulateDisk(sc);
  EXPECT_GT(cv::norm(a.image, other.image, cv::NORM_INF), 0.3);
}

TEST(DiskSimulator, WritesPngAndTiffAndRefusesOtherTypes) {
  const SimulatedDisk sim = SimulateDisk(SmallScenario());
  const auto dir = std::filesystem::temp_directory_path();
  for (const char* ext : {".png", ".tif"}) {
    const auto path = dir / ("limbus_write_" + std::to_string(::getpid()) + ext);
    WriteImage(sim.image, path);
    const cv::Mat back = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    std::filesystem::remove(path);
    ASSERT_EQ(back.depth(), CV_16U) << ext;
    EXPECT_EQ(cv::norm(back, sim.image, cv::NORM_INF), 0.0) << ext;
  }
  EXPECT_THROW(WriteImage(sim.image, dir / "x.bmp"), InputError);
}

TEST(DiskScenario, SampleScenariosLoad) {
  for (const char* name :
       {"seviri_ir_scenario.json", "seviri_vis_scenario.json", "goes_scenario.json", "elektro_l_scenario.json",
        "seviri_ir_textured_scenario.json", "seviri_vis_textured_scenario.json"}) {
    const DiskScenario sc = LoadDiskScenario(test::ResourcePath(std::string("scenarios/") + name));
    EXPECT_GT(sc.nominal.width_px, 1000) << name;
  }
  EXPECT_EQ(LoadDiskScenario(test::ResourcePath("scenarios/seviri_vis_scenario.json")).nominal.band, Band::kVisible);
}

TEST(DiskScenario, BadFilesNameTheField) {
  const std::string good =
      R"({"format": "limbus-disk-scenario", "version": 1, "metadata": "../meta/seviri_fulldisk_0deg.json")";
  const auto base = test::ResourcePath("scenarios");
  struct Case {
    std::string text;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {good + R"(, "truth": {"roll_arcsec": "a lot"}})", {"'truth.roll_arcsec'", "a finite number"}},
      {good + R"(, "truth": {"scale_epsilon": 1.5}})", {"'truth.scale_epsilon'", "[0.9, 1.1]"}},
      {good + R"(, "noise": {"impulse_share": 0.9}})", {"'noise.impulse_share'", "[0, 0.5]"}},
      {good + R"(, "render": {"bits": 12}})", {"'render.bits'", "8 or 16"}},
      {good + R"(, "render": {"supersampling": 0}})", {"'render.supersampling'"}},
      {good + R"(, "crop": {"column": 3000, "line": 0, "width_px": 1000, "height_px": 10}})", {"'crop.width_px'"}},
      {good + R"(, "noise": {"clutter": [{"size_px": 3}]}})", {"'noise.clutter[0].position_angle_deg'", "missing"}},
      {good + R"(, "scene": {"stars": -1}})", {"'scene.stars'"}},
      {good + R"(, "scene": {"texture_map": "colour"}})", {"'scene.texture_map'", "earth"}},
      {good + R"(, "scene": {"clouds": {"cover": 1.5}}})", {"'scene.clouds.cover'", "[0, 0.99]"}},
      {good + R"(, "scene": {"clouds": {"smallest_km": 50, "largest_km": 10}}})", {"'scene.clouds.largest_km'"}},
      {good + R"(, "scene": {"clouds": {"cloud": 1}}})", {"'scene.clouds.cloud'", "not part of the schema"}},
      {good + R"(, "sceen": {}})", {"'sceen'", "not part of the schema"}},
      {R"({"format": "limbus-disk-scenario", "version": 1, "metadata": "nowhere.json"})",
       {"'metadata'", "cannot open"}},
      {R"({"format": "limbus-disk-scenario", "version": 1})", {"'metadata'", "missing"}},
  };
  for (const auto& c : cases) {
    try {
      ParseDiskScenario(c.text, "bad_scenario.json", base);
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const ScenarioError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad_scenario.json"), std::string::npos) << msg;
      for (const auto& p : c.parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
  }
}

// A day series: image k at start + k interval, its true state the base's
// plus drift x hours, its own seed; bad counts and intervals named.
TEST(DaySeries, DriftsTheTrueStateAndMovesTheImageTime) {
  DiskScenario base = LoadDiskScenario(LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json");
  DaySeriesOptions o;
  o.images = 5;
  o.interval_s = 1800.0;
  o.drift.pitch_arcsec_per_h = 4.0;
  o.drift.scale_epsilon_per_h = 1e-6;
  o.drift.distance_m_per_h = -200.0;
  const auto day = DaySeries(base, o);
  ASSERT_EQ(day.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const auto& s = day[static_cast<size_t>(k)];
    EXPECT_DOUBLE_EQ(s.nominal.utc.UnixSeconds(), base.nominal.utc.UnixSeconds() + 1800.0 * k);
    EXPECT_NEAR(ArcsecFromRad(s.truth.attitude_error.pitch_rad),
                ArcsecFromRad(base.truth.attitude_error.pitch_rad) + 2.0 * k, 1e-9);
    EXPECT_EQ(s.truth.attitude_error.roll_rad, base.truth.attitude_error.roll_rad);
    EXPECT_NEAR(s.truth.scale_epsilon, 1.0 + 0.5e-6 * k, 1e-15);
    EXPECT_NEAR(s.truth.distance_error_m, base.truth.distance_error_m - 100.0 * k, 1e-9);
    EXPECT_EQ(s.seed, base.seed + static_cast<std::uint64_t>(k));
  }
  o.images = 0;
  EXPECT_THROW(DaySeries(base, o), ScenarioError);
  o.images = 3;
  o.interval_s = 0.0;
  EXPECT_THROW(DaySeries(base, o), ScenarioError);
}

}  // namespace
}  // namespace limbus
