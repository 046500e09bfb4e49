// limbus/common/statistics.h -- the sample statistics the methods share.
//
// Median is the element of rank n/2 of the sorted sample (for an even n the
// upper of the two middle values, so it is always a sample value); an empty
// sample has no median and gives NaN, which callers test or pass on.
// RobustCentreAndScale gives the median and 1.4826 x the median absolute
// deviation: the centre and sigma of a Gaussian sample's clean part, which
// outliers cannot inflate (the 3-sigma tests of rules (17) and (18)).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace limbus {

// Rank-n/2 element; NaN for an empty sample.
double Median(std::vector<double> sample);

// The value of rank k (0-based) among values[0, n), which it may reorder: the
// value std::nth_element puts at k, found by partitions without data-dependent
// branches (std::nth_element's mispredicted ones were a third of rule (17)'s
// time, which takes two medians of 80 residuals every fourth point). k < n.
// `first_pivot`, when finite, is a guess at the value (the last
// neighbourhood's median): from up to 8 distinct values either side of it the
// value is found by passes that step from the guess (vector kernels at the
// level of limbus/simd.h) and leave the values where they are; farther, it is the first partition's pivot
// in place of the median of three. Without a guess, from 4096 values the rank
// is taken among those between two ranks of an evenly spaced sample (Floyd and
// Rivest), v left as it is unless those miss it. The value found is the same
// whatever the guess or the sample.
double RankValue(double* values, std::size_t n, std::size_t k,
                 double first_pivot = std::numeric_limits<double>::quiet_NaN());

// Sorts into the order std::sort gives (pairs by first, ties by second).
// Without a NaN among the doubles and from 256 values up, by a radix sort of
// the doubles' bits, then the runs of equal first values by second: the
// pipeline sorts its ~8000 edge points by position angle in six places, and
// std::sort's mispredicted comparisons made them 14 M of its 261 M instructions
// (callgrind), 1-3 M a sort.
// With a NaN, std::sort itself. Second is double or std::size_t (an index).
template <typename Second>
void SortPairs(std::vector<std::pair<double, Second>>& pairs);
void SortValues(std::vector<double>& values);

// A number that orders points (x, y) as atan2(y, x) orders them, in [-2, 2]
// (-2 and 2 for -pi and pi, signed zeros as atan2 takes them), without atan2
// (50 cycles, the "diamond angle" y / (|x| + |y|) folded out of the right half-plane):
// where an order about a centre is all that is needed (the residuals along the
// limb, three times in the correction estimate and once for its texture runs;
// the kept points' radial contrast for the texture priors; the infrared edge
// points' order for the texture share). Finite x and y.
inline double AngleOrderKey(double y, double x) {
  const double sum = std::abs(x) + std::abs(y);
  if (sum == 0.0) return std::signbit(x) ? (std::signbit(y) ? -2.0 : 2.0) : 0.0;
  const double p = y / sum;  // [-1, 1]: atan2 / (pi / 2) on the right half-plane, in order
  if (!std::signbit(x)) return p;
  return std::signbit(y) ? -2.0 - p : 2.0 - p;
}

// The smallest count k in [0, n] for which holds(k / total) is true, n + 1 if
// there is none, for a test that stays true once true as k grows (k / total,
// rounded, never decreases with k: IEEE division is monotone). Searched from
// guess * total, so a step or two; a NaN guess searches from 0. A share test
// on a running count becomes a comparison of counts (the segmentation's
// threshold over 65536 bins).
template <typename Holds>
long long FirstCountWhere(long long n, double total, double guess, const Holds& holds) {
  const double start = guess * total;
  long long k =
      std::isnan(start) ? 0 : static_cast<long long>(std::clamp(std::floor(start), 0.0, static_cast<double>(n) + 1.0));
  while (k > 0 && holds(static_cast<double>(k - 1) / total)) --k;
  while (k <= n && !holds(static_cast<double>(k) / total)) ++k;
  return k;
}

struct CentreAndScale {
  double centre = 0.0;
  double scale = 0.0;  // 1.4826 MAD (robust) or the standard deviation
};

// Median and 1.4826 MAD; an empty sample returns `fallback` unchanged.
CentreAndScale RobustCentreAndScale(std::vector<double> sample, const CentreAndScale& fallback);

// Mean and population standard deviation of the finite values; {0, 0} with
// none, sd 0 with one.
CentreAndScale MeanAndDeviationOfFinite(const std::vector<double>& sample);

// The variance of a sequence that is structure, not white noise: the robust
// variance of the values less half that of differences `lag` apart (structure
// longer than the lag cancels in them, independent noise doubles), >= 0; 0
// with fewer than lag + 10 values. The limb's texture along the edge points
// (limb_edge_points.cc, disk_pipeline.cc). `scale`, when given: the values'
// own robust scale it took (RobustCentreAndScale's), NaN when it took none.
double RobustVarianceAboveNoise(const std::vector<double>& in_order, std::size_t lag, double* scale = nullptr);

// N / (1 + 2 sum rho_k) for values in order (residuals along the limb), the
// sum over lags up to rho's first value <= 0; >= 1 (n for fewer than 4 values).
double EffectivePointCount(const std::vector<double>& in_order);

// How many consecutive values of a sequence share one error of the structure
// part (of variance structure_var, in total_var with the white noise): its
// integrated correlation length, so that a mean of N values has the variance
// (structure_var run + noise var) / N. From the autocorrelation up to its first
// zero (EffectivePointCount, diluted by the noise's share), or from the
// variance of the means of blocks of L = 16, 64, 256, ... values while at least
// 8 blocks fit (batch means), whichever is longer: structure correlated over
// all scales (fractal cloud and land along a limb) shows its long scales in
// the block means only. >= 1; needs at least 4 values and structure_var > 0.
double StructureRunLength(const std::vector<double>& in_order, double structure_var, double total_var);

}  // namespace limbus
