#include "limbus/common/normal_equations.h"

#include <array>
#include <stdexcept>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace limbus {
namespace {

// Lane 0 sums the even rows, lane 1 the odd ones; the upper triangle of jtj
// row by row (k = 0 .. P (P + 1) / 2 - 1), then jtr.
template <int P>
struct LaneSums {
  static constexpr int kUpper = P * (P + 1) / 2;
  double h[2][kUpper] = {}, g[2][P] = {};

  void AddRow(int lane, const double* b, double r, bool with_r) {
    int k = 0;
    for (int a = 0; a < P; ++a) {
      for (int c = a; c < P; ++c) h[lane][k++] += b[a] * b[c];
      if (with_r) g[lane][a] += b[a] * r;
    }
  }

  void Write(double* jtj, double* jtr) const {
    int k = 0;
    for (int a = 0; a < P; ++a) {
      for (int c = a; c < P; ++c, ++k) jtj[a * P + c] = jtj[c * P + a] = h[0][k] + h[1][k];
      if (jtr) jtr[a] = g[0][a] + g[1][a];
    }
  }
};

template <int P>
void NormalEquationsOf(const double* j, const double* r, std::size_t rows, double* jtj, double* jtr) {
  LaneSums<P> s;
  std::size_t i = 0;
#if defined(__SSE2__)
  {
    // Two rows a step: b[a] holds column a of both, each product and sum one
    // instruction for the two lanes (the same operations the scalar loop makes).
    __m128d h[LaneSums<P>::kUpper], g[P];
    for (auto& v : h) v = _mm_setzero_pd();
    for (auto& v : g) v = _mm_setzero_pd();
    for (; i + 2 <= rows; i += 2) {
      const double* row = j + P * i;
      __m128d b[P];
      for (int a = 0; a < P; ++a) b[a] = _mm_loadh_pd(_mm_load_sd(row + a), row + P + a);
      const __m128d rr = jtr ? _mm_loadu_pd(r + i) : _mm_setzero_pd();
      int k = 0;
      for (int a = 0; a < P; ++a) {
        for (int c = a; c < P; ++c, ++k) h[k] = _mm_add_pd(h[k], _mm_mul_pd(b[a], b[c]));
        g[a] = _mm_add_pd(g[a], _mm_mul_pd(b[a], rr));
      }
    }
    for (int k = 0; k < LaneSums<P>::kUpper; ++k) _mm_storel_pd(&s.h[0][k], h[k]), _mm_storeh_pd(&s.h[1][k], h[k]);
    for (int a = 0; a < P; ++a) _mm_storel_pd(&s.g[0][a], g[a]), _mm_storeh_pd(&s.g[1][a], g[a]);
  }
#endif
  for (; i < rows; ++i) s.AddRow(static_cast<int>(i % 2), j + P * i, jtr ? r[i] : 0.0, jtr != nullptr);
  s.Write(jtj, jtr);
}

// NormalEquationsOf<1> .. <8>, by column count - 1.
using Kernel = void (*)(const double*, const double*, std::size_t, double*, double*);
template <int... K>
constexpr std::array<Kernel, sizeof...(K)> Kernels(std::integer_sequence<int, K...>) {
  return {&NormalEquationsOf<K + 1>...};
}
constexpr auto kKernels = Kernels(std::make_integer_sequence<int, 8>{});

}  // namespace

void NormalEquations(const double* jacobian, const double* residuals, std::size_t rows, int cols, double* jtj,
                     double* jtr) {
  if (cols < 1 || cols > static_cast<int>(kKernels.size()))
    throw std::invalid_argument("NormalEquations: cols must be 1 to 8");
  kKernels[static_cast<std::size_t>(cols - 1)](jacobian, residuals, rows, jtj, jtr);
}

}  // namespace limbus
