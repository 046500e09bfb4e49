// The MAP estimate of the corrections (disk/correction_estimate.h): its
// forward model against ComputeCorrections, its sigmas against the scatter of
// repeated noisy arcs (the 0.8-1.25), the effective point count, the
// masked-edge test on real and simulated limbs, and the quality verdicts on
// the real files of tests/data/realdata.
#include "limbus/disk/correction_estimate.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/disk/corrections.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"

namespace limbus {
namespace {

using Vector5 = Eigen::Matrix<double, 5, 1>;

const BodyEllipsoid kBody = BodyEllipsoid::Wgs84();
const Eigen::Vector3d kP0 = SatelliteState::FromSubsatellitePoint(0.0, 42164e3).position_in_ecef_m;

CorrectionPriors WidePriors(SizeParameter size = SizeParameter::kAltitude) {
  CorrectionPriors p;
  p.pointing_sigma_rad = RadFromArcsec(200.0);
  p.yaw_sigma_rad = RadFromArcsec(600.0);
  p.altitude_sigma_m = 16.7e3;
  p.limb_height_mean_m = 10e3;
  p.limb_height_sigma_m = 10e3;
  p.epsilon_sigma = 1e-4;
  p.size = size;
  return p;
}

TEST(CorrectionEstimate, ForwardModelIsInvertedByComputeCorrections) {
  const ReferenceEllipse ref = ReferenceEllipse::Compute(kBody, kP0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vector5 theta;
    theta << RadFromArcsec(120 * u(rng)), RadFromArcsec(120 * u(rng)), RadFromArcsec(600 * u(rng)), 10e3 * u(rng),
        1.0 + 1e-4 * u(rng);
    const Ellipse e = PredictedLimbEllipse(theta, WidePriors(), kBody, kP0);
    const Corrections c = ComputeCorrections(e, false, kP0, ref, kBody);
    // The cone formula, the lines' stretch and the distance's bisection (200
    // halvings) are exact to round-off. Measured over the 50 trials: pitch and
    // roll 1.3e-13", yaw 1.1e-10" (the near-circle's tilt from its conic),
    // altitude 2.5e-8 m, epsilon 5.6e-16; tolerances about 5x those.
    EXPECT_NEAR(c.pitch_arcsec, ArcsecFromRad(theta[0]), 1e-12);
    EXPECT_NEAR(c.roll_arcsec, ArcsecFromRad(theta[1]), 1e-12);
    EXPECT_NEAR(c.yaw_arcsec, ArcsecFromRad(theta[2]), 5e-10);
    EXPECT_NEAR(c.altitude_m, theta[3], 1.5e-7);
    EXPECT_NEAR(c.scale_epsilon, theta[4], 3e-15);
  }
}

// Points on the limb predicted for `truth`, over position angles [from, to], with Gaussian noise.
std::vector<Eigen::Vector2d> NoisyArc(const Vector5& truth, const CorrectionPriors& priors, double from_rad,
                                      double to_rad, int n, double sigma_m, std::mt19937& rng) {
  const Ellipse e = PredictedLimbEllipse(truth, priors, kBody, kP0);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double t = from_rad + (to_rad - from_rad) * (i + 0.5) / n;
    const Eigen::Vector2d p = e.PointAt(t);
    const Eigen::Vector2d normal = (p - e.centre).normalized();
    out.push_back(p + noise(rng) * normal);
  }
  return out;
}

// Monte Carlo of the estimator alone: 200 noisy arcs, the RMS error over the RMS reported sigma.
// With the shape held, each arc's true yaw and epsilon are drawn from their priors (what the
// priors claim of them): a held value off the truth moves the centre and size of a short arc,
// and the sigmas must say so.
struct Honesty {
  double pitch, roll, size;
};
Honesty MeasureHonesty(double from_deg, double to_deg, SizeParameter size, bool hold_shape) {
  const CorrectionPriors priors = WidePriors(size);
  Vector5 truth;
  truth << RadFromArcsec(30), RadFromArcsec(-20), 0.0, size == SizeParameter::kAltitude ? 3e3 : 12e3, 1.0;
  std::mt19937 rng(11);
  double e2[3] = {}, s2[3] = {};
  const int trials = 200;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < trials; ++k) {
    if (hold_shape) truth[2] = priors.yaw_sigma_rad * unit(rng), truth[4] = 1.0 + priors.epsilon_sigma * unit(rng);
    const auto pts = NoisyArc(truth, priors, RadFromDeg(from_deg), RadFromDeg(to_deg), 800, 300.0, rng);
    Vector5 start;
    start << 0, 0, 0, size == SizeParameter::kAltitude ? 0.0 : 10e3, 1.0;
    const CorrectionEstimate est = EstimateCorrections(pts, priors, kBody, kP0, start, hold_shape);
    EXPECT_TRUE(est.ok) << est.message;
    const size_t slot = size == SizeParameter::kAltitude ? 3 : 5;
    const double err[3] = {est.value[0] - 30.0, est.value[1] + 20.0, est.value[slot] - truth[3]};
    const double sig[3] = {est.sigma[0], est.sigma[1], est.sigma[slot]};
    for (int i = 0; i < 3; ++i) e2[i] += err[i] * err[i], s2[i] += sig[i] * sig[i];
  }
  return {std::sqrt(e2[0] / s2[0]), std::sqrt(e2[1] / s2[1]), std::sqrt(e2[2] / s2[2])};
}

