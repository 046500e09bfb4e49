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

#include "limbus/common/simd.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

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

#if defined(__SSE2__)
// SSE2's two lanes of doubles, for RankNearGuess's passes: its compares and
// selects written as masks, because clang-14 turns the scalar ones into
// branches on the data (docs/performance.md, "Kernels").
double Min2(__m128d x) { return _mm_cvtsd_f64(_mm_min_sd(x, _mm_unpackhi_pd(x, x))); }
double Max2(__m128d x) { return _mm_cvtsd_f64(_mm_max_sd(x, _mm_unpackhi_pd(x, x))); }
std::size_t Count2(__m128i c) {  // the lanes' counts: each lane subtracted its masks (-1 where true)
  return static_cast<std::size_t>(_mm_cvtsi128_si64(c) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(c, c)));
}
__m128d Select2(__m128d mask, __m128d x, __m128d y) { return _mm_or_pd(_mm_and_pd(mask, x), _mm_andnot_pd(mask, y)); }

// The statistics of one pass over v[0, n) about a value t.
struct PassAbout {
  std::size_t below = 0, equal = 0;     // values < t, == t
  double below_max = 0, above_min = 0;  // the largest < t (-inf if none), the smallest > t (+inf if none)
  bool nan = false;
  void Add(double x, double t) {  // one value more, one at a time
    nan = nan || std::isnan(x);
    below += x < t, equal += x == t;
    if (x < t) below_max = std::max(below_max, x);
    if (x > t) above_min = std::min(above_min, x);
  }
};

// `kSplit`: all of PassAbout; otherwise `equal` and, `kUp`, above_min or, not, below_max.
template <bool kSplit, bool kUp>
PassAbout PassOver(const double* v, std::size_t n, double t) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const __m128d inf = _mm_set1_pd(kInf), minus_inf = _mm_set1_pd(-kInf), at = _mm_set1_pd(t);
  __m128d lo = minus_inf, hi = inf, nan = _mm_setzero_pd();
  __m128i below = _mm_setzero_si128(), equal = _mm_setzero_si128();
  const std::size_t pairs = n & ~std::size_t{1};
  for (std::size_t i = 0; i < pairs; i += 2) {
    const __m128d x = _mm_loadu_pd(v + i);
    equal = _mm_sub_epi64(equal, _mm_castpd_si128(_mm_cmpeq_pd(x, at)));
    if (kSplit || !kUp) {
      const __m128d b = _mm_cmplt_pd(x, at);
      lo = _mm_max_pd(lo, Select2(b, x, minus_inf));
      if (kSplit) below = _mm_sub_epi64(below, _mm_castpd_si128(b)), nan = _mm_or_pd(nan, _mm_cmpunord_pd(x, x));
    }
    if (kSplit || kUp) hi = _mm_min_pd(hi, Select2(_mm_cmpgt_pd(x, at), x, inf));
  }
  PassAbout out{Count2(below), Count2(equal), Max2(lo), Min2(hi), _mm_movemask_pd(nan) != 0};
  if (pairs < n) out.Add(v[n - 1], t);  // the last of an odd count
  return out;
}

#if LIMBUS_HAVE_AVX2_KERNELS
// PassOver four values a step (simd.h): counts, the largest below and the
// smallest above are the same whatever the order (ties between -0 and +0
// aside, which compare equal wherever the rank is used).
template <bool kSplit, bool kUp>
LIMBUS_AVX2_KERNEL PassAbout PassOverAvx2(const double* v, std::size_t n, double t) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const __m256d inf = _mm256_set1_pd(kInf), minus_inf = _mm256_set1_pd(-kInf), at = _mm256_set1_pd(t);
  __m256d lo = minus_inf, hi = inf, nan = _mm256_setzero_pd();
  __m256i below = _mm256_setzero_si256(), equal = _mm256_setzero_si256();
  const std::size_t quads = n & ~std::size_t{3};
  for (std::size_t i = 0; i < quads; i += 4) {
    const __m256d x = _mm256_loadu_pd(v + i);
    equal = _mm256_sub_epi64(equal, _mm256_castpd_si256(_mm256_cmp_pd(x, at, _CMP_EQ_OQ)));
    if (kSplit || !kUp) {
      const __m256d b = _mm256_cmp_pd(x, at, _CMP_LT_OQ);
      lo = _mm256_max_pd(lo, _mm256_blendv_pd(minus_inf, x, b));
      if (kSplit)
        below = _mm256_sub_epi64(below, _mm256_castpd_si256(b)),
        nan = _mm256_or_pd(nan, _mm256_cmp_pd(x, x, _CMP_UNORD_Q));
    }
    if (kSplit || kUp) hi = _mm256_min_pd(hi, _mm256_blendv_pd(inf, x, _mm256_cmp_pd(x, at, _CMP_GT_OQ)));
  }
  const __m128i below2 = _mm_add_epi64(_mm256_castsi256_si128(below), _mm256_extracti128_si256(below, 1));
  const __m128i equal2 = _mm_add_epi64(_mm256_castsi256_si128(equal), _mm256_extracti128_si256(equal, 1));
  const __m128d lo2 = _mm_max_pd(_mm256_castpd256_pd128(lo), _mm256_extractf128_pd(lo, 1));
  const __m128d hi2 = _mm_min_pd(_mm256_castpd256_pd128(hi), _mm256_extractf128_pd(hi, 1));
  PassAbout out{Count2(below2), Count2(equal2), Max2(lo2), Min2(hi2), _mm256_movemask_pd(nan) != 0};
  for (std::size_t i = quads; i < n; ++i) out.Add(v[i], t);  // the last n % 4
  return out;
}
#endif

