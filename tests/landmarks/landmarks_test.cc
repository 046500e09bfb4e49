// The landmark chips and their solution (limbus/landmarks/), against known
// truth: land masks drawn by hand (a straight coast, an island), and the
// GSHHG land mask from GMT's grdlandmask (an implementation independent of
// the coast polylines the chips follow) rendered in the shared files'
// geometries with a known attitude, blur, noise and a real scene's coldest
// pixels pasted on as cloud.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "limbus/io/image_input.h"
#include "limbus/io/shorelines.h"
#include "limbus/landmarks/landmark_solution.h"
#include "limbus/simulation/land_scene.h"
#include "test_util.h"

namespace limbus {
namespace {

// The real file's navigation cropped to a window (the CGMS offsets moved).
ImageMetadata Crop(const ImageMetadata& meta, int x0, int y0, int width, int height) {
  const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(meta.sensor.get());
  EXPECT_NE(cgms, nullptr);
  CgmsParameters p = cgms->parameters();
  p.coff -= x0;
  p.loff -= y0;
  ImageMetadata out = meta;
  out.sensor = std::make_shared<CgmsGeosSensor>(p);
  out.width_px = width;
  out.height_px = height;
  return out;
}

// Pixel size at the sub-satellite point in scan angle, arcsec (CGMS: 2^16 / CFAC degrees).
double ArcsecPerPixel(const ImageMetadata& meta) {
  const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(meta.sensor.get());
  return 3600.0 * 65536.0 / std::abs(cgms->parameters().cfac);
}

ImageMetadata Msg2IrSegments() {
  return *ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)})
              .metadata;
}

// A hand-made world near the Meteosat-9 sub-satellite point: land west of
// lon 2 deg (a straight meridian coast) and an island of radius 0.25 deg.
struct HandWorld {
  LandMask mask;
  std::vector<Shoreline> shores;
};

HandWorld MakeHandWorld() {
  HandWorld world;
  LandMask& m = world.mask;
  // Cell centres at odd thousandths of a degree: the nearest-cell edge of
  // the meridian coast falls exactly on lon 2.
  m.lon0_deg = -1.999, m.lat0_deg = -4.499, m.lon_step_deg = m.lat_step_deg = 0.002;
  m.cols = 4000, m.rows = 4500;  // lon -2..6, lat -4.5..4.5
  m.land.assign(static_cast<size_t>(m.cols) * m.rows, 0);
  const Eigen::Vector2d island(4.0, 0.5);
  for (int j = 0; j < m.rows; ++j)
    for (int i = 0; i < m.cols; ++i) {
      const Eigen::Vector2d p(m.lon0_deg + i * m.lon_step_deg, m.lat0_deg + j * m.lat_step_deg);
      m.land[static_cast<size_t>(j) * m.cols + i] = p.x() < 2.0 || (p - island).norm() < 0.25 ? 1 : 0;
    }
  Shoreline coast;
  for (double lat = -4.5; lat <= 4.5; lat += 0.01) coast.lon_lat_deg.emplace_back(2.0, lat);
  Shoreline isle;
  isle.closed = true;
  for (int k = 0; k <= 360; ++k)
    isle.lon_lat_deg.push_back(island + 0.25 * Eigen::Vector2d(std::cos(RadFromDeg(k)), std::sin(RadFromDeg(k))));
  isle.lon_lat_deg.back() = isle.lon_lat_deg.front();
  world.shores = {coast, isle};
  return world;
}

// The chip's true shift: where the truth puts its coast point minus where the nominal navigation does.
Eigen::Vector2d TrueShift(const LandmarkChip& chip, const ImageMetadata& truth, const ImageMetadata& nominal) {
  const Geodetic g{RadFromDeg(chip.lon_lat_deg.x()), RadFromDeg(chip.lon_lat_deg.y()), 0.0};
  return truth.Geometry().PixelFromGeodetic(g).pixel - nominal.Geometry().PixelFromGeodetic(g).pixel;
}

