// The disk pipeline stage by stage on synthetic truth, its failure modes, and
// end to end on the sample scenarios.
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

std::vector<EdgePointRecord> CleanLimb(const Ellipse& e, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<EdgePointRecord> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = e.PointAt(2 * kPi * i / n);
    EdgePointRecord r;
    r.aux_m = p + noise(rng) * (p - e.centre).normalized();
    out.push_back(r);
  }
  return out;
}

// The texture statistic of the edge points: structure (here levels constant
// over runs of 50, like a limb's texture over many neighbouring points) is
// counted, white noise is not.
TEST(Statistics, RobustVarianceAboveNoiseCountsStructureNotNoise) {
  std::mt19937 rng(7);
  std::normal_distribution<double> level(0.0, 0.2), noise(0.0, 0.05);
  std::vector<double> structured, white, levels;
  for (int block = 0; block < 1000; ++block) {
    levels.push_back(level(rng));
    for (int k = 0; k < 50; ++k) {
      structured.push_back(levels.back() + noise(rng));
      white.push_back(noise(rng));
    }
  }
  const CentreAndScale truth = MeanAndDeviationOfFinite(levels);
  const double v = RobustVarianceAboveNoise(structured, 4), w = RobustVarianceAboveNoise(white, 4);
  std::printf("[ texture  ] structure variance %.5f (levels drawn: %.5f), white noise %.6f (its variance 0.0025)\n", v,
              truth.scale * truth.scale, w);
  // 8 % of the lag-4 differences straddle a level change (the robust scale
  // sets them aside), and the robust variance of a Gaussian sample of 50 000
  // is good to ~1 %: within 5 % (measured 1.4 %).
  EXPECT_NEAR(v, truth.scale * truth.scale, 0.05 * truth.scale * truth.scale);
  EXPECT_LT(w, 0.1 * 0.0025);
  EXPECT_EQ(RobustVarianceAboveNoise({1.0, 2.0, 3.0}, 4), 0.0);
  // The scale it hands back is the values' own robust scale, NaN when it took none.
  double scale = 0.0;
  EXPECT_EQ(RobustVarianceAboveNoise(structured, 4, &scale), v);
  EXPECT_EQ(scale, RobustCentreAndScale(structured, {}).scale);
  RobustVarianceAboveNoise({1.0, 2.0, 3.0}, 4, &scale);
  EXPECT_TRUE(std::isnan(scale));
}

// The run length of the texture term against sequences whose run is known: a
// structure constant over blocks of L values (each block's level drawn
// anew, so a mean over many blocks has the variance tau^2 L / N + noise / N:
// the run is L) plus white noise, and white noise over independent levels (L
// = 1). 16384 values; the batch-means estimate from B-value blocks has a
// relative standard error of sqrt(2 / (N / B)) (0.18 at B = 256, 0.36 at 1024)
// and the estimator takes the largest over B = 16 ... 2048 of those at or past L:
// within a factor 0.45-2.1 of L (3 standard errors of the 1024-value blocks up,
// of the 256-value ones down). The autocorrelation's first zero alone gives L
// for such blocks too; on the two-scale sequence (blocks of 1024 under blocks
// of 16 four times as strong) it gives less (printed, not asserted: 0.57 of the
// run with this seed, the block means 0.71).
TEST(Statistics, StructureRunLengthRecoversTheBlockLength) {
  std::mt19937 rng(20261216);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto blocks = [&](int run, double tau, double noise) {
    std::vector<double> q;
    double level = 0.0;
    for (int i = 0; i < 16384; ++i) {
      if (i % run == 0) level = tau * unit(rng);
      q.push_back(level + noise * unit(rng));
    }
    return q;
  };
  for (const int run : {1, 64, 256}) {
    const double tau = 1.0, noise = 0.5;
    const double got = StructureRunLength(blocks(run, tau, noise), tau * tau, tau * tau + noise * noise);
    std::printf("[ runs     ] blocks of %d: run %.1f\n", run, got);
    EXPECT_GE(got, 0.45 * run) << run;
    EXPECT_LE(got, 2.1 * run) << run;
  }
  // Two scales: short blocks of 16 (variance 0.8) over long ones of 1024
  // (variance 0.2): the run is (0.8 x 16 + 0.2 x 1024) / 1 = 217.6.
  std::vector<double> two = blocks(16, std::sqrt(0.8), 0.0), slow = blocks(1024, std::sqrt(0.2), 0.0);
  const std::vector<double> noise = blocks(1, 0.5, 0.0);
  for (std::size_t i = 0; i < two.size(); ++i) two[i] += slow[i] + noise[i];
  const double expected = 0.8 * 16 + 0.2 * 1024;
  const double got = StructureRunLength(two, 1.0, 1.25);
  const double first_zero_only = static_cast<double>(two.size()) / EffectivePointCount(two);
  std::printf("[ runs     ] two scales: run %.1f (expected %.1f; first zero only %.1f)\n", got, expected,
              first_zero_only);
  EXPECT_GE(got, 0.45 * expected);
  EXPECT_LE(got, 2.1 * expected);
}

