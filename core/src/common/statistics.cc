#include "limbus/common/statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <type_traits>
#include <utility>

#include "kernels/kernels.h"
#include "limbus/simd.h"

namespace limbus {

namespace {

// Moves the values < pivot (or <= pivot, kOrEqual) to the front of v[0, n)
// and returns how many there are: a Lomuto partition whose every step swaps and
// adds the comparison's result, so that it has no branch on the data.
template <bool kOrEqual>
std::size_t PartitionBelow(double* v, std::size_t n, double pivot) {
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = v[i];
    v[i] = v[m];
    v[m] = x;
    m += kOrEqual ? (x <= pivot) : (x < pivot);
  }
  return m;
}

// A double's bits as an unsigned integer in the double's order (-0 just
// before +0): the sign bit set for the positives, every bit flipped for the
// negatives.
std::uint64_t OrderedBits(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return (u >> 63) != 0 ? ~u : u | (std::uint64_t{1} << 63);
}

// Items [i, j) and their keys, which agree in their top bits, into the order
// of their keys, stably: by insertion (such runs are a few items in the
// position angles the sorts are for), or by std::stable_sort of their indices
// when a run is longer.
template <typename Item>
void SortRunByBits(std::vector<Item>& items, std::vector<std::uint64_t>& bits, std::size_t i, std::size_t j) {
  constexpr std::size_t kInsertionUpTo = 32;
  if (j - i <= kInsertionUpTo) {
    for (std::size_t a = i + 1; a < j; ++a) {
      const std::uint64_t k = bits[a];
      Item item = items[a];
      std::size_t b = a;
      for (; b > i && bits[b - 1] > k; --b) bits[b] = bits[b - 1], items[b] = items[b - 1];
      bits[b] = k, items[b] = item;
    }
    return;
  }
  std::vector<std::size_t> order(j - i);
  std::iota(order.begin(), order.end(), i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return bits[x] < bits[y]; });
  std::vector<Item> run_items;
  std::vector<std::uint64_t> run_bits;
  run_items.reserve(order.size()), run_bits.reserve(order.size());
  for (const std::size_t o : order) run_items.push_back(items[o]), run_bits.push_back(bits[o]);
  std::copy(run_items.begin(), run_items.end(), items.begin() + static_cast<std::ptrdiff_t>(i));
  std::copy(run_bits.begin(), run_bits.end(), bits.begin() + static_cast<std::ptrdiff_t>(i));
}

// LSD radix sort of items by key(item) (the double's OrderedBits), stable:
// three passes of 11 bits over the keys' top 33 bits (a pass every key agrees
// on is skipped; sign, exponent and 21 bits of mantissa, a 5e-7 relative step),
// then each run of items that agree in those bits in the order of the rest
// (SortRunByBits). Six passes over all 64 bits took twice as long on 8000
// position angles.
template <typename Item, typename Key>
void RadixSortByDouble(std::vector<Item>& items, const Key& key) {
  const std::size_t n = items.size();
  std::vector<std::uint64_t> bits(n), bits_out(n);
  std::vector<Item> out(n);
  for (std::size_t i = 0; i < n; ++i) bits[i] = OrderedBits(key(items[i]));
  constexpr int kBits = 11, kLow = 64 - 3 * kBits;
  constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
  for (int shift = kLow; shift < 64; shift += kBits) {
    std::array<std::size_t, kMask + 1> count{};
    for (const std::uint64_t k : bits) ++count[(k >> shift) & kMask];
    if (count[(bits[0] >> shift) & kMask] == n) continue;
    std::size_t sum = 0;
    for (std::size_t& c : count) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t to = count[(bits[i] >> shift) & kMask]++;
      out[to] = items[i];
      bits_out[to] = bits[i];
    }
    items.swap(out);
    bits.swap(bits_out);
  }
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && (bits[j] >> kLow) == (bits[i] >> kLow)) ++j;
    if (j - i > 1) SortRunByBits(items, bits, i, j);
    i = j;
  }
}

constexpr std::size_t kRadixFrom = 256;

}  // namespace

template <typename Second>
void SortPairs(std::vector<std::pair<double, Second>>& pairs) {
  const bool nan = std::any_of(pairs.begin(), pairs.end(), [](const auto& p) {
    if constexpr (std::is_floating_point_v<Second>) return std::isnan(p.first) || std::isnan(p.second);
    return std::isnan(p.first);
  });
  if (pairs.size() < kRadixFrom || nan) {
    std::sort(pairs.begin(), pairs.end());
    return;
  }
  RadixSortByDouble(pairs, [](const auto& p) { return p.first; });
  // Equal first values (+0 and -0 among them) are adjacent: by second within each run.
  const std::size_t n = pairs.size();
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && pairs[j].first == pairs[i].first) ++j;
    if (j - i > 1)
      std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(i), pairs.begin() + static_cast<std::ptrdiff_t>(j));
    i = j;
  }
}

template void SortPairs(std::vector<std::pair<double, double>>&);
template void SortPairs(std::vector<std::pair<double, std::size_t>>&);