// A straight coast measures the shift across it and says it cannot measure
// the one along it; the island measures both.
TEST(Landmarks, AStraightCoastMeasuresTheShiftAcrossItAndAnIslandBoth) {
  const HandWorld world = MakeHandWorld();
  const ImageMetadata nominal = Crop(Msg2IrSegments(), 1650, 300, 300, 320);  // about lon -4..8
  ImageMetadata truth = nominal;
  truth.satellite.attitude.pitch_rad = RadFromArcsec(0.37 * ArcsecPerPixel(nominal));  // 0.37 px west
  truth.satellite.attitude.roll_rad = RadFromArcsec(-0.61 * ArcsecPerPixel(nominal));  // 0.61 px north
  LandSceneOptions scene;
  scene.noise_sigma = 3.0;
  const cv::Mat image = RenderLandScene(truth, world.mask, scene);
  std::vector<LandmarkChip> chips = MeasureLandmarkChips(image, nominal, world.shores);
  int straight = 0, islands = 0;
  for (const LandmarkChip& c : chips) {
    if (c.flag != ChipFlag::kAccepted) continue;
    const Eigen::Vector2d truth_px = TrueShift(c, truth, nominal);
    if (c.island) {
      ++islands;
      EXPECT_NEAR(c.shift_px.x(), truth_px.x(), 0.05);  // the 0.05 px
      EXPECT_NEAR(c.shift_px.y(), truth_px.y(), 0.05);
      EXPECT_LT(c.SigmaAlongPx(), 0.05);
    } else {
      ++straight;
      EXPECT_NEAR(c.ShiftAcrossPx(), truth_px.dot(c.normal_px), 0.05);
      // Along a straight coast the fit has no information: no sigma, or one
      // larger than the search window.
      EXPECT_TRUE(std::isnan(c.SigmaAlongPx()) || c.SigmaAlongPx() > 6.0) << c.SigmaAlongPx();
    }
  }
  EXPECT_EQ(islands, 1);
  // The crop shows lat -4.4..4.4 deg of the meridian, about 320 px: 9 chips of
  // 32 px, less the coast's ends (12 px each) where the run leaves the image.
  EXPECT_GE(straight, 7);
}

// Chips whose pixels include a fill value (space, a provider's mask) are
// never measured.
TEST(Landmarks, AChipOverAFillValueIsMasked) {
  const HandWorld world = MakeHandWorld();
  const ImageMetadata meta = Crop(Msg2IrSegments(), 1650, 300, 300, 320);
  cv::Mat image = RenderLandScene(meta, world.mask, LandSceneOptions{});
  image.colRange(0, 300).setTo(cv::Scalar(0));  // the whole image masked
  const std::vector<LandmarkChip> chips = MeasureLandmarkChips(image, meta, world.shores);
  ASSERT_FALSE(chips.empty());
  for (const LandmarkChip& c : chips) EXPECT_EQ(c.flag, ChipFlag::kMasked);
}

TEST(Landmarks, OptionsOutOfRangeAreInputErrorsNamingTheField) {
  LandmarkOptions o;
  o.search_px = 0.5;
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("search_px must be in [1"), std::string::npos) << e.what();
  }
}

// --- the GSHHG Monte Carlo ------------------------------------------------

struct McCase {
  std::string name;
  ImageMetadata meta;
  cv::Mat clouds;           // a real scene of the same size (its coldest 10 % pasted as cloud), or empty
  double mask_step_deg;     // the land mask's grid in latitude: a sixth to an eighth of a pixel's ground size
  bool pitch_weak = false;  // the coasts in view run east-west
};

struct McResult {
  std::vector<double> chip_z;  // (measured - true) / sigma across the coast, accepted chips
  std::vector<double> pitch_err_px, roll_err_px, pitch_sigma_px;  // scan-angle pixels
  std::vector<double> solution_z;                                 // pitch and roll, (estimate - truth) / sigma
  std::vector<double> yaw_z;                                      // the yaw's, where estimated
  int trials = 0, measured = 0, accepted_chips = 0;
  std::vector<std::string> refusals;  // the trials not measured: why
};

// `image` moved right by dx and down by dy, what leaves one edge coming in at the other.
cv::Mat Rolled(const cv::Mat& image, int dx, int dy) {
  cv::Mat out(image.size(), image.type());
  for (int r = 0; r < image.rows; ++r) {
    const cv::Mat src = image.row(r);
    cv::Mat dst = out.row((r + dy) % image.rows);
    src.colRange(0, image.cols - dx).copyTo(dst.colRange(dx, image.cols));
    if (dx > 0) src.colRange(image.cols - dx, image.cols).copyTo(dst.colRange(0, dx));
  }
  return out;
}

