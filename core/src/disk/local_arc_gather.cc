#include "disk/local_arc_gather.h"

#include <algorithm>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace limbus::internal {
namespace {

#if defined(__SSE2__)
// Lanes 0-1 and 2-3 in two registers a sum, in three loops (the frame; the
// powers of t; n's): all eight sums in one loop take sixteen registers, all
// SSE2 has, and spill.
std::size_t GatherFourSse2(const double* x, const double* y, std::size_t m, const NeighbourFrame& f, double* t,
                           double* n, std::uint8_t* inside, double* sums, bool* all_inside) {
  const std::size_t m4 = m - m % 4;
  {
    const __m128d cx = _mm_set1_pd(f.cx), cy = _mm_set1_pd(f.cy), limit = _mm_set1_pd(f.r_o2);
    const __m128d tx = _mm_set1_pd(f.tx), ty = _mm_set1_pd(f.ty), nx = _mm_set1_pd(f.nx), ny = _mm_set1_pd(f.ny);
    int all = 3;
    for (std::size_t i = 0; i < m4; i += 2) {
      const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + i), cx), dy = _mm_sub_pd(_mm_loadu_pd(y + i), cy);
      const __m128d in = _mm_cmplt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), limit);  // NaN: out
      const __m128d tt = _mm_add_pd(_mm_mul_pd(tx, dx), _mm_mul_pd(ty, dy));
      const __m128d nn = _mm_add_pd(_mm_mul_pd(nx, dx), _mm_mul_pd(ny, dy));
      _mm_storeu_pd(t + i, _mm_and_pd(in, tt)), _mm_storeu_pd(n + i, _mm_and_pd(in, nn));
      const int bits = _mm_movemask_pd(in);
      inside[i] = bits & 1, inside[i + 1] = bits >> 1;
      all &= bits;
    }
    *all_inside = all == 3;
  }
  auto add_lanes = [](__m128d a, __m128d b) {  // (0 + 2) + (1 + 3)
    const __m128d pair = _mm_add_pd(a, b);
    return _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair));
  };
  {
    __m128d a[2][4];
    for (auto& half : a)
      for (auto& v : half) v = _mm_setzero_pd();
    for (std::size_t i = 0; i < m4; i += 4)
      for (std::size_t h = 0; h < 2; ++h) {
        const __m128d tm = _mm_loadu_pd(t + i + 2 * h), t2 = _mm_mul_pd(tm, tm);
        a[h][0] = _mm_add_pd(a[h][0], tm), a[h][1] = _mm_add_pd(a[h][1], t2);
        a[h][2] = _mm_add_pd(a[h][2], _mm_mul_pd(t2, tm)), a[h][3] = _mm_add_pd(a[h][3], _mm_mul_pd(t2, t2));
      }
    for (int k = 0; k < 4; ++k) sums[k] = add_lanes(a[0][k], a[1][k]);
  }
  {
    __m128d a[2][3];
    for (auto& half : a)
      for (auto& v : half) v = _mm_setzero_pd();
    for (std::size_t i = 0; i < m4; i += 4)
      for (std::size_t h = 0; h < 2; ++h) {
        const __m128d tm = _mm_loadu_pd(t + i + 2 * h), nm = _mm_loadu_pd(n + i + 2 * h), t2 = _mm_mul_pd(tm, tm);
        a[h][0] = _mm_add_pd(a[h][0], nm), a[h][1] = _mm_add_pd(a[h][1], _mm_mul_pd(nm, tm));
        a[h][2] = _mm_add_pd(a[h][2], _mm_mul_pd(nm, t2));
      }
    for (int k = 0; k < 3; ++k) sums[4 + k] = add_lanes(a[0][k], a[1][k]);
  }
  std::size_t count = 0;  // whole numbers: exact in any order
  for (std::size_t i = 0; i < m4; ++i) count += inside[i];
  sums[7] = static_cast<double>(count);
  return m4;
}
#endif

#if LIMBUS_HAVE_AVX2_KERNELS
LIMBUS_AVX2_KERNEL std::size_t GatherFourAvx2(const double* x, const double* y, std::size_t m, const NeighbourFrame& f,
                                              double* t, double* n, std::uint8_t* inside, double* sums,
                                              bool* all_inside) {
  const __m256d cx = _mm256_set1_pd(f.cx), cy = _mm256_set1_pd(f.cy), limit = _mm256_set1_pd(f.r_o2);
  const __m256d tx = _mm256_set1_pd(f.tx), ty = _mm256_set1_pd(f.ty);
  const __m256d nx = _mm256_set1_pd(f.nx), ny = _mm256_set1_pd(f.ny), one = _mm256_set1_pd(1.0);
  __m256d a[8];
  for (auto& v : a) v = _mm256_setzero_pd();
  bool all = true;
  std::size_t i = 0;
  for (; i + 4 <= m; i += 4) {
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(x + i), cx), dy = _mm256_sub_pd(_mm256_loadu_pd(y + i), cy);
    const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d in = _mm256_cmp_pd(d2, limit, _CMP_LT_OQ);  // NaN: out, as _mm_cmplt_pd
    const __m256d tt = _mm256_add_pd(_mm256_mul_pd(tx, dx), _mm256_mul_pd(ty, dy));
    const __m256d nn = _mm256_add_pd(_mm256_mul_pd(nx, dx), _mm256_mul_pd(ny, dy));
    const __m256d tm = _mm256_and_pd(in, tt), nm = _mm256_and_pd(in, nn), t2 = _mm256_mul_pd(tm, tm);
    _mm256_storeu_pd(t + i, tm), _mm256_storeu_pd(n + i, nm);
    const int bits = _mm256_movemask_pd(in);
    for (int k = 0; k < 4; ++k) inside[i + static_cast<std::size_t>(k)] = (bits >> k) & 1;
    all = all && bits == 15;
    a[0] = _mm256_add_pd(a[0], tm), a[1] = _mm256_add_pd(a[1], t2), a[2] = _mm256_add_pd(a[2], _mm256_mul_pd(t2, tm));
    a[3] = _mm256_add_pd(a[3], _mm256_mul_pd(t2, t2)), a[4] = _mm256_add_pd(a[4], nm);
    a[5] = _mm256_add_pd(a[5], _mm256_mul_pd(nm, tm)), a[6] = _mm256_add_pd(a[6], _mm256_mul_pd(nm, t2));
    a[7] = _mm256_add_pd(a[7], _mm256_and_pd(in, one));
  }
  for (int k = 0; k < 8; ++k) {
    const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(a[k]), _mm256_extractf128_pd(a[k], 1));  // (0 + 2, 1 + 3)
    sums[k] = _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair));
  }
  *all_inside = all;
  return i;
}
#endif

}  // namespace

std::size_t GatherFour(SimdLevel level, const double* x, const double* y, std::size_t m, const NeighbourFrame& f,
                       double* t, double* n, std::uint8_t* inside, double* sums, bool* all_inside) {
#if LIMBUS_HAVE_AVX2_KERNELS
  if (std::min(level, SupportedSimdLevel()) == SimdLevel::kAvx2)
    return GatherFourAvx2(x, y, m, f, t, n, inside, sums, all_inside);
#endif
#if defined(__SSE2__)
  return GatherFourSse2(x, y, m, f, t, n, inside, sums, all_inside);
#else
  (void)level, (void)x, (void)y, (void)m, (void)f, (void)t, (void)n, (void)inside;
  for (int k = 0; k < 8; ++k) sums[k] = 0;
  *all_inside = true;
  return 0;
#endif
}

}  // namespace limbus::internal
