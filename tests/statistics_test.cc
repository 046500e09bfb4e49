// The shared sample statistics (common/statistics.h): RankValue gives what
// std::nth_element gives, on samples with and without ties, at every rank.
#include "limbus/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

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

TEST(Statistics, RobustCentreAndScaleOfAKnownSample) {
  // Median 3, absolute deviations {2, 1, 0, 1, 7}: their median 1.
  const CentreAndScale cs = RobustCentreAndScale({1.0, 2.0, 3.0, 4.0, 10.0}, {});
  EXPECT_EQ(cs.centre, 3.0);
  EXPECT_DOUBLE_EQ(cs.scale, 1.4826);
}

}  // namespace
}  // namespace limbus