const Ellipse kLimb{{3000.0, -2000.0}, 6452000.0, 6430000.0, 0.0};

TEST(OutlierRules, Radius16RejectsPointsOutsideTheAnnulus) {
  auto pts = CleanLimb(kLimb, 4000, 300.0, 1);
  pts[10].aux_m *= 0.9;   // 645 km inside: a terminator or a cloud edge
  pts[20].aux_m *= 1.05;  // outside: a star
  RejectByRadius16(pts, 6.3e6, 6.6e6);
  EXPECT_EQ(pts[10].flag, PointFlag::kRadius16);
  EXPECT_EQ(pts[20].flag, PointFlag::kRadius16);
  EXPECT_EQ(std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kKept; }), 3998);
}

// The paper's form of (17): a local circle and the mean and standard
// deviation of G and R. A point 30 km off the limb bends every circle of its
// neighbourhood, but its own circle's centre leaves the direction to (0, 0)
// furthest: it is flagged, and a clean limb's points stay (3 standard
// deviations keep 99.7 % of Gaussian values; neighbouring circles share most
// of their points, so allow 3 % for the sampling of that share).
TEST(OutlierRules, PapersLocalCircle17FlagsASpikeAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 6000, 200.0, 3);
  pts[3000].aux_m += 30e3 * pts[3000].aux_m.normalized();
  RejectByLocalCircle17(pts, 150e3);
  EXPECT_EQ(pts[3000].flag, PointFlag::kLocalCircle17);
  const auto rejected =
      std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kLocalCircle17; });
  EXPECT_LT(rejected, 0.03 * 6000);
}

TEST(OutlierRules, LocalCircle17RejectsAWrongCurvatureAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 6000, 200.0, 2);
  // A short arc of a small circle (a cloud top on the limb, 40 km across) replaces 20 points.
  const Eigen::Vector2d at = kLimb.PointAt(1.0);
  const Eigen::Vector2d out = (at - kLimb.centre).normalized(), along(-out.y(), out.x());
  for (int k = 0; k < 20; ++k) {
    const double t = -1.2 + 2.4 * k / 19.0;
    pts[static_cast<size_t>(950 + k)].aux_m = at + 20e3 * (std::sin(t) * along + (std::cos(t) - 0.5) * out);
  }
  // r_o = 150 km: the limb's sagitta over it (1.7 km) stands well above the 200 m noise.
  RejectByLocalShape17(pts, 150e3);
  int bump_rejected = 0, far_rejected = 0, far = 0;
  for (int k = 0; k < 20; ++k) bump_rejected += pts[static_cast<size_t>(950 + k)].flag == PointFlag::kLocalCircle17;
  // Clean points farther than r_o (23 points) from the bump, whose local fits never
  // see it: two features at 3 sigma reject 0.54 % of Gaussian points; neighbouring
  // fits share most of their ~46 points, so the limb's 6000 give some 130
  // independent values and 3 standard errors are 3 sqrt(0.0054 / 130) = 1.9 %.
  for (size_t k = 0; k < pts.size(); ++k) {
    if (k + 23 >= 950 && k < 970 + 23) continue;
    ++far;
    far_rejected += pts[k].flag == PointFlag::kLocalCircle17;
  }
  EXPECT_GE(bump_rejected, 15);
  EXPECT_LT(far_rejected, (0.0054 + 0.019) * far);  // clean limb points stay
}