McResult RunMonteCarlo(const McCase& c, int trials, std::uint64_t seed) {
  McResult result;
  const Eigen::Vector4d box = GeographicFootprintDeg(c.meta, 16, 1.0);
  // Longitude steps as long on the ground as the latitude ones at the box's middle.
  const double lon_step = c.mask_step_deg / std::cos(RadFromDeg(std::min(80.0, std::abs(0.5 * (box[2] + box[3])))));
  const LandMask mask = ReadLandMask(box, lon_step, c.mask_step_deg);
  ShorelineQuery query;
  query.box_deg = box;
  const std::vector<Shoreline> shores = ReadShorelines(query);
  const double px_arcsec = ArcsecPerPixel(c.meta);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> blur(0.6, 1.0);
  for (int t = 0; t < trials; ++t) {
    ImageMetadata truth = c.meta;
    truth.satellite.attitude.pitch_rad = RadFromArcsec(0.5 * px_arcsec * normal(rng));
    truth.satellite.attitude.roll_rad = RadFromArcsec(0.5 * px_arcsec * normal(rng));
    truth.satellite.attitude.yaw_rad = RadFromArcsec(30.0 * normal(rng));
    LandSceneOptions scene;
    scene.noise_sigma = 10.0;  // land-sea step 300: a contrast-to-noise of 30
    scene.blur_sigma_px = blur(rng);
    scene.seed = seed + static_cast<std::uint64_t>(t);
    // The real clouds moved by a random whole-pixel offset (wrapping round) each trial: one fixed cloud field
    // biases every trial alike (its yaw error / sigma RMS was 1.42 over 30 Gulf trials, 1.03 without clouds),
    // so the Monte Carlo would measure one cloud field's error, not the spread over cloud fields.
    if (!c.clouds.empty()) {
      std::uniform_int_distribution<int> dx(0, c.clouds.cols - 1), dy(0, c.clouds.rows - 1);
      scene.clouds = Rolled(c.clouds, dx(rng), dy(rng));
    }
    const cv::Mat image = RenderLandScene(truth, mask, scene);
    std::vector<LandmarkChip> chips = MeasureLandmarkChips(image, c.meta, shores);
    const LandmarkSolution sol = SolveLandmarkAttitude(&chips, c.meta);
    ++result.trials;
    for (const LandmarkChip& k : chips)
      if (k.flag == ChipFlag::kAccepted) {
        ++result.accepted_chips;
        result.chip_z.push_back((k.ShiftAcrossPx() - TrueShift(k, truth, c.meta).dot(k.normal_px)) / k.SigmaAcrossPx());
      }
    if (!sol.measured) {
      result.refusals.push_back(sol.why);
      continue;
    }
    ++result.measured;
    const double pitch_err = sol.value_arcsec[0] - ArcsecFromRad(truth.satellite.attitude.pitch_rad);
    const double roll_err = sol.value_arcsec[1] - ArcsecFromRad(truth.satellite.attitude.roll_rad);
    result.pitch_err_px.push_back(pitch_err / px_arcsec);
    result.roll_err_px.push_back(roll_err / px_arcsec);
    result.pitch_sigma_px.push_back(sol.sigma_arcsec[0] / px_arcsec);
    result.solution_z.push_back(pitch_err / sol.sigma_arcsec[0]);
    result.solution_z.push_back(roll_err / sol.sigma_arcsec[1]);
    if (sol.status[2] == ParameterStatus::kEstimated) {  // the yaw, where the chips' spread determines it
      const double yaw_err = sol.value_arcsec[2] - ArcsecFromRad(truth.satellite.attitude.yaw_rad);
      result.yaw_z.push_back(yaw_err / sol.sigma_arcsec[2]);
    }
  }
  return result;
}

double Rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

cv::Mat CropImage(const cv::Mat& image, int x0, int y0, int w, int h) { return image(cv::Rect(x0, y0, w, h)).clone(); }