void SortValues(std::vector<double>& values) {
  if (values.size() < kRadixFrom || std::any_of(values.begin(), values.end(), [](double x) { return std::isnan(x); })) {
    std::sort(values.begin(), values.end());
    return;
  }
  // Equal values are equal: only -0 before +0 may differ from std::sort's order, which leaves them as they come.
  RadixSortByDouble(values, [](double x) { return x; });
}

namespace {

// The value of rank k among v[0, n) from a guess g near it, without moving a
// value: one pass about g counts the values below it (c of them, ranks 0 to
// c - 1) and finds the largest of them and the smallest of the rest, of ranks
// c - 1 and c; each further pass steps one distinct value on (the next smaller
// or larger, with how many equal the one before: ties span ranks). Rule (17)'s
// guesses, the last neighbourhood's median and MAD, lie within 8 such steps of
// the rank in 99 % of its calls (BM_RankValueMedianWithGuess/64 of
// limbus_bench_pipeline: 141 ns by the partitions, 67 with this). nullopt with
// a NaN among them, or more than kSteps steps away (RankValue then partitions).
std::optional<double> RankNearGuess(const double* v, std::size_t n, std::size_t k, double g) {
  using kernels::Pass;
  constexpr int kSteps = 8;
  const SimdLevel level = ActiveSimdLevel();
  const kernels::PassAbout split = kernels::PassOver(level, Pass::kAll, v, n, g);
  if (split.nan) return std::nullopt;
  const std::size_t c = split.below;
  if (k >= c) {  // upward from the smallest value >= g, of rank c
    double at = split.equal > 0 ? g : split.above_min;
    std::size_t first_rank = c;
    for (int step = 0;; ++step) {
      if (k == first_rank) return at;
      if (step == kSteps) return std::nullopt;
      const kernels::PassAbout pass = kernels::PassOver(level, Pass::kUp, v, n, at);
      if (k < first_rank + pass.equal) return at;
      first_rank += pass.equal, at = pass.above_min;
    }
  }
  double at = split.below_max;  // downward from the largest value < g, of rank c - 1
  std::size_t last_rank = c - 1;
  for (int step = 0;; ++step) {
    if (k == last_rank) return at;
    if (step == kSteps) return std::nullopt;
    const kernels::PassAbout pass = kernels::PassOver(level, Pass::kDown, v, n, at);
    if (k + pass.equal > last_rank) return at;
    last_rank -= pass.equal, at = pass.below_max;
  }
}

// RankValue by partitions (the first about `first_pivot` when it is finite),
// then by counting among the last kSmall values.
constexpr std::size_t kSmall = 16;
double RankByPartition(double* v, std::size_t n, std::size_t k, double first_pivot);

// The value of rank k among v[0, n) for a large n, by Floyd and Rivest's
// sample (Comm. ACM 18, 1975): the values 3 standard deviations of rank
// either side of k's in an evenly spaced sample of kSample bound it; one pass
// counts the values below the lower bound and copies those between the two
// (kernels.h, four at a time, without a branch on them), and the rank is taken
// among those, a seventh of them. nullopt with a NaN among them, or when k's
// value is not between the bounds (RankValue then partitions v). Faster than
// the partitions alone (BM_RankValueMedian).
std::optional<double> RankBySample(const double* v, std::size_t n, std::size_t k) {
  constexpr std::size_t kSample = 512;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  thread_local std::vector<double> sample, between;  // kept: no allocation a call
  sample.resize(kSample);
  const std::size_t stride = n / kSample;
  for (std::size_t j = 0; j < kSample; ++j) sample[j] = v[j * stride + stride / 2];
  const double p = (static_cast<double>(k) + 0.5) / static_cast<double>(n), at = p * kSample;
  const double reach = 3.0 * std::sqrt(kSample * p * (1.0 - p)) + 1.0;
  const double lo_rank = std::floor(at - reach), hi_rank = std::ceil(at + reach);
  const double none = std::numeric_limits<double>::quiet_NaN();
  const double lo =
      lo_rank < 0 ? -kInf : RankByPartition(sample.data(), kSample, static_cast<std::size_t>(lo_rank), none);
  const double hi =
      hi_rank >= kSample ? kInf : RankByPartition(sample.data(), kSample, static_cast<std::size_t>(hi_rank), none);
  if (between.size() < n) between.resize(n);
  const kernels::Between in = kernels::CopyBetween(ActiveSimdLevel(), v, n, lo, hi, between.data());
  if (in.nan || k < in.below || k >= in.below + in.copied) return std::nullopt;
  return RankByPartition(between.data(), in.copied, k - in.below, none);
}

}  // namespace

double RankValue(double* v, std::size_t n, std::size_t k, double first_pivot) {
  constexpr std::size_t kLarge = 4096;
  if (n > kSmall && std::isfinite(first_pivot))
    if (const auto near = RankNearGuess(v, n, k, first_pivot)) return *near;
  if (n >= kLarge && !std::isfinite(first_pivot))
    if (const auto sampled = RankBySample(v, n, k)) return *sampled;
  return RankByPartition(v, n, k, first_pivot);
}

