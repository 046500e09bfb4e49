// The disk pipeline stage by stage on synthetic truth, its failure modes, and
// end to end on the sample scenarios (the outlier rules alone: outlier_rules_test.cc).
#include "limbus/disk/disk_pipeline.h"

#include <filesystem>
#include <functional>
#include <numeric>
#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "band_read_checks.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"
#include "test_util.h"

namespace limbus {
namespace {

// Metres per pixel at the limb in the auxiliary plane of a geometry.
double PixelMetres(const ImagingGeometry& g, const Eigen::Vector2d& near_limb_px) {
  return (*g.AuxFromPixel(near_limb_px + Eigen::Vector2d(1, 0)) - *g.AuxFromPixel(near_limb_px)).norm();
}

double DistanceToTruthPx(const EdgePointRecord& p, const SimulatedDisk& sim, double pixel_m) {
  return std::abs(SampsonDistance(sim.truth.apparent_limb_aux_m.ellipse, p.aux_m)) / pixel_m;
}

TEST(DiskPipeline, AreaEdgePointsOfANoiseFreeRenderAreWithinFiveHundredthsOfAPixel) {
  const DiskScenario sc = test::FlatBrightDisk();
  const SimulatedDisk sim = SimulateDisk(sc);
  const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
  const double pixel_m = PixelMetres(sim.metadata.Geometry(), sim.truth.apparent_limb_px.ellipse.PointAt(0.0));
  double worst = 0.0;
  long long n = 0;
  for (const auto& p : r.points) {
    if (p.flag != PointFlag::kKept) continue;
    worst = std::max(worst, DistanceToTruthPx(p, sim, pixel_m));
    ++n;
  }
  EXPECT_GT(n, 1500);  // about one kept point per two pixels of the 2900 px limb at least
  EXPECT_LT(worst, 0.05);
  std::printf("[ edges    ] area mode, noise-free flat disk: %lld points, worst %.4f px from the true limb\n", n,
              worst);
  // Marching squares (linear interpolation) errs by up to 0.09 px on the same box-filtered edge.
  DiskPipelineOptions o;
  o.edge_mode = EdgeMode::kMarchingSquares;
  const DiskReport ms = RunDiskPipeline(sim.image, sim.metadata, o);
  double worst_ms = 0.0, mean_ms = 0.0;
  long long k = 0;
  for (const auto& p : ms.points) {
    if (p.flag != PointFlag::kKept) continue;
    const double d = SampsonDistance(sim.truth.apparent_limb_aux_m.ellipse, p.aux_m) / pixel_m;
    worst_ms = std::max(worst_ms, std::abs(d));
    mean_ms += d;
    ++k;
  }
  EXPECT_GT(worst_ms, 0.06);
  EXPECT_LT(worst_ms, 0.1);
  EXPECT_LT(std::abs(mean_ms / k), 0.005);  // but without bias on average
}

TEST(DiskPipeline, NoiseFreeCorrectionsMatchTheTruth) {
  const SimulatedDisk sim = SimulateDisk(test::FlatBrightDisk());
  const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
  // Measured: 0.0001" and 0.0009", 8 m.
  EXPECT_NEAR(r.corrections.pitch_arcsec, sim.truth.pitch_arcsec, 0.01);
  EXPECT_NEAR(r.corrections.roll_arcsec, sim.truth.roll_arcsec, 0.01);
  EXPECT_NEAR(r.corrections.altitude_m, sim.truth.altitude_m, 30.0);
  EXPECT_NEAR(r.corrections.scale_epsilon, 1.0, 1e-5);
  // The paper's (24) is off by the oblique-cone factor 1 / cos^2 theta = 1.023.
  EXPECT_NEAR(r.corrections.pitch_paper_arcsec / sim.truth.pitch_arcsec, 1.023, 0.003);
  EXPECT_EQ(r.counts.at(PointFlag::kRadius16), 0);
  // A uniformly bright disk is no textured limb: the estimate took the infrared budget, 0.01 px at the limb
  // (to the pixel's size change across the limb, ~1 %).
  EXPECT_FALSE(TexturedLimb(r.limb_texture_share)) << r.limb_texture_share;
  const double pixel_m = PixelMetres(sim.metadata.Geometry(), sim.truth.apparent_limb_px.ellipse.PointAt(0.0));
  EXPECT_NEAR(r.estimate.edge_radial_sigma_m / pixel_m, 0.01, 0.01 * 0.02);
  std::printf("[ noisefree] pitch %+.4f roll %+.4f arcsec, altitude %+.1f m off the truth\n",
              r.corrections.pitch_arcsec - sim.truth.pitch_arcsec, r.corrections.roll_arcsec - sim.truth.roll_arcsec,
              r.corrections.altitude_m - sim.truth.altitude_m);
}

// Issue 11: a reader may read only PipelineWantedPixels (the limb band) and
// leave every other pixel 0; nothing in the pipeline reads outside them, so
// the result is the same to the last bit. Infrared and a lit visible limb
// (per-sector profiles, the twilight cut).
TEST(DiskPipeline, PixelsOutsideTheWantedOnesAreNeverRead) {
  for (const Band band : {Band::kInfrared, Band::kVisible}) {
    DiskScenario sc = test::SmallScenario(band);
    if (band == Band::kVisible) sc.nominal.utc = UtcTime::Parse("2024-03-20T17:30:00Z");  // the west limb lit
    const SimulatedDisk sim = SimulateDisk(sc);
    const auto wanted = PipelineWantedPixels(sim.metadata, {});
    ASSERT_TRUE(wanted.has_value());
    ASSERT_EQ(wanted->size(), static_cast<std::size_t>(sim.image.rows));
    cv::Mat band_only = cv::Mat::zeros(sim.image.size(), sim.image.type());
    long long pixels = 0;
    for (int n = 0; n < sim.image.rows; ++n)
      for (int k = 0; k < (*wanted)[static_cast<std::size_t>(n)].count; ++k) {
        const auto [begin, end] = (*wanted)[static_cast<std::size_t>(n)].spans[static_cast<std::size_t>(k)];
        sim.image.row(n).colRange(begin, end).copyTo(band_only.row(n).colRange(begin, end));
        pixels += end - begin;
      }
    // The band is a small share of the frame (the test is about something).
    EXPECT_LT(pixels, sim.image.total() / 2) << ToString(band);
    const DiskReport full = RunDiskPipeline(sim.image, sim.metadata);
    const DiskReport part = RunDiskPipeline(band_only, sim.metadata);
    test::ExpectSameAsWholeImage(full, part);
  }
}

// The kept points' offset from the true limb: least squares of their signed
// distances (px) on (cos phi, sin phi, 1) -- the centre shift and the radius bias.
Eigen::Vector3d EdgeOffsetFromTruthPx(const DiskReport& r, const SimulatedDisk& sim, double pixel_m) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  const Ellipse& truth = sim.truth.apparent_limb_aux_m.ellipse;
  for (const auto& p : r.points) {
    if (p.flag != PointFlag::kKept) continue;
    const Eigen::Vector2d d = p.aux_m - truth.centre;
    const double phi = std::atan2(d.y(), d.x());
    const Eigen::Vector3d f(std::cos(phi), std::sin(phi), 1.0);
    normal += f * f.transpose();
    rhs += f * SampsonDistance(truth, p.aux_m) / pixel_m;
  }
  return normal.ldlt().solve(rhs);
}

// Issue 16: a textured limb (the Blue Marble under fractal cloud, cold tops in
// infrared) with the paper's strong noise, at a quarter of SEVIRI's resolution:
// the edge points' centre within the paper's 0.5 px of the true limb's in each
// image (before the per-point profile scale: 0.58 px on the full-resolution
// disk). The 0.05 px centre bias is for full 3712^2 disks, a mean over
// cloud fields: limbus_disk_monte_carlo --case textured measures it (0.012 px
// over 20 images). Not asserted, because it does not hold in general: pitch
// and roll within 3 of their reported sigmas -- the sigmas see only part of
// what the texture does to whole arcs (here errors up to 2.8 sigma with the
// estimate's texture term, 3.4 without; on full disks the Monte Carlo's RMS
// error / sigma is 0.91 for roll, 0.97 for pitch, 1.37 for the altitude over
// 100 images).
TEST(DiskPipeline, TexturedLimbsKeepTheEdgeCentreWithinThePapersHalfPixel) {
  const char* kBlueMarble = "/usr/share/xplanet/images/earth.jpg";
  ASSERT_TRUE(std::filesystem::exists(kBlueMarble)) << kBlueMarble << " is missing: run scripts/setup-deps";
  for (int k = 0; k < 4; ++k) {
    DiskScenario sc = test::SmallScenario();
    sc.seed = 100 + static_cast<std::uint64_t>(k);
    sc.scene.space_level = 0.03, sc.scene.disk_level = 0.7, sc.scene.limb_darkening = 0.35;
    sc.scene.texture_path = kBlueMarble;
    sc.scene.texture_map = TextureMap::kEarth;
    sc.scene.texture_strength = 1.0;
    sc.scene.clouds.cover = 0.5;
    sc.noise.impulse_share = 0.01, sc.noise.additive_sigma = 0.02, sc.noise.multiplicative_sigma = 0.05;
    sc.render.psf_sigma_px = 0.5;
    const SimulatedDisk sim = SimulateDisk(sc);
    const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
    const double pixel_m = PixelMetres(sim.metadata.Geometry(), sim.truth.apparent_limb_px.ellipse.PointAt(0.0));
    const Eigen::Vector3d off = EdgeOffsetFromTruthPx(r, sim, pixel_m);
    const double dp = r.corrections.pitch_arcsec - sim.truth.pitch_arcsec,
                 dr = r.corrections.roll_arcsec - sim.truth.roll_arcsec;
    std::printf(
        "[ textured ] seed %llu: edge centre (%+.3f, %+.3f) px, radius %+.3f px; pitch %+.2f\" +- %.2f\", "
        "roll %+.2f\" +- %.2f\"; %lld of %zu points kept (threshold: %s)\n",
        static_cast<unsigned long long>(sc.seed), off.x(), off.y(), off.z(), dp, r.estimate.sigma[0], dr,
        r.estimate.sigma[1], r.counts.at(PointFlag::kKept), r.points.size(), r.segmentation.threshold_source.c_str());
    EXPECT_LT(off.head<2>().norm(), 0.5) << "seed " << sc.seed;
    EXPECT_EQ(r.segmentation.region, "limb band") << "seed " << sc.seed << ": " << r.segmentation.region_note;
  }
}

// Issue 16: the limb profile of a textured limb. Its shape was the median of
// the raw values at each depth 2-6 px, which slides between the clear and the
// cloudy mode as their shares change a little with depth: on these two cloud
// fields of the full-resolution textured scenario a slope of the wrong sign
// put every edge 0.34 and 0.26 px inside the true limb (scripts/edge-truth).
// The shape now comes from each point's samples over their own mean. Bound:
// the radius within the paper's altitude accuracy, 1.5 km of distance, which
// moves the SEVIRI limb by R / (D sqrt(D^2 - R^2)) x 1.5 km = 5.4 urad, 0.065
// of its 83.8 urad pixel (measured +0.006 and +0.001 px). Such a limb is
// textured (its brightness along the limb varies by 0.18-0.53 on these
// renders, far above TexturedLimb's 0.02), and the estimate's radial bias
// budget is the textured infrared limb's, 0.06 px at the limb
// (EdgeRadialSigmaPx): the report gives it in metres.
TEST(DiskPipeline, TexturedLimbsProfileKeepsTheEdgeOnTheLimbsRadius) {
  const auto path = test::SourceDir() / "resources" / "scenarios" / "seviri_ir_textured_scenario.json";
  for (const std::uint64_t seed : {20241215u, 20241221u}) {
    DiskScenario sc = LoadDiskScenario(path.string());
    sc.seed = seed;
    const SimulatedDisk sim = SimulateDisk(sc);
    const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
    const double pixel_m = PixelMetres(sim.metadata.Geometry(), sim.truth.apparent_limb_px.ellipse.PointAt(0.0));
    const Eigen::Vector3d off = EdgeOffsetFromTruthPx(r, sim, pixel_m);
    std::printf("[ textured ] seed %llu: edge centre (%+.3f, %+.3f) px, radius %+.3f px\n",
                static_cast<unsigned long long>(seed), off.x(), off.y(), off.z());
    EXPECT_LT(std::abs(off.z()), 0.065) << "seed " << seed;
    EXPECT_TRUE(TexturedLimb(r.limb_texture_share)) << "seed " << seed << ": share " << r.limb_texture_share;
    EXPECT_GT(r.limb_texture_share, 0.1) << "seed " << seed;
    // The budget in metres over the pixel at the limb: 0.06 to the pixel's size change across the limb (~1 %).
    EXPECT_NEAR(r.estimate.edge_radial_sigma_m / pixel_m, 0.06, 0.06 * 0.02) << "seed " << seed;
  }
}

void ExpectPipelineError(const std::function<void()>& run, const std::string& message, const std::string& what) {
  try {
    run();
    ADD_FAILURE() << "no error for " << what;
  } catch (const DiskPipelineError& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(DiskPipeline, FailureModesGiveTheirMessages) {
  // No disk: an empty (dark) image with valid metadata.
  {
    const DiskScenario sc = test::SmallScenario();
    const cv::Mat dark(928, 928, CV_16U, cv::Scalar(500));
    ExpectPipelineError([&] { RunDiskPipeline(dark, sc.nominal); }, "no disk found", "no error for a dark image");
  }
  // Disk out of frame: a corner crop that the model says holds no disk.
  {
    DiskScenario sc = test::SmallScenario();
    sc.crop = CropWindow{0, 0, 60, 60};
    const SimulatedDisk sim = SimulateDisk(sc);
    ExpectPipelineError([&] { RunDiskPipeline(sim.image, sim.metadata); }, "out of frame",
                        "no error for a frame without the disk");
  }
  // Night: a visible image at local midnight.
  {
    DiskScenario sc = test::SmallScenario(Band::kVisible);
    sc.nominal.utc = UtcTime::Parse("2024-03-20T00:07:00Z");
    const SimulatedDisk sim = SimulateDisk(sc);
    ExpectPipelineError([&] { RunDiskPipeline(sim.image, sim.metadata); }, "night image", "no error at night");
  }
  // Too few points: a crop holding a short piece of the limb.
  {
    DiskScenario sc = test::SmallScenario();
    sc.crop = CropWindow{440, 0, 40, 30};
    const SimulatedDisk sim = SimulateDisk(sc);
    DiskPipelineOptions o;
    o.min_points = 200;
    ExpectPipelineError([&] { RunDiskPipeline(sim.image, sim.metadata, o); }, "too few edge points",
                        "no error for a few points");
  }
  // Size mismatch: the file and its metadata disagree.
  EXPECT_THROW(RunDiskPipeline(cv::Mat(10, 10, CV_8U, cv::Scalar(0)), test::SmallScenario().nominal), InputError);
}

}  // namespace
}  // namespace limbus
