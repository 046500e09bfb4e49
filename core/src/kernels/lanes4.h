// Four doubles a step, written once for every instruction set (as GDAL's
// gdalsse_priv.h holds one 4-lane type): one AVX2 register where the file is
// compiled for AVX2, two SSE2 registers on any other x86-64, four plain
// doubles elsewhere (and for the portable level, the reference the other two
// are tested against to the bit). Each operation is the same IEEE operation
// on each lane in all three, with no fused multiply-add, so a kernel written
// on Lanes4 gives the same bits at every level. Private to the core.
//
// Each translation unit that includes this file names its level first
// (LIMBUS_KERNELS_FOR_AVX2, _FOR_SSE2 or _PORTABLE; none: the best the
// compiler targets); the types and functions live in that level's namespace
// (LIMBUS_KERNEL_LEVEL), so two levels never share a name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if !defined(LIMBUS_KERNELS_PORTABLE) && !defined(LIMBUS_KERNELS_FOR_SSE2) && !defined(LIMBUS_KERNELS_FOR_AVX2)
#if defined(__AVX2__)
#define LIMBUS_KERNELS_FOR_AVX2 1
#elif defined(__SSE2__)
#define LIMBUS_KERNELS_FOR_SSE2 1
#else
#define LIMBUS_KERNELS_PORTABLE 1
#endif
#endif

#if defined(LIMBUS_KERNELS_PORTABLE)
#define LIMBUS_KERNEL_LEVEL portable
#elif defined(LIMBUS_KERNELS_FOR_AVX2)
#include <immintrin.h>
#define LIMBUS_KERNEL_LEVEL avx2
#else
#include <emmintrin.h>
#define LIMBUS_KERNEL_LEVEL sse2
#endif

namespace limbus::kernels::LIMBUS_KERNEL_LEVEL {

// A mask is a Lanes4 whose lanes are all ones (true) or all zeros (false).
#if defined(LIMBUS_KERNELS_PORTABLE)
struct Lanes4 {
  double v[4];
};
inline std::uint64_t BitsOf(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
inline double OfBits(std::uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
template <typename Op>
inline Lanes4 Each(Lanes4 a, Lanes4 b, Op op) {
  return {{op(a.v[0], b.v[0]), op(a.v[1], b.v[1]), op(a.v[2], b.v[2]), op(a.v[3], b.v[3])}};
}
inline double Mask(bool b) { return OfBits(b ? ~std::uint64_t{0} : 0); }
inline Lanes4 Load(const double* p) { return {{p[0], p[1], p[2], p[3]}}; }
inline void Store(double* p, Lanes4 a) { std::memcpy(p, a.v, sizeof a.v); }
inline Lanes4 Set(double x) { return {{x, x, x, x}}; }
inline Lanes4 Add(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return x + y; });
}
inline Lanes4 Sub(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return x - y; });
}
inline Lanes4 Mul(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return x * y; });
}
inline Lanes4 Lt(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return Mask(x < y); });
}
inline Lanes4 Gt(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return Mask(x > y); });
}
inline Lanes4 Le(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return Mask(x <= y); });
}
inline Lanes4 Ge(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return Mask(x >= y); });
}
inline Lanes4 Eq(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return Mask(x == y); });
}
inline Lanes4 Unordered(Lanes4 a) {
  return Each(a, a, [](double x, double) { return Mask(x != x); });
}
inline Lanes4 And(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return OfBits(BitsOf(x) & BitsOf(y)); });
}
inline Lanes4 Or(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return OfBits(BitsOf(x) | BitsOf(y)); });
}
inline Lanes4 Not(Lanes4 a) {
  return Each(a, a, [](double x, double) { return OfBits(~BitsOf(x)); });
}
// As SSE2's maxpd/minpd: the second operand where either is NaN.
inline Lanes4 Max(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return x > y ? x : y; });
}
inline Lanes4 Min(Lanes4 a, Lanes4 b) {
  return Each(a, b, [](double x, double y) { return x < y ? x : y; });
}
// Bit i: lane i's sign bit (a mask's truth).
inline int MoveMask(Lanes4 a) {
  int bits = 0;
  for (int i = 0; i < 4; ++i) bits |= static_cast<int>(BitsOf(a.v[i]) >> 63) << i;
  return bits;
}
inline double Lane(Lanes4 a, int i) { return a.v[i]; }