namespace {

double RankByPartition(double* v, std::size_t n, std::size_t k, double first_pivot) {
  for (bool first = true; n > kSmall; first = false) {
    // The median of three as the pivot (the first, middle and last values), or the caller's guess first.
    const double a = v[0], b = v[n / 2], c = v[n - 1];
    const double pivot =
        first && std::isfinite(first_pivot) ? first_pivot : std::max(std::min(a, b), std::min(std::max(a, b), c));
    const std::size_t below = PartitionBelow<false>(v, n, pivot);
    if (k < below) {
      n = below;
      continue;
    }
    if (below > 0) {  // the rank lies in [below, n), a shorter range
      v += below, n -= below, k -= below;
      continue;
    }
    // Nothing below the pivot (one of the values: the smallest): the values equal to it first.
    const std::size_t up_to = PartitionBelow<true>(v, n, pivot);
    if (up_to == below) break;  // a NaN pivot, which nothing equals: std::nth_element's order instead
    if (k < up_to) return pivot;
    v += up_to, n -= up_to, k -= up_to;
  }
  // At most kSmall values left: the one whose ranks, from how many are
  // smaller to how many are not larger, take in k, by counting (comparisons
  // without branches, two counts the compiler vectorises: the median of 16
  // values in 51 ns, where one rank with the ties ordered by index took 134,
  // BM_RankValueMedian/16 of limbus_bench_pipeline); with a NaN among
  // them there may be none, and std::nth_element decides.
  for (std::size_t i = 0; i < n; ++i) {
    const double x = v[i];
    std::size_t smaller = 0, not_larger = 0;
    for (std::size_t j = 0; j < n; ++j) smaller += v[j] < x, not_larger += v[j] <= x;
    if (smaller <= k && k < not_larger) {
      std::swap(v[i], v[k]);
      return v[k];
    }
  }
  std::nth_element(v, v + k, v + n);
  return v[k];
}

}  // namespace

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  return RankValue(v.data(), v.size(), v.size() / 2);
}

CentreAndScale RobustCentreAndScale(std::vector<double> v, const CentreAndScale& fallback) {
  if (v.empty()) return fallback;
  CentreAndScale out;
  out.centre = RankValue(v.data(), v.size(), v.size() / 2);
  for (double& x : v) x = std::abs(x - out.centre);
  out.scale = 1.4826 * RankValue(v.data(), v.size(), v.size() / 2);
  return out;
}

CentreAndScale MeanAndDeviationOfFinite(const std::vector<double>& v) {
  double s = 0, s2 = 0;
  int k = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, s2 += x * x, ++k;
  CentreAndScale out;
  out.centre = k ? s / k : 0;
  out.scale = k > 1 ? std::sqrt(std::max(0.0, s2 / k - out.centre * out.centre)) : 0;
  return out;
}

double RobustVarianceAboveNoise(const std::vector<double>& in_order, std::size_t lag, double* scale) {
  if (scale) *scale = std::numeric_limits<double>::quiet_NaN();
  if (lag == 0 || in_order.size() < lag + 10) return 0.0;
  std::vector<double> d;
  d.reserve(in_order.size() - lag);
  for (std::size_t i = lag; i < in_order.size(); ++i) d.push_back(in_order[i] - in_order[i - lag]);
  const double s = RobustCentreAndScale(in_order, {}).scale, sd = RobustCentreAndScale(d, {}).scale;
  if (scale) *scale = s;
  return std::max(0.0, s * s - 0.5 * sd * sd);
}

double EffectivePointCount(const std::vector<double>& r) {
  const std::size_t n = r.size();
  if (n < 4) return static_cast<double>(n);
  const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n);
  double var = 0.0;
  for (double x : r) var += (x - mean) * (x - mean);
  if (var <= 0.0) return static_cast<double>(n);
  double sum_rho = 0.0;
  for (std::size_t lag = 1; lag < n / 2; ++lag) {
    double c = 0.0;
    for (std::size_t i = 0; i + lag < n; ++i) c += (r[i] - mean) * (r[i + lag] - mean);
    const double rho = c / var;
    if (rho <= 0.0) break;
    sum_rho += rho;
  }
  return std::max(1.0, static_cast<double>(n) / (1.0 + 2.0 * sum_rho));
}

double StructureRunLength(const std::vector<double>& q, double structure_var, double total_var) {
  const double total_run = static_cast<double>(q.size()) / EffectivePointCount(q);
  double run = 1.0 + (total_run - 1.0) * total_var / structure_var;
  const double noise_var = std::max(0.0, total_var - structure_var);
  for (std::size_t block = 16; 8 * block <= q.size(); block *= 4) {
    std::vector<double> means;
    for (std::size_t i = 0; i + block <= q.size(); i += block)
      means.push_back(std::accumulate(q.begin() + static_cast<long>(i), q.begin() + static_cast<long>(i + block), 0.0) /
                      static_cast<double>(block));
    const double var = MeanAndDeviationOfFinite(means).scale;
    run = std::max(run, (static_cast<double>(block) * var * var - noise_var) / structure_var);
  }
  return run;
}

}  // namespace limbus