template <bool kSplit, bool kUp>
PassAbout PassAt(SimdLevel level, const double* v, std::size_t n, double t) {
#if LIMBUS_HAVE_AVX2_KERNELS
  if (level == SimdLevel::kAvx2) return PassOverAvx2<kSplit, kUp>(v, n, t);
#endif
  (void)level;
  return PassOver<kSplit, kUp>(v, n, t);
}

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
  constexpr int kSteps = 8;
  const SimdLevel level = ActiveSimdLevel();
  const PassAbout split = PassAt<true, true>(level, v, n, g);
  if (split.nan) return std::nullopt;
  const std::size_t c = split.below;
  if (k >= c) {  // upward from the smallest value >= g, of rank c
    double at = split.equal > 0 ? g : split.above_min;
    std::size_t first_rank = c;
    for (int step = 0;; ++step) {
      if (k == first_rank) return at;
      if (step == kSteps) return std::nullopt;
      const PassAbout pass = PassAt<false, true>(level, v, n, at);
      if (k < first_rank + pass.equal) return at;
      first_rank += pass.equal, at = pass.above_min;
    }
  }
  double at = split.below_max;  // downward from the largest value < g, of rank c - 1
  std::size_t last_rank = c - 1;
  for (int step = 0;; ++step) {
    if (k == last_rank) return at;
    if (step == kSteps) return std::nullopt;
    const PassAbout pass = PassAt<false, false>(level, v, n, at);
    if (k + pass.equal > last_rank) return at;
    last_rank -= pass.equal, at = pass.below_max;
  }
}
#else
std::optional<double> RankNearGuess(const double*, std::size_t, std::size_t, double) { return std::nullopt; }
#endif

// RankValue by partitions (the first about `first_pivot` when it is finite),
// then by counting among the last kSmall values.
constexpr std::size_t kSmall = 16;
double RankByPartition(double* v, std::size_t n, std::size_t k, double first_pivot);

// The value of rank k among v[0, n) for a large n, by Floyd and Rivest's
// sample (Comm. ACM 18, 1975): the values 3 standard deviations of rank
// either side of k's in an evenly spaced sample of kSample bound it; one pass
// counts the values below the lower bound and copies those between the two
// (SSE2, two at a time, without a branch on them), and the rank is taken
// among those, a seventh of them. nullopt with a NaN among them, or when k's
// value is not between the bounds (RankValue then partitions v). Faster than
// the partitions alone (BM_RankValueMedian).
std::optional<double> RankBySample(const double* v, std::size_t n, std::size_t k) {
#if defined(__SSE2__)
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
  double* out = between.data();
  std::size_t count = 0, i = 0;
  const __m128d low = _mm_set1_pd(lo), high = _mm_set1_pd(hi);
  __m128i below_lanes = _mm_setzero_si128();
  __m128d nan_lanes = _mm_setzero_pd();
  for (; i + 2 <= n; i += 2) {
    const __m128d x = _mm_loadu_pd(v + i);
    below_lanes = _mm_sub_epi64(below_lanes, _mm_castpd_si128(_mm_cmplt_pd(x, low)));
    nan_lanes = _mm_or_pd(nan_lanes, _mm_cmpunord_pd(x, x));
    const int in = _mm_movemask_pd(_mm_and_pd(_mm_cmpge_pd(x, low), _mm_cmple_pd(x, high)));
    // Both stored, kept by the count: a branch on them is mispredicted on fresh values.
    _mm_store_sd(out + count, x);
    count += static_cast<std::size_t>(in & 1);
    _mm_storeh_pd(out + count, x);
    count += static_cast<std::size_t>(in >> 1);
  }
  std::size_t below = Count2(below_lanes);
  bool nan = _mm_movemask_pd(nan_lanes) != 0;
  if (i < n) {  // the last of an odd count
    const double x = v[i];
    below += x < lo, nan = nan || std::isnan(x);
    if (x >= lo && x <= hi) out[count++] = x;
  }
  if (nan || k < below || k >= below + count) return std::nullopt;
  return RankByPartition(out, count, k - below, std::numeric_limits<double>::quiet_NaN());
#else
  (void)v, (void)n, (void)k;
  return std::nullopt;
#endif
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