#elif defined(LIMBUS_KERNELS_FOR_AVX2)
struct Lanes4 {
  __m256d v;
};
inline Lanes4 Load(const double* p) { return {_mm256_loadu_pd(p)}; }
inline void Store(double* p, Lanes4 a) { _mm256_storeu_pd(p, a.v); }
inline Lanes4 Set(double x) { return {_mm256_set1_pd(x)}; }
inline Lanes4 Add(Lanes4 a, Lanes4 b) { return {_mm256_add_pd(a.v, b.v)}; }
inline Lanes4 Sub(Lanes4 a, Lanes4 b) { return {_mm256_sub_pd(a.v, b.v)}; }
inline Lanes4 Mul(Lanes4 a, Lanes4 b) { return {_mm256_mul_pd(a.v, b.v)}; }
inline Lanes4 Lt(Lanes4 a, Lanes4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
inline Lanes4 Gt(Lanes4 a, Lanes4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
inline Lanes4 Le(Lanes4 a, Lanes4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
inline Lanes4 Ge(Lanes4 a, Lanes4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
inline Lanes4 Eq(Lanes4 a, Lanes4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_EQ_OQ)}; }
inline Lanes4 Unordered(Lanes4 a) { return {_mm256_cmp_pd(a.v, a.v, _CMP_UNORD_Q)}; }
inline Lanes4 And(Lanes4 a, Lanes4 b) { return {_mm256_and_pd(a.v, b.v)}; }
inline Lanes4 Or(Lanes4 a, Lanes4 b) { return {_mm256_or_pd(a.v, b.v)}; }
inline Lanes4 Not(Lanes4 a) { return {_mm256_xor_pd(a.v, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))}; }
inline Lanes4 Max(Lanes4 a, Lanes4 b) { return {_mm256_max_pd(a.v, b.v)}; }
inline Lanes4 Min(Lanes4 a, Lanes4 b) { return {_mm256_min_pd(a.v, b.v)}; }
inline int MoveMask(Lanes4 a) { return _mm256_movemask_pd(a.v); }
inline double Lane(Lanes4 a, int i) {
  alignas(32) double d[4];
  _mm256_store_pd(d, a.v);
  return d[i];
}

#else  // SSE2: lanes 0-1 in lo, 2-3 in hi
struct Lanes4 {
  __m128d lo, hi;
};
#define LIMBUS_LANES4_EACH(op) \
  { op(a.lo, b.lo), op(a.hi, b.hi) }
inline Lanes4 Load(const double* p) { return {_mm_loadu_pd(p), _mm_loadu_pd(p + 2)}; }
inline void Store(double* p, Lanes4 a) { _mm_storeu_pd(p, a.lo), _mm_storeu_pd(p + 2, a.hi); }
inline Lanes4 Set(double x) { return {_mm_set1_pd(x), _mm_set1_pd(x)}; }
inline Lanes4 Add(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_add_pd); }
inline Lanes4 Sub(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_sub_pd); }
inline Lanes4 Mul(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_mul_pd); }
inline Lanes4 Lt(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_cmplt_pd); }
inline Lanes4 Gt(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_cmpgt_pd); }
inline Lanes4 Le(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_cmple_pd); }
inline Lanes4 Ge(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_cmpge_pd); }
inline Lanes4 Eq(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_cmpeq_pd); }
inline Lanes4 Unordered(Lanes4 a) { return {_mm_cmpunord_pd(a.lo, a.lo), _mm_cmpunord_pd(a.hi, a.hi)}; }
inline Lanes4 And(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_and_pd); }
inline Lanes4 Or(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_or_pd); }
inline Lanes4 Not(Lanes4 a) {
  const __m128d ones = _mm_castsi128_pd(_mm_set1_epi32(-1));
  return {_mm_xor_pd(a.lo, ones), _mm_xor_pd(a.hi, ones)};
}
inline Lanes4 Max(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_max_pd); }
inline Lanes4 Min(Lanes4 a, Lanes4 b) { return LIMBUS_LANES4_EACH(_mm_min_pd); }
#undef LIMBUS_LANES4_EACH
inline int MoveMask(Lanes4 a) { return _mm_movemask_pd(a.lo) | _mm_movemask_pd(a.hi) << 2; }
inline double Lane(Lanes4 a, int i) {
  const __m128d h = i < 2 ? a.lo : a.hi;
  return i % 2 == 0 ? _mm_cvtsd_f64(h) : _mm_cvtsd_f64(_mm_unpackhi_pd(h, h));
}
#endif

