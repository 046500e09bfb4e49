// The kernels' levels (limbus/simd.h): portable, SSE2 and AVX2 give the same
// ranks, distances and disk report to the bit (each kernel against its scalar
// loop: tests/kernels/kernels_test.cc).
#include "limbus/simd.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "limbus/common/statistics.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/geometry/conic.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"

namespace limbus {
namespace {

// Restores the level a test changed.
struct SimdLevelGuard {
  SimdLevel before = ActiveSimdLevel();
  ~SimdLevelGuard() { SetSimdLevel(before); }
};

std::vector<SimdLevel> SupportedLevels() {
  std::vector<SimdLevel> levels{SimdLevel::kPortable, SimdLevel::kBaseline};
  if (SupportedSimdLevel() == SimdLevel::kAvx2) levels.push_back(SimdLevel::kAvx2);
  return levels;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(SimdLevel, SetNeverAsksForMoreThanTheProcessorHas) {
  SimdLevelGuard guard;
  SetSimdLevel(SimdLevel::kPortable);
  EXPECT_EQ(ActiveSimdLevel(), SimdLevel::kPortable);
  SetSimdLevel(SimdLevel::kBaseline);
  EXPECT_EQ(ActiveSimdLevel(), SimdLevel::kBaseline);
  SetSimdLevel(SimdLevel::kAvx2);
  EXPECT_EQ(ActiveSimdLevel(), SupportedSimdLevel());
}

// RankValue from a guess (rule (17)'s medians) takes passes over the values
// at the active level: the same value at each, and std::nth_element's, with
// ties (values on a grid of 0.25) and guesses near and far.
TEST(SimdLevel, RankFromAGuessIsTheSameAtEitherLevel) {
  SimdLevelGuard guard;
  std::mt19937 rng(4);
  std::normal_distribution<double> gauss;
  for (std::size_t n = 17; n <= 90; ++n) {
    std::vector<double> v(n);
    for (double& x : v) x = std::round(4.0 * gauss(rng)) / 4.0;
    for (const std::size_t k : {n / 2, n / 4, n - 1}) {
      std::vector<double> sorted = v;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
      for (const double guess : {sorted[k], sorted[k] + 0.3, sorted[k] - 0.6, 40.0}) {
        for (SimdLevel level : SupportedLevels()) {
          SetSimdLevel(level);
          std::vector<double> work = v;
          EXPECT_EQ(RankValue(work.data(), n, k, guess), sorted[k])
              << "n " << n << " k " << k << " guess " << guess << " level " << static_cast<int>(level);
        }
      }
    }
  }
}

// The Sampson distances and their gradients (the fit's and the estimate's
// Jacobians), vectorised two or four points a step: the same bits.
TEST(SimdLevel, SampsonDistancesAndGradientsAreTheSameAtEitherLevel) {
  if (SupportedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "this processor has no AVX2: one level only";
  SimdLevelGuard guard;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-3.2, 3.2), off(-2e4, 2e4);
  const Ellipse e{Eigen::Vector2d(1.2e4, -3.4e4), 6.378e6, 6.357e6, 0.013};
  for (std::size_t n : {0, 1, 3, 4, 5, 7, 64, 1001}) {
    std::vector<Eigen::Vector2d> points(n);
    for (auto& p : points) {
      const double a = angle(rng);
      p = e.centre + Eigen::Vector2d((e.semi_major + off(rng)) * std::cos(a), (e.semi_minor + off(rng)) * std::sin(a));
    }
    std::vector<double> d[2], g[2], plain[2];
    const SimdLevel levels[2] = {SimdLevel::kBaseline, SimdLevel::kAvx2};
    for (int l = 0; l < 2; ++l) {
      SetSimdLevel(levels[l]);
      d[l].resize(n), g[l].resize(5 * n), plain[l].resize(n);
      SampsonDistancesAndGradients(e, points, d[l].data(), g[l].data(), 0.5);
      SampsonDistances(e, points, plain[l].data(), 0.5);
    }
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_TRUE(SameBits(d[0][i], d[1][i]) && SameBits(plain[0][i], plain[1][i])) << i << " of " << n;
      EXPECT_TRUE(SameBits(d[0][i], plain[0][i])) << i << " of " << n;  // the header's promise
      for (std::size_t k = 0; k < 5; ++k) EXPECT_TRUE(SameBits(g[0][5 * i + k], g[1][5 * i + k])) << i << ", " << k;
    }
  }
}

// Everything the report holds that the kernels feed: the points, their flags
// and residuals, the fit and the corrections, to the bit at each level.
TEST(SimdLevel, DiskPipelineGivesTheSameReportAtEachLevel) {
  SimdLevelGuard guard;
  DiskScenario sc = test::SmallScenario();
  sc.noise.impulse_share = 2e-3;  // impulse pixels on the limb: rule (17)'s refits have something to reject
  const SimulatedDisk sim = SimulateDisk(sc);
  SetSimdLevel(SimdLevel::kPortable);
  const DiskReport portable = RunDiskPipeline(sim.image, sim.metadata);
  ASSERT_GT(portable.counts.at(PointFlag::kLocalCircle17), 0) << "rule (17) rejected nothing: a weak test";
  for (SimdLevel level : SupportedLevels()) {
    if (level == SimdLevel::kPortable) continue;
    SetSimdLevel(level);
    const DiskReport other = RunDiskPipeline(sim.image, sim.metadata);
    ASSERT_EQ(portable.points.size(), other.points.size());
    for (std::size_t i = 0; i < portable.points.size(); ++i) {
      const EdgePointRecord &a = portable.points[i], &b = other.points[i];
      EXPECT_EQ(a.flag, b.flag) << i;
      EXPECT_TRUE(SameBits(a.pixel.x(), b.pixel.x()) && SameBits(a.pixel.y(), b.pixel.y())) << i;
      EXPECT_TRUE(SameBits(a.residual_m, b.residual_m)) << i;
    }
    const Corrections &ca = portable.corrections, &cb = other.corrections;
    EXPECT_TRUE(SameBits(ca.pitch_arcsec, cb.pitch_arcsec)) << static_cast<int>(level);
    EXPECT_TRUE(SameBits(ca.roll_arcsec, cb.roll_arcsec));
    EXPECT_TRUE(SameBits(ca.yaw_arcsec, cb.yaw_arcsec));
    EXPECT_TRUE(SameBits(ca.altitude_m, cb.altitude_m));
    EXPECT_TRUE(SameBits(ca.scale_epsilon, cb.scale_epsilon));
  }
}

}  // namespace
}  // namespace limbus