// The share of a clean limb's points rule (17) rejects is what two 3-sigma
// tests reject of Gaussian features, 0.54 %, on limbs whose centre is off the
// reference's by up to 46 km (about 4' of pointing) and tilted by up to
// 0.23 deg: the normal's lean off the radius that both give (a sinusoid in
// position angle, 10x a local fit's angle noise) is not taken for outliers.
// 20 limbs of 6000 points, each some 130 independent neighbourhoods: one
// standard error is sqrt(0.0054 / 2600) = 0.14 %, three 0.43 % (the rule with
// local circles: 1.05 %).
TEST(OutlierRules, LocalCircle17RejectsTheGaussianShareOfCleanOffCentreLimbs) {
  for (bool per_point_sigma : {false, true}) {
    long long rejected = 0, total = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      const Ellipse limb{
          {3000.0 + 20e3 * (seed % 3), -2000.0 - 15e3 * (seed % 2)}, 6452000.0, 6430000.0, 0.001 * (seed % 5)};
      auto pts = CleanLimb(limb, 6000, 200.0, seed);
      RejectByLocalShape17(pts, 150e3, per_point_sigma);
      for (const auto& p : pts) rejected += p.flag == PointFlag::kLocalCircle17, ++total;
    }
    const double rate = static_cast<double>(rejected) / static_cast<double>(total);
    std::printf("[ rule 17 ] per-point sigma %d: %.2f %% of clean off-centre limbs rejected\n", per_point_sigma,
                100 * rate);
    EXPECT_GT(rate, 0.0054 - 0.0043) << per_point_sigma;
    EXPECT_LT(rate, 0.0054 + 0.0043) << per_point_sigma;
  }
}

// A clean limb whose points are twice as dense at some position angles as at
// others (area-mode points on a pixel grid: one per line or column near the
// axes, fewer at 45 deg) and carry a few spikes: the robust rule (17) judges
// each point by its own local fit's sigma and fits past the spikes, so it
// keeps the clean points of the sparse arcs. Bound: two features tested at 3
// sigma reject 0.54 % of Gaussian points; the features of neighbours share
// most of their points (about 100 per neighbourhood, so 10 limbs of 4200
// points give some 420 independent values), which puts 3 standard errors at
// 3 sqrt(0.0054 / 420) = 1.1 %: the rate must stay under 1.7 %. With one
// scale for all points, 8.5 % fell out.
TEST(OutlierRules, LocalCircle17KeepsCleanPointsWhereThePointsAreSparse) {
  long long clean = 0, rejected = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, 200.0);
    std::vector<EdgePointRecord> pts;
    for (double t = 0; t < 2 * kPi;) {
      EdgePointRecord r;
      const Eigen::Vector2d p = kLimb.PointAt(t);
      r.aux_m = p + noise(rng) * (p - kLimb.centre).normalized();
      pts.push_back(r);
      t += 2 * kPi / 6000.0 * (1.0 + 0.5 * (1.0 - std::cos(4 * t)));  // density 1x to 2x every 90 deg
    }
    for (size_t k = 50; k < pts.size(); k += 400) pts[k].aux_m *= 1.0 + 3000.0 / 6.45e6;  // 3 km spikes
    RejectByLocalShape17(pts, 150e3, true);
    for (size_t k = 0; k < pts.size(); ++k) {
      if (k >= 50 && (k - 50) % 400 == 0) continue;
      ++clean;
      rejected += pts[k].flag == PointFlag::kLocalCircle17;
    }
  }
  const double rate = static_cast<double>(rejected) / static_cast<double>(clean);
  std::printf("[ rule 17 ] %lld of %lld clean points rejected (%.2f %%)\n", rejected, clean, 100 * rate);
  EXPECT_LT(rate, 0.017);
}

TEST(OutlierRules, Fourier18RejectsRadialSpikesAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 5000, 300.0, 3);
  for (int k = 0; k < 30; ++k) pts[static_cast<size_t>(100 * k + 7)].aux_m *= 1.0 + 4000.0 / 6.45e6;  // 4 km spikes
  RejectByFourier18(pts, 4, 3);
  int spikes = 0;
  for (int k = 0; k < 30; ++k) spikes += pts[static_cast<size_t>(100 * k + 7)].flag == PointFlag::kFourier18;
  EXPECT_EQ(spikes, 30);
  const auto rejected =
      std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kFourier18; });
  EXPECT_LT(rejected, 30 + 50);  // about 0.3 % of clean Gaussian points per pass at 3 sigma
}