// The known-truth test: the GSHHG land mask in the shared files'
// geometries (Meteosat-9 segments 4+5 over the Gulf of Guinea and Angola, with
// that image's coldest clouds; the Himawari-8 B11 polar segment over
// Antarctica, with its clouds; a Meteosat full disk at 12 km) with a known
// attitude (pitch and roll 0.5 px, yaw 30" RMS), blur 0.6-1.0 px, noise at a
// contrast-to-noise of 30: pitch and roll within 0.05 px RMS, and the
// solution's and the chips' error / sigma with an RMS in 0.8-1.25.
TEST(Landmarks, TheGshhgLandMaskInTheSharedGeometriesGivesTheAttitudeWithHonestSigmas) {
  const ImageInput msg =
      ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)});
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  ImageMetadata disk = *msg.metadata;
  CgmsParameters p = dynamic_cast<const CgmsGeosSensor*>(disk.sensor.get())->parameters();
  p.cfac /= 4.0, p.lfac /= 4.0, p.coff = 463.5, p.loff = 463.5;
  disk.sensor = std::make_shared<CgmsGeosSensor>(p);
  disk.width_px = disk.height_px = 928;
  const std::vector<McCase> cases = {
      {"Meteosat-9 IR segments 4+5, Gulf of Guinea", Crop(*msg.metadata, 1300, 328, 600, 600),
       CropImage(msg.image, 1300, 328, 600, 600), 0.005},
      {"Himawari-8 B11 polar segment", Crop(*b11.metadata, 800, 0, 1000, b11.metadata->height_px),
       CropImage(b11.image, 800, 0, 1000, b11.metadata->height_px), 0.005, true},
      {"Meteosat full disk at 12 km", disk, cv::Mat(), 0.025},
  };
  std::vector<double> chip_z, solution_z, yaw_z;
  // LIMBUS_MC_TRIALS and LIMBUS_MC_SEED run a longer Monte Carlo with other seeds (docs/accuracy.md's figures).
  const int trials = std::getenv("LIMBUS_MC_TRIALS") ? std::atoi(std::getenv("LIMBUS_MC_TRIALS")) : 6;
  const std::uint64_t seed =
      std::getenv("LIMBUS_MC_SEED") ? std::strtoull(std::getenv("LIMBUS_MC_SEED"), nullptr, 10) : 1000;
  for (size_t i = 0; i < cases.size(); ++i) {
    const McResult r = RunMonteCarlo(cases[i], trials, seed + 100 * i);
    std::printf(
        "%s: %d of %d trials measured, %d accepted chips, pitch error %.3f px RMS, roll %.3f px RMS, "
        "chip error/sigma RMS %.2f, solution's %.2f, yaw's %.2f (%zu estimated)\n",
        cases[i].name.c_str(), r.measured, r.trials, r.accepted_chips, Rms(r.pitch_err_px), Rms(r.roll_err_px),
        Rms(r.chip_z), Rms(r.solution_z), Rms(r.yaw_z), r.yaw_z.size());
    yaw_z.insert(yaw_z.end(), r.yaw_z.begin(), r.yaw_z.end());
    if (cases[i].pitch_weak) {
      // The polar segment's few coasts can all lie under the clouds: such a trial is refused, saying so.
      EXPECT_GE(2 * r.measured, r.trials) << cases[i].name;
      for (const std::string& why : r.refusals) EXPECT_NE(why.find("clear chips"), std::string::npos) << why;
    } else {
      EXPECT_EQ(r.measured, r.trials) << cases[i].name;
    }
    if (cases[i].pitch_weak) {
      // Antarctica's coasts in the polar segment run east-west: they measure
      // the roll (north-south) to 0.05 px but the pitch only to several
      // tenths of a pixel, and the sigma must say so.
      EXPECT_GT(Rms(r.pitch_sigma_px), 0.1) << cases[i].name;
    } else {
      EXPECT_LE(Rms(r.pitch_err_px), 0.05) << cases[i].name;
    }
    EXPECT_LE(Rms(r.roll_err_px), 0.05) << cases[i].name;
    chip_z.insert(chip_z.end(), r.chip_z.begin(), r.chip_z.end());
    solution_z.insert(solution_z.end(), r.solution_z.begin(), r.solution_z.end());
  }
  EXPECT_GE(Rms(chip_z), 0.8);
  EXPECT_LE(Rms(chip_z), 1.25);
  EXPECT_GE(Rms(solution_z), 0.8);
  EXPECT_LE(Rms(solution_z), 1.25);
  // The yaw's sign and sigma (the full disk's chips span it): truth 30" RMS, so a wrong sign would be ~10 sigma.
  ASSERT_GE(yaw_z.size(), 6u);
  EXPECT_LE(Rms(yaw_z), 1.5);
}

}  // namespace
}  // namespace limbus
