// The shared sample statistics (common/statistics.h): RankValue gives what
// std::nth_element gives, on samples with and without ties, at every rank;
// SortPairs what std::sort gives; AngleOrderKey orders as atan2 does;
// FirstCountWhere says what the division says.
#include "limbus/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "limbus/conventions.h"

namespace limbus {
namespace {

TEST(Statistics, RankValueIsStdNthElementsValueAtEveryRank) {
  std::mt19937 rng(7);
  for (const int distinct : {2, 5, 1000000}) {  // many ties, some, none
    std::uniform_int_distribution<int> value(0, distinct - 1);
    for (std::size_t n = 1; n <= 300; n += n < 40 ? 1 : 37) {
      std::vector<double> sample(n);
      for (double& x : sample) x = 0.25 * value(rng) - 3.0;
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<double> expected = sample, ours = sample;
        std::nth_element(expected.begin(), expected.begin() + static_cast<long>(k), expected.end());
        ASSERT_EQ(RankValue(ours.data(), n, k), expected[k]) << "n " << n << ", k " << k << ", distinct " << distinct;
        std::sort(ours.begin(), ours.end());  // only reordered: the same values
        std::sort(expected.begin(), expected.end());
        ASSERT_EQ(ours, expected);
      }
    }
  }
}

TEST(Statistics, RankValueWithAFirstPivotIsTheSameValue) {
  // Rule (17) passes the last neighbourhood's median as the first pivot: below
  // every value, above every value, equal to some, between two, or NaN (none),
  // the value is std::nth_element's.
  std::mt19937 rng(11);
  for (const int distinct : {3, 1000000}) {
    std::uniform_int_distribution<int> value(0, distinct - 1);
    for (const std::size_t n : {17, 40, 81, 300}) {
      std::vector<double> sample(n);
      for (double& x : sample) x = 0.25 * value(rng) - 3.0;
      const double lo = *std::min_element(sample.begin(), sample.end()),
                   hi = *std::max_element(sample.begin(), sample.end());
      for (const double pivot : {lo - 1.0, lo, sample[n / 3], sample[n / 3] + 0.125, hi, hi + 1.0, std::nan("")})
        for (std::size_t k = 0; k < n; ++k) {
          std::vector<double> expected = sample, ours = sample;
          std::nth_element(expected.begin(), expected.begin() + static_cast<long>(k), expected.end());
          ASSERT_EQ(RankValue(ours.data(), n, k, pivot), expected[k])
              << "n " << n << ", k " << k << ", pivot " << pivot << ", distinct " << distinct;
          std::sort(ours.begin(), ours.end());
          std::sort(expected.begin(), expected.end());
          ASSERT_EQ(ours, expected);
        }
    }
  }
}

TEST(Statistics, RankValueNearItsGuessIsTheSameValue) {
  // A guess a few ranks from k is found by stepping from it (RankNearGuess):
  // guesses at and between the values 0 to 7 ranks either side of k (beyond
  // the 4 steps it takes before it partitions), on samples with many ties,
  // with infinities, and with a NaN (which the steps leave to the partitions).
  std::mt19937 rng(13);
  const double inf = std::numeric_limits<double>::infinity();
  for (const int distinct : {3, 12, 1000000})
    for (const std::size_t n : {17, 33, 64, 81})
      for (const int extra : {0, 1, 2}) {  // none; -inf and +inf; a NaN
        std::uniform_int_distribution<int> value(0, distinct - 1);
        std::vector<double> sample(n);
        for (double& x : sample) x = 0.25 * value(rng) - 3.0;
        if (extra == 1) sample[1] = inf, sample[n / 2] = -inf, sample[n - 2] = inf;
        if (extra == 2) sample[n / 3] = std::nan("");
        std::vector<double> sorted = sample;
        std::sort(sorted.begin(), sorted.end(), [](double a, double b) { return a < b || (a == a && b != b); });
        for (std::size_t k = 0; k < n; ++k) {
          std::vector<double> expected = sample;
          std::nth_element(expected.begin(), expected.begin() + static_cast<long>(k), expected.end());
          for (int offset = -7; offset <= 7; ++offset) {
            const long at = std::clamp(static_cast<long>(k) + offset, 0L, static_cast<long>(n) - 1);
            const double near = sorted[static_cast<std::size_t>(at)];
            if (!std::isfinite(near)) continue;
            for (const double guess : {near, near + 0.125, near - 0.125}) {
              std::vector<double> ours = sample;
              const double got = RankValue(ours.data(), n, k, guess);
              if (extra == 2) {  // a NaN: std::nth_element's order, unspecified; a member of the sample
                EXPECT_TRUE(std::isnan(got) || std::find(sample.begin(), sample.end(), got) != sample.end());
                continue;
              }
              ASSERT_EQ(got, expected[k]) << "n " << n << ", k " << k << ", guess " << guess << ", distinct "
                                          << distinct << ", infinities " << (extra == 1);
              std::sort(ours.begin(), ours.end());
              ASSERT_EQ(ours, sorted);  // the same values
            }
          }
        }
      }
}

TEST(Statistics, RankValueOfLargeSamplesIsStdNthElementsValue) {
  // From 4096 values the rank is taken among those between two ranks of an
  // evenly spaced sample (RankBySample): at the ends and the middle, with
  // ties, infinities, sorted and periodic orders (a sample that is not
  // representative), and with a NaN (left to the partitions).
  std::mt19937 rng(17);
  const double inf = std::numeric_limits<double>::infinity();
  for (const std::size_t n : {4096, 5001, 9000, 45000})
    for (const int distinct : {3, 1000, 1000000})
      for (const int kind : {0, 1, 2, 3, 4, 5}) {  // random; infinities; sorted; periodic; a NaN; the sampled lowest
        std::uniform_int_distribution<int> value(0, distinct - 1);
        std::vector<double> sample(n);
        for (double& x : sample) x = 0.25 * value(rng) - 3.0;
        if (kind == 1) sample[3] = inf, sample[n / 2] = -inf, sample[n - 5] = inf;
        if (kind == 2) std::sort(sample.begin(), sample.end());
        if (kind == 3)  // the sample's stride (n / 512) apart, the same value
          for (std::size_t i = 0; i < n; ++i) sample[i] = i % (n / 512) == (n / 512) / 2 ? 7.0 : sample[i];
        if (kind == 4) sample[n / 3] = std::nan("");
        if (kind == 5)  // the 512 sampled values the lowest: rank 512 lies just past their bounds
          for (std::size_t j = 0; j < 512; ++j) sample[j * (n / 512) + (n / 512) / 2] = -10.0;
        std::uniform_int_distribution<std::size_t> any(0, n - 1);
        for (const std::size_t k :
             {std::size_t{0}, std::size_t{1}, n / 10, n / 2, n - 2, n - 1, any(rng), any(rng), std::size_t{512}}) {
          std::vector<double> expected = sample, ours = sample;
          std::nth_element(expected.begin(), expected.begin() + static_cast<long>(k), expected.end());
          const double got = RankValue(ours.data(), n, k);
          if (kind == 4) {
            EXPECT_TRUE(std::isnan(got) || std::find(sample.begin(), sample.end(), got) != sample.end());
            continue;
          }
          ASSERT_EQ(got, expected[k]) << "n " << n << ", k " << k << ", distinct " << distinct << ", kind " << kind;
          std::sort(ours.begin(), ours.end());
          std::sort(expected.begin(), expected.end());
          ASSERT_EQ(ours, expected);
        }
      }
}

TEST(Statistics, RankValueOfSortedAndReversedSamples) {
  // The partitions' worst inputs for a first-element pivot; the median of three
  // keeps them fast, and the values are still right.
  std::vector<double> up(5000), down(5000);
  for (std::size_t i = 0; i < up.size(); ++i) up[i] = static_cast<double>(i), down[i] = -static_cast<double>(i);
  EXPECT_EQ(RankValue(up.data(), up.size(), 2500), 2500.0);
  EXPECT_EQ(RankValue(down.data(), down.size(), 0), -4999.0);
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(Statistics, RankValueReturnsOnNans) {
  // NaN compares false with everything: a NaN pivot must not stall the
  // partitions (the result is then std::nth_element's, unspecified as it is).
  std::vector<double> sample(100, std::nan(""));
  for (std::size_t i = 0; i < sample.size(); i += 3) sample[i] = static_cast<double>(i);
  const std::vector<double> given = sample;
  const double v = RankValue(sample.data(), sample.size(), 50);
  // Whatever it returns is one of the values (a NaN, or one of the numbers).
  const bool member = std::isnan(v) || std::find(given.begin(), given.end(), v) != given.end();
  EXPECT_TRUE(member) << v;
  EXPECT_EQ(std::count_if(sample.begin(), sample.end(), [](double x) { return std::isnan(x); }),
            std::count_if(given.begin(), given.end(), [](double x) { return std::isnan(x); }));
}

// SortPairs of `pairs`, of their first values with their indices, and
// SortValues of the first values alone, each against std::sort.
void ExpectStdSortsOrder(std::vector<std::pair<double, double>> pairs, const std::string& what) {
  const std::size_t n = pairs.size();
  std::vector<std::pair<double, std::size_t>> indexed(n);
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) indexed[i] = {pairs[i].first, i}, values[i] = pairs[i].first;
  auto expected = pairs;
  auto expected_indexed = indexed;
  auto expected_values = values;
  std::sort(expected.begin(), expected.end());
  std::sort(expected_indexed.begin(), expected_indexed.end());
  std::sort(expected_values.begin(), expected_values.end());
  SortPairs(pairs);
  SortPairs(indexed);
  SortValues(values);
  // Equal as values (+0 and -0 compare equal; std::sort leaves their order open).
  ASSERT_EQ(pairs, expected) << what;
  ASSERT_EQ(indexed, expected_indexed) << what;
  ASSERT_EQ(values, expected_values) << what;
}

TEST(Statistics, SortPairsGivesStdSortsOrder) {
  // Negative and positive values, both zeros, infinities, denormals, many
  // ties in the first value and some in both; sizes on either side of the
  // radix sort's 256.
  std::mt19937 rng(11);
  const double specials[] = {0.0,
                             -0.0,
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             4.9e-324,
                             -4.9e-324,
                             1e300,
                             -1e-300};
  for (const int distinct : {3, 50, 1000000})
    for (const std::size_t n :
         {std::size_t{10}, std::size_t{255}, std::size_t{256}, std::size_t{1000}, std::size_t{8000}}) {
      std::uniform_int_distribution<int> value(0, distinct - 1), weight(1, 4), special(0, 7), pick(0, 19);
      std::vector<std::pair<double, double>> pairs(n);
      for (auto& [x, w] : pairs) {
        x = pick(rng) == 0 ? specials[special(rng)] : 0.37 * (value(rng) - distinct / 2);
        w = 0.5 * weight(rng);
      }
      ExpectStdSortsOrder(pairs, "n " + std::to_string(n) + ", distinct " + std::to_string(distinct));
      if (::testing::Test::HasFatalFailure()) return;
    }
}

TEST(Statistics, SortPairsOrdersValuesThatDifferOnlyInTheirLowBits) {
  // The radix passes look at a double's top 33 bits; values that agree in
  // those (a relative 5e-7 apart, or closer) are ordered within their run:
  // short runs (8 values), long ones (300), and ties in both members.
  std::mt19937 rng(5);
  for (const int per_run : {8, 300}) {
    std::uniform_int_distribution<int> low(0, 1 << 20), run(0, 8000 / per_run), weight(1, 3);
    std::vector<std::pair<double, double>> pairs(8000);
    for (auto& [x, w] : pairs) {
      x = std::ldexp(1.0 + run(rng) / 64.0, run(rng) % 3 - 1) * (1.0 + std::ldexp(low(rng), -44));
      w = weight(rng);
    }
    ExpectStdSortsOrder(pairs, std::to_string(per_run) + " a run");
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(Statistics, SortPairsWithANanIsStdSort) {
  std::vector<std::pair<double, double>> pairs(1000);
  for (std::size_t i = 0; i < pairs.size(); ++i) pairs[i] = {std::sin(static_cast<double>(i)), 1.0};
  pairs[500].first = std::nan("");
  std::vector<std::pair<double, double>> expected = pairs;
  std::sort(expected.begin(), expected.end());
  SortPairs(pairs);
  for (std::size_t i = 0; i < pairs.size(); ++i)
    ASSERT_EQ(std::memcmp(&pairs[i], &expected[i], sizeof pairs[i]), 0) << "at " << i;
}

TEST(Statistics, AngleOrderKeyOrdersAsAtan2) {
  // Points at random angles and radii (an edge point about a disk centre: 1e-3
  // to 4000 px), then the axes, the signed zeros and both sides of the cut at
  // +-pi: every two whose angles differ are in atan2's order.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-kPi, kPi), log_radius(-3.0, 3.6);
  std::vector<std::pair<double, double>> yx;
  for (int i = 0; i < 2000; ++i) {
    const double a = angle(rng), r = std::pow(10.0, log_radius(rng));
    yx.emplace_back(r * std::sin(a), r * std::cos(a));
  }
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::vector<std::pair<double, double>> special = {
      {0.0, 1.0},   {-0.0, 1.0},   {1.0, 0.0}, {1.0, -0.0},  {0.0, -1.0}, {-0.0, -1.0}, {-1.0, 0.0}, {-1.0, -0.0},
      {tiny, -1.0}, {-tiny, -1.0}, {1.0, 1.0}, {-1.0, -1.0}, {1.0, -1.0}, {-1.0, 1.0},  {0.0, 0.0},  {-0.0, -0.0}};
  yx.insert(yx.end(), special.begin(), special.end());
  for (const auto& [y, x] : yx) {
    const double key = AngleOrderKey(y, x);
    ASSERT_TRUE(key >= -2.0 && key <= 2.0) << y << " " << x;
    // The ends: -pi and pi.
    if (std::atan2(y, x) == kPi) {
      EXPECT_EQ(key, 2.0) << y << " " << x;
    }
    if (std::atan2(y, x) == -kPi) {
      EXPECT_EQ(key, -2.0) << y << " " << x;
    }
  }
  for (std::size_t i = 0; i < yx.size(); ++i)
    for (std::size_t j = 0; j < yx.size(); ++j) {
      const double ai = std::atan2(yx[i].first, yx[i].second), aj = std::atan2(yx[j].first, yx[j].second);
      if (!(std::abs(ai - aj) > 1e-12)) continue;
      ASSERT_EQ(ai < aj, AngleOrderKey(yx[i].first, yx[i].second) < AngleOrderKey(yx[j].first, yx[j].second))
          << "(" << yx[i].first << ", " << yx[i].second << ") and (" << yx[j].first << ", " << yx[j].second << ")";
    }
}

TEST(Statistics, FirstCountWhereAgreesWithTheDivisionAtEveryCount) {
  // Region sizes up to 3000 and shares at random, exactly a count's share and
  // one ulp either side of it (where a rounding slip would show), and the ends,
  // searched from the share itself and from a guess elsewhere:
  // for every count the comparison with the first passing count says what the
  // division says.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> share(-0.2, 1.2);
  const double inf = std::numeric_limits<double>::infinity();
  for (int t = 0; t < 3000; ++t) {
    const auto n = static_cast<long long>(1 + rng() % 3000);
    const double total = static_cast<double>(n);
    const double exact = static_cast<double>(rng() % static_cast<std::uint64_t>(n + 1)) / total;
    const double etas[] = {share(rng), exact, std::nextafter(exact, 2.0), std::nextafter(exact, -2.0), 0.0, 1.0,
                           inf,        -inf};
    for (const double eta : etas) {
      // The search starts near eta, or (any guess must do) somewhere else.
      const double guess = t % 2 == 0 ? eta : share(rng);
      const long long above = FirstCountWhere(n, total, guess, [&](double s) { return s > eta; });
      const long long not_below = FirstCountWhere(n, total, guess, [&](double s) { return !(s < eta); });
      for (long long c = 0; c <= n; ++c) {
        const double s = static_cast<double>(c) / total;
        ASSERT_EQ(s > eta, c >= above) << "n " << n << " eta " << eta << " count " << c;
        ASSERT_EQ(s < eta, c < not_below) << "n " << n << " eta " << eta << " count " << c;
      }
    }
  }
  // A NaN share passes no "greater than" and every "not less than".
  const double nan = std::nan("");
  EXPECT_EQ(FirstCountWhere(10, 10.0, nan, [&](double s) { return !(s < nan); }), 0);
}

TEST(Statistics, RobustCentreAndScaleOfAKnownSample) {
  // Median 3, absolute deviations {2, 1, 0, 1, 7}: their median 1.
  const CentreAndScale cs = RobustCentreAndScale({1.0, 2.0, 3.0, 4.0, 10.0}, {});
  EXPECT_EQ(cs.centre, 3.0);
  EXPECT_DOUBLE_EQ(cs.scale, 1.4826);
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

}  // namespace
}  // namespace limbus