// The flags of RejectByFourier18's passes on `pts` solved by an SVD (Eigen's
// BDCSVD, a solver of its own); `near_limit` counts the points whose residual
// lies within 1 % of the 3-sigma limit, and `rcond` is the first pass's
// normal matrix's reciprocal condition.
std::vector<PointFlag> Fourier18BySvd(const std::vector<EdgePointRecord>& pts, int terms, int* near_limit,
                                      double* rcond) {
  std::vector<PointFlag> want(pts.size(), PointFlag::kKept);
  std::vector<size_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::MatrixXd basis(static_cast<Eigen::Index>(idx.size()), 2 * terms + 1);
    Eigen::VectorXd radius(basis.rows());
    for (size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector2d& p = pts[idx[k]].aux_m;
      const double phi = std::atan2(p.y(), p.x());
      const auto row = static_cast<Eigen::Index>(k);
      radius[row] = p.norm();
      basis(row, 0) = 1.0;
      for (int j = 1; j <= terms; ++j) basis(row, 2 * j - 1) = std::cos(j * phi), basis(row, 2 * j) = std::sin(j * phi);
    }
    if (pass == 0) *rcond = Eigen::LDLT<Eigen::MatrixXd>(Eigen::MatrixXd(basis.transpose() * basis)).rcond();
    const Eigen::VectorXd coef = basis.bdcSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(radius);
    const Eigen::VectorXd residual = radius - basis * coef;
    const std::vector<double> d(residual.data(), residual.data() + residual.size());
    const CentreAndScale stats = RobustCentreAndScale(d, MeanAndDeviationOfFinite(d));
    std::vector<size_t> kept;
    for (size_t k = 0; k < idx.size(); ++k) {
      const double z = std::abs(d[k] - stats.centre) / (3 * stats.scale);
      *near_limit += std::abs(z - 1.0) < 0.01;
      if (z > 1.0) {
        want[idx[k]] = PointFlag::kFourier18;
      } else {
        kept.push_back(idx[k]);
      }
    }
    if (kept.size() == idx.size()) break;
    idx.swap(kept);
  }
  return want;
}

// On a short arc the series' terms are nearly dependent (Himawari-8 B11's
// southern segment, 72 deg of limb: a reciprocal condition of 1.4e-13 of the
// normal matrix, whose LDLT moved the residuals by 0.3 % of the 3-sigma limit
// with the summation order alone, and flagged other points). The rule's flags
// are those of the same passes solved by an SVD, not rounding's. Here 45 deg
// arcs of 3000 points (reciprocal condition below 1e-15): the normal
// equations' LDLT flagged 34 of the 60000 points otherwise.
TEST(OutlierRules, Fourier18OnAShortArcFlagsWhatAnSvdSolutionFlags) {
  constexpr int kPoints = 3000, kTerms = 4, kArcs = 20;
  int differ = 0, near_limit = 0;
  for (unsigned seed = 1; seed <= kArcs; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, 1000.0);
    std::vector<EdgePointRecord> pts;
    for (int i = 0; i < kPoints; ++i) {
      const double t = -kPi / 2 + (i / (kPoints - 1.0) - 0.5) * RadFromDeg(45.0);
      const Eigen::Vector2d p = kLimb.PointAt(t);
      EdgePointRecord r;
      r.aux_m = p + (noise(rng) + (i % 50 == 0 ? 8000.0 : 0.0)) * (p - kLimb.centre).normalized();  // 8 km spikes
      pts.push_back(r);
    }
    double rcond = 0.0;
    const std::vector<PointFlag> want = Fourier18BySvd(pts, kTerms, &near_limit, &rcond);
    EXPECT_LT(rcond, 1e-8) << "seed " << seed << ": not the ill-conditioned case";
    EXPECT_GE(std::count(want.begin(), want.end(), PointFlag::kFourier18), kPoints / 50) << "the spikes";
    RejectByFourier18(pts, kTerms, 3);
    for (size_t i = 0; i < pts.size(); ++i) differ += pts[i].flag != want[i];
  }
  std::printf("[ rule 18 ] %d of %d points flagged otherwise than by the SVD (%d within 1 %% of the limit)\n", differ,
              kPoints * kArcs, near_limit);
  EXPECT_EQ(differ, 0);
  EXPECT_GT(near_limit, 0) << "no point near the limit: the comparison would pass whatever the solve";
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