// Where `mask`, x; elsewhere y.
inline Lanes4 Select(Lanes4 mask, Lanes4 x, Lanes4 y) { return Or(And(mask, x), And(Not(mask), y)); }
// The lanes' sum as (0 + 2) + (1 + 3), the order every kernel's sums fix.
inline double SumLanes(Lanes4 a) { return (Lane(a, 0) + Lane(a, 2)) + (Lane(a, 1) + Lane(a, 3)); }
inline double MaxLane(Lanes4 a) {
  const double x = Lane(a, 0) > Lane(a, 1) ? Lane(a, 0) : Lane(a, 1),
               y = Lane(a, 2) > Lane(a, 3) ? Lane(a, 2) : Lane(a, 3);
  return x > y ? x : y;
}
inline double MinLane(Lanes4 a) {
  const double x = Lane(a, 0) < Lane(a, 1) ? Lane(a, 0) : Lane(a, 1),
               y = Lane(a, 2) < Lane(a, 3) ? Lane(a, 2) : Lane(a, 3);
  return x < y ? x : y;
}

// Four counts: Add(mask) counts each lane's truth; Total() sums the lanes
// (whole numbers, exact in any order).
#if defined(LIMBUS_KERNELS_PORTABLE)
struct Count4 {
  std::uint64_t c[4] = {0, 0, 0, 0};
  void Add(Lanes4 mask) {
    for (int i = 0; i < 4; ++i) c[i] += BitsOf(mask.v[i]) & 1;
  }
  std::size_t Total() const { return static_cast<std::size_t>(c[0] + c[1] + c[2] + c[3]); }
};
#elif defined(LIMBUS_KERNELS_FOR_AVX2)
struct Count4 {  // each lane subtracts its masks (-1 where true)
  __m256i c = _mm256_setzero_si256();
  void Add(Lanes4 mask) { c = _mm256_sub_epi64(c, _mm256_castpd_si256(mask.v)); }
  std::size_t Total() const {
    const __m128i two = _mm_add_epi64(_mm256_castsi256_si128(c), _mm256_extracti128_si256(c, 1));
    return static_cast<std::size_t>(_mm_cvtsi128_si64(two) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(two, two)));
  }
};
#else
struct Count4 {  // each lane subtracts its masks (-1 where true)
  __m128i lo = _mm_setzero_si128(), hi = _mm_setzero_si128();
  void Add(Lanes4 mask) {
    lo = _mm_sub_epi64(lo, _mm_castpd_si128(mask.lo)), hi = _mm_sub_epi64(hi, _mm_castpd_si128(mask.hi));
  }
  std::size_t Total() const {
    const __m128i two = _mm_add_epi64(lo, hi);
    return static_cast<std::size_t>(_mm_cvtsi128_si64(two) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(two, two)));
  }
};
#endif

// Two doubles, for the one kernel whose order of sums is two lanes
// (NormalEquations: the even and the odd rows apart): one SSE2 register at the
// vector levels, two doubles at the portable one.
#if defined(LIMBUS_KERNELS_PORTABLE)
struct Lanes2 {
  double v[2];
};
inline Lanes2 Pair(double lane0, double lane1) { return {{lane0, lane1}}; }
inline Lanes2 Set2(double x) { return {{x, x}}; }
inline Lanes2 Add(Lanes2 a, Lanes2 b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
inline Lanes2 Mul(Lanes2 a, Lanes2 b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
inline double Lane(Lanes2 a, int i) { return a.v[i]; }
#else
struct Lanes2 {
  __m128d v;
};
inline Lanes2 Pair(double lane0, double lane1) { return {_mm_set_pd(lane1, lane0)}; }
inline Lanes2 Set2(double x) { return {_mm_set1_pd(x)}; }
inline Lanes2 Add(Lanes2 a, Lanes2 b) { return {_mm_add_pd(a.v, b.v)}; }
inline Lanes2 Mul(Lanes2 a, Lanes2 b) { return {_mm_mul_pd(a.v, b.v)}; }
inline double Lane(Lanes2 a, int i) { return i == 0 ? _mm_cvtsd_f64(a.v) : _mm_cvtsd_f64(_mm_unpackhi_pd(a.v, a.v)); }
#endif

}  // namespace limbus::kernels::LIMBUS_KERNEL_LEVEL
