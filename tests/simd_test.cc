// The hand-written kernels' two levels (limbus/common/simd.h): SSE2 and AVX2
// give the same bits. The rule (17) gather sums in the order its header fixes
// (lane i % 4, lanes (0 + 2) + (1 + 3)), tested against that order written
// out one value at a time, and the disk pipeline gives the same report either way.
#include "limbus/common/simd.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "disk/local_arc_gather.h"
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
  std::vector<SimdLevel> levels{SimdLevel::kBaseline};
  if (SupportedSimdLevel() == SimdLevel::kAvx2) levels.push_back(SimdLevel::kAvx2);
  return levels;
}

TEST(SimdLevel, SetNeverAsksForMoreThanTheProcessorHas) {
  SimdLevelGuard guard;
  SetSimdLevel(SimdLevel::kBaseline);
  EXPECT_EQ(ActiveSimdLevel(), SimdLevel::kBaseline);
  SetSimdLevel(SimdLevel::kAvx2);
  EXPECT_EQ(ActiveSimdLevel(), SupportedSimdLevel());
}

// The gather's terms for one neighbour, as local_arc_gather.h defines them.
struct Terms {
  double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double t = 0, n = 0;
  bool inside = false;
};

Terms TermsOf(double x, double y, const internal::NeighbourFrame& f) {
  Terms out;
  const double dx = x - f.cx, dy = y - f.cy;
  out.t = f.tx * dx + f.ty * dy, out.n = f.nx * dx + f.ny * dy;
  out.inside = dx * dx + dy * dy < f.r_o2;
  if (!out.inside) return out;  // +0 terms, as the kernels' masks give
  const double t2 = out.t * out.t;
  const double v[8] = {out.t, t2, t2 * out.t, t2 * t2, out.n, out.n * out.t, out.n * t2, 1.0};
  for (int k = 0; k < 8; ++k) out.v[k] = v[k];
  return out;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(LocalArcGather, SumsInTheOrderTheHeaderFixes) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> spread(-1.3e5, 1.3e5);  // metres about the point: some beyond r_o
  const double r_o = 1.0e5;
  for (std::size_t m = 0; m <= 70; ++m) {
    const double angle = 0.1 * static_cast<double>(m);
    const double cx = 6.4e6 * std::cos(angle), cy = 6.4e6 * std::sin(angle);
    const internal::NeighbourFrame f{
        cx, cy, r_o * r_o, std::sin(angle) / r_o, -std::cos(angle) / r_o, std::cos(angle) / r_o, std::sin(angle) / r_o};
    std::vector<double> x(m), y(m);
    for (std::size_t i = 0; i < m; ++i) x[i] = cx + spread(rng), y[i] = cy + spread(rng);
    if (m > 9) x[5] = std::numeric_limits<double>::quiet_NaN();  // a NaN neighbour is outside
    // The order written out: lane i % 4 from 0, then (0 + 2) + (1 + 3).
    const std::size_t m4 = m - m % 4;
    double lane[4][8] = {};
    bool all_expected = true;
    for (std::size_t i = 0; i < m4; ++i) {
      const Terms terms = TermsOf(x[i], y[i], f);
      all_expected = all_expected && terms.inside;
      for (int k = 0; k < 8; ++k) lane[i % 4][k] += terms.v[k];
    }
    for (SimdLevel level : SupportedLevels()) {
      std::vector<double> t(m), n(m);
      std::vector<std::uint8_t> inside(m);
      double sums[8];
      bool all_inside = false;
      const std::size_t done =
          internal::GatherFour(level, x.data(), y.data(), m, f, t.data(), n.data(), inside.data(), sums, &all_inside);
#if defined(__SSE2__)
      ASSERT_EQ(done, m4) << m;
      EXPECT_EQ(all_inside, all_expected) << m;
      for (int k = 0; k < 8; ++k)
        EXPECT_TRUE(SameBits(sums[k], (lane[0][k] + lane[2][k]) + (lane[1][k] + lane[3][k])))
            << "sum " << k << " of " << m << " neighbours at level " << static_cast<int>(level);
      for (std::size_t i = 0; i < m4; ++i) {
        const Terms terms = TermsOf(x[i], y[i], f);
        const double t_want = terms.inside ? terms.t : 0.0, n_want = terms.inside ? terms.n : 0.0;
        EXPECT_TRUE(SameBits(t[i], t_want) && SameBits(n[i], n_want)) << i << " of " << m;
        EXPECT_EQ(inside[i] != 0, terms.inside) << i << " of " << m;
      }
#else
      EXPECT_EQ(done, 0u);  // the caller sums them all
#endif
    }
  }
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
// and residuals, the fit and the corrections, to the bit.
TEST(SimdLevel, DiskPipelineGivesTheSameReportAtEitherLevel) {
  if (SupportedSimdLevel() != SimdLevel::kAvx2) GTEST_SKIP() << "this processor has no AVX2: one level only";
  SimdLevelGuard guard;
  DiskScenario sc = test::SmallScenario();
  sc.noise.impulse_share = 2e-3;  // impulse pixels on the limb: rule (17)'s refits have something to reject
  const SimulatedDisk sim = SimulateDisk(sc);
  SetSimdLevel(SimdLevel::kBaseline);
  const DiskReport baseline = RunDiskPipeline(sim.image, sim.metadata);
  SetSimdLevel(SimdLevel::kAvx2);
  const DiskReport avx2 = RunDiskPipeline(sim.image, sim.metadata);
  ASSERT_EQ(baseline.points.size(), avx2.points.size());
  ASSERT_GT(baseline.counts.at(PointFlag::kLocalCircle17), 0) << "rule (17) rejected nothing: a weak test";
  for (std::size_t i = 0; i < baseline.points.size(); ++i) {
    const EdgePointRecord &a = baseline.points[i], &b = avx2.points[i];
    EXPECT_EQ(a.flag, b.flag) << i;
    EXPECT_TRUE(SameBits(a.pixel.x(), b.pixel.x()) && SameBits(a.pixel.y(), b.pixel.y())) << i;
    EXPECT_TRUE(SameBits(a.residual_m, b.residual_m)) << i;
  }
  const Corrections &ca = baseline.corrections, &cb = avx2.corrections;
  EXPECT_TRUE(SameBits(ca.pitch_arcsec, cb.pitch_arcsec));
  EXPECT_TRUE(SameBits(ca.roll_arcsec, cb.roll_arcsec));
  EXPECT_TRUE(SameBits(ca.yaw_arcsec, cb.yaw_arcsec));
  EXPECT_TRUE(SameBits(ca.altitude_m, cb.altitude_m));
  EXPECT_TRUE(SameBits(ca.scale_epsilon, cb.scale_epsilon));
}

}  // namespace
}  // namespace limbus
