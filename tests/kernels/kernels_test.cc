// Each kernel of core/src/kernels/kernels.h at each level the processor has
// (portable, SSE2, AVX2) against the scalar loop its comment writes out, to
// the bit: values with NaNs, ties, signed zeros and every length's tail.
#include "kernels/kernels.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "limbus/simd.h"

namespace limbus {
namespace {

std::vector<SimdLevel> KernelLevels() {
  std::vector<SimdLevel> levels{SimdLevel::kPortable, SimdLevel::kBaseline};
  if (SupportedSimdLevel() == SimdLevel::kAvx2) levels.push_back(SimdLevel::kAvx2);
  return levels;
}

// The gather's terms for one neighbour, as kernels.h defines them.
struct Terms {
  double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double t = 0, n = 0;
  bool inside = false;
};

Terms TermsOf(double x, double y, const kernels::NeighbourFrame& f) {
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

bool SameKernelBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(Kernels, GatherSumsInTheOrderTheHeaderFixes) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> spread(-1.3e5, 1.3e5);  // metres about the point: some beyond r_o
  const double r_o = 1.0e5;
  for (std::size_t m = 0; m <= 70; ++m) {
    const double angle = 0.1 * static_cast<double>(m);
    const double cx = 6.4e6 * std::cos(angle), cy = 6.4e6 * std::sin(angle);
    const kernels::NeighbourFrame f{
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
    for (SimdLevel level : KernelLevels()) {
      std::vector<double> t(m), n(m);
      std::vector<std::uint8_t> inside(m);
      double sums[8];
      bool all_inside = false;
      const std::size_t done =
          kernels::GatherFour(level, x.data(), y.data(), m, f, t.data(), n.data(), inside.data(), sums, &all_inside);
      ASSERT_EQ(done, m4) << m;
      EXPECT_EQ(all_inside, all_expected) << m;
      for (int k = 0; k < 8; ++k)
        EXPECT_TRUE(SameKernelBits(sums[k], (lane[0][k] + lane[2][k]) + (lane[1][k] + lane[3][k])))
            << "sum " << k << " of " << m << " neighbours at level " << static_cast<int>(level);
      for (std::size_t i = 0; i < m4; ++i) {
        const Terms terms = TermsOf(x[i], y[i], f);
        const double t_want = terms.inside ? terms.t : 0.0, n_want = terms.inside ? terms.n : 0.0;
        EXPECT_TRUE(SameKernelBits(t[i], t_want) && SameKernelBits(n[i], n_want)) << i << " of " << m;
        EXPECT_EQ(inside[i] != 0, terms.inside) << i << " of " << m;
      }
    }
  }
}

// Values on a grid of 0.5 (ties), with -0 and +0, a NaN in some, for n 0..40.
std::vector<double> GridValues(std::size_t n, std::mt19937& rng, bool with_nan) {
  std::normal_distribution<double> gauss;
  std::vector<double> v(n);
  for (double& x : v) x = std::round(2.0 * gauss(rng)) / 2.0;
  if (n > 3) v[1] = -0.0, v[2] = 0.0;
  if (with_nan && n > 5) v[n - 2] = std::numeric_limits<double>::quiet_NaN();
  return v;
}

TEST(Kernels, PassOverCountsAndBoundsAsTheScalarLoop) {
  std::mt19937 rng(23);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n <= 40; ++n)
    for (const bool with_nan : {false, true}) {
      const std::vector<double> v = GridValues(n, rng, with_nan);
      for (const double t : {0.0, 0.5, -1.0, 0.25, 9.0}) {
        kernels::PassAbout want{0, 0, -kInf, kInf, false};
        for (const double x : v) {
          want.nan = want.nan || std::isnan(x);
          want.below += x < t, want.equal += x == t;
          if (x < t) want.below_max = std::max(want.below_max, x);
          if (x > t) want.above_min = std::min(want.above_min, x);
        }
        for (SimdLevel level : KernelLevels())
          for (const kernels::Pass pass : {kernels::Pass::kAll, kernels::Pass::kUp, kernels::Pass::kDown}) {
            const kernels::PassAbout got = kernels::PassOver(level, pass, v.data(), n, t);
            const auto where = [&] {
              return ::testing::Message() << "n " << n << " t " << t << " level " << static_cast<int>(level) << " pass "
                                          << static_cast<int>(pass);
            };
            EXPECT_EQ(got.equal, want.equal) << where();
            if (pass == kernels::Pass::kAll) {
              EXPECT_EQ(got.below, want.below) << where();
              EXPECT_EQ(got.nan, want.nan) << where();
            }
            // The bounds as values (-0 and +0 are the same value for a rank).
            if (pass != kernels::Pass::kUp) EXPECT_EQ(got.below_max, want.below_max) << where();
            if (pass != kernels::Pass::kDown) EXPECT_EQ(got.above_min, want.above_min) << where();
          }
      }
    }
}

TEST(Kernels, CopyBetweenKeepsTheOrderAndCountsAsTheScalarLoop) {
  std::mt19937 rng(29);
  for (std::size_t n = 0; n <= 40; ++n)
    for (const bool with_nan : {false, true}) {
      const std::vector<double> v = GridValues(n, rng, with_nan);
      const double lo = -0.5, hi = 1.0;
      std::vector<double> want;
      std::size_t below = 0;
      bool nan = false;
      for (const double x : v) {
        below += x < lo, nan = nan || std::isnan(x);
        if (x >= lo && x <= hi) want.push_back(x);
      }
      for (SimdLevel level : KernelLevels()) {
        std::vector<double> out(n);
        const kernels::Between got = kernels::CopyBetween(level, v.data(), n, lo, hi, out.data());
        ASSERT_EQ(got.copied, want.size()) << n;
        EXPECT_EQ(got.below, below) << n;
        EXPECT_EQ(got.nan, nan) << n;
        for (std::size_t i = 0; i < want.size(); ++i) EXPECT_TRUE(SameKernelBits(out[i], want[i])) << i << " of " << n;
      }
    }
}

TEST(Kernels, OutsideBandNamesThePointsTheScalarTestRejects) {
  std::mt19937 rng(31);
  std::normal_distribution<double> gauss;
  const double p[3] = {0.01, -0.2, -0.6};
  for (std::size_t size = 0; size <= 40; ++size) {
    std::vector<double> t(size), n(size);
    for (std::size_t i = 0; i < size; ++i) {
      t[i] = gauss(rng), n[i] = p[0] + t[i] * (p[1] + t[i] * p[2]) + 0.02 * gauss(rng);
      if (i % 7 == 3) n[i] += 0.2;  // outliers
    }
    if (size > 9) n[9] = std::numeric_limits<double>::quiet_NaN();
    const double low = -0.03, high = 0.03;
    std::vector<std::uint32_t> want;
    const std::size_t tested_want = size - size % 4;
    for (std::size_t i = 0; i < tested_want; ++i) {
      const double r = n[i] - (p[0] + t[i] * (p[1] + t[i] * p[2]));
      if (!(r >= low && r <= high)) want.push_back(static_cast<std::uint32_t>(i));
    }
    for (SimdLevel level : KernelLevels()) {
      std::vector<std::uint32_t> out(size);
      std::size_t tested = 99;
      const std::size_t count =
          kernels::OutsideBand(level, t.data(), n.data(), size, p, low, high, out.data(), &tested);
      EXPECT_EQ(tested, tested_want) << size;
      ASSERT_EQ(count, want.size()) << size;
      for (std::size_t k = 0; k < count; ++k) EXPECT_EQ(out[k], want[k]) << size;
    }
  }
}

TEST(Kernels, NormalEquationsSumTheEvenAndOddRowsApartInRowOrder) {
  std::mt19937 rng(37);
  std::normal_distribution<double> gauss;
  for (int cols = 1; cols <= 8; ++cols)
    for (std::size_t rows = 0; rows <= 11; ++rows) {
      std::vector<double> j(rows * static_cast<std::size_t>(cols)), r(rows);
      for (double& x : j) x = gauss(rng);
      for (double& x : r) x = gauss(rng);
      const auto c = static_cast<std::size_t>(cols);
      std::vector<double> want_jtj(c * c), want_jtr(c);
      for (std::size_t a = 0; a < c; ++a) {
        double g[2] = {0, 0};
        for (std::size_t i = 0; i < rows; ++i) g[i % 2] += j[i * c + a] * r[i];
        want_jtr[a] = g[0] + g[1];
        for (std::size_t b = a; b < c; ++b) {
          double h[2] = {0, 0};
          for (std::size_t i = 0; i < rows; ++i) h[i % 2] += j[i * c + a] * j[i * c + b];
          want_jtj[a * c + b] = want_jtj[b * c + a] = h[0] + h[1];
        }
      }
      for (SimdLevel level : KernelLevels()) {
        std::vector<double> jtj(c * c, -1.0), jtr(c, -1.0);
        kernels::NormalEquations(level, j.data(), r.data(), rows, cols, jtj.data(), jtr.data());
        for (std::size_t k = 0; k < c * c; ++k) EXPECT_TRUE(SameKernelBits(jtj[k], want_jtj[k])) << cols << " " << rows;
        for (std::size_t k = 0; k < c; ++k) EXPECT_TRUE(SameKernelBits(jtr[k], want_jtr[k])) << cols << " " << rows;
      }
    }
}

}  // namespace
}  // namespace limbus