TEST(CorrectionEstimate, SigmasMatchTheScatterOnFullAndPartialArcs) {
  // The bar: the reported sigma within 0.8-1.25 of the Monte Carlo scatter. With 200 trials
  // the ratio itself scatters by 1/sqrt(400) = 5 %.
  struct Case {
    const char* name;
    double from_deg, to_deg;
    SizeParameter size;
    bool hold_shape;
  };
  const Case cases[] = {{"full disk, altitude", -180, 180, SizeParameter::kAltitude, false},
                        {"70 deg south cap, limb height", 55, 125, SizeParameter::kLimbHeight, true},
                        {"quarter, altitude", 90, 180, SizeParameter::kAltitude, true}};
  for (const Case& c : cases) {
    const Honesty h = MeasureHonesty(c.from_deg, c.to_deg, c.size, c.hold_shape);
    std::printf("[ honesty  ] %s: error/sigma pitch %.2f, roll %.2f, size %.2f\n", c.name, h.pitch, h.roll, h.size);
    for (const double r : {h.pitch, h.roll, h.size}) {
      EXPECT_GT(r, 0.8) << c.name;
      EXPECT_LT(r, 1.25) << c.name;
    }
  }
}

TEST(CorrectionEstimate, WhatTheArcCannotDetermineStaysAtItsPrior) {
  const CorrectionPriors priors = WidePriors(SizeParameter::kLimbHeight);
  Vector5 truth;
  truth << 0, 0, 0, 12e3, 1.0;
  std::mt19937 rng(5);
  // A 20 deg arc: the centre and the size trade off along the arc's normal.
  const auto pts = NoisyArc(truth, priors, RadFromDeg(80), RadFromDeg(100), 300, 3000.0, rng);
  Vector5 start;
  start << 0, 0, 0, 10e3, 1.0;
  const CorrectionEstimate est = EstimateCorrections(pts, priors, kBody, kP0, start, true);
  ASSERT_TRUE(est.ok);
  EXPECT_EQ(est.status[2], ParameterStatus::kPrior);  // yaw held
  EXPECT_EQ(est.status[4], ParameterStatus::kPrior);  // epsilon held
  EXPECT_EQ(est.status[3], ParameterStatus::kFixed);  // the altitude: the limb height is estimated
  EXPECT_NEAR(est.sigma[2], 600.0, 1e-6);
  EXPECT_EQ(est.status[5], ParameterStatus::kPrior);  // 3 km of noise on 20 deg: the size is the prior's
  EXPECT_LT(std::fabs(est.value[5] - 10e3), 10e3);
}

TEST(CorrectionEstimate, EffectivePointCountOfWhiteAndCorrelatedResiduals) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> white(4000), ar(4000);
  double x = 0.0;
  for (size_t i = 0; i < white.size(); ++i) {
    white[i] = g(rng);
    x = 0.9 * x + std::sqrt(1 - 0.81) * g(rng);
    ar[i] = x;
  }
  EXPECT_GT(EffectivePointCount(white), 0.8 * 4000);
  // AR(1) with rho = 0.9: N (1 - rho) / (1 + rho) = N / 19.
  EXPECT_NEAR(EffectivePointCount(ar) / (4000.0 / 19.0), 1.0, 0.35);
}

TEST(CorrectionEstimate, MaskedEdgeOnMeteosatNotOnHimawariNorOnRenders) {
  using test::RealFile;
  struct Case {
    std::vector<std::filesystem::path> files;
    EdgeType expected;
  };
  const Case cases[] = {{{RealFile(test::kMsg4), RealFile(test::kMsg5)}, EdgeType::kMasked},
                        {{RealFile(test::kB11)}, EdgeType::kLimb}};
  for (const Case& c : cases) {
    const ImageInput in = ReadImageInput(c.files);
    DiskPipelineOptions o;
    o.estimate = SizeParameter::kLimbHeight;
    const DiskReport r = RunDiskPipeline(in.image, *in.metadata, o);
    EXPECT_EQ(r.edge.edge, c.expected) << c.files.front() << ": masked share " << r.edge.masked_share;
  }
  // The simulator's noisy IR disk and a noise-free area-sampled flat disk are limbs.
  for (const DiskScenario& sc : {test::SmallScenario(), test::FlatBrightDisk()}) {
    const SimulatedDisk sim = SimulateDisk(sc);
    const DiskReport r = RunDiskPipeline(sim.image, sim.metadata);
    EXPECT_EQ(r.edge.edge, EdgeType::kLimb) << "masked share " << r.edge.masked_share;
  }
}

}  // namespace
}  // namespace limbus
