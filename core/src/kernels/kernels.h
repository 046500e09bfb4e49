// The core's vector kernels, each written once on Lanes4 (lanes4.h) in
// kernels_body.h and compiled for three levels (limbus/simd.h): portable C++,
// SSE2, AVX2. The functions here run the level asked for, or the best the
// processor has below it; every level gives the same bits
// (tests/kernels/kernels_test.cc checks each against the portable one and
// against the scalar loop its comment writes out). Private to the core.
#pragma once

#include <cstddef>
#include <cstdint>

#include "limbus/simd.h"

// LIMBUS_KERNELS_SSE2 and LIMBUS_KERNELS_AVX2 (core/CMakeLists.txt): the
// levels this build compiled. LIMBUS_AVX2_FUNCTION marks a function the
// compiler may vectorise for AVX2 from plain loops (geometry/conic.cc's
// distances, each value on its own: the same bits); call it only where
// ActiveSimdLevel() is kAvx2.
#if LIMBUS_KERNELS_AVX2
#define LIMBUS_AVX2_FUNCTION __attribute__((target("avx2")))
#endif

namespace limbus::kernels {

// Rule (17)'s gather (disk/outlier_rules.cc): a point's neighbours in its
// (t, n) frame, t = tx dx + ty dy, n = nx dx + ny dy for (dx, dy) = (x - cx,
// y - cy), and the sums of the fit n = p0 + p1 t + p2 t^2 over those within
// r_o (dx^2 + dy^2 < r_o2).
struct NeighbourFrame {
  double cx = 0, cy = 0, r_o2 = 0, tx = 0, ty = 0, nx = 0, ny = 0;
};

// Of the neighbours (x, y)[0, m): inside[i] = 1 where within r_o (0 where not,
// or NaN), (t, n) of those inside (+0 for the others), and into sums (st, st2,
// st3, st4, sn, snt, snt2, count) the terms of those inside, for the first
// m - m % 4 of them: neighbour i's terms summed in lane i % 4 in order, the
// lanes added as (0 + 2) + (1 + 3). Returns m - m % 4; the caller adds the
// last m % 4 after, in order. `all_inside`: none of those fell outside.
std::size_t GatherFour(SimdLevel level, const double* x, const double* y, std::size_t m, const NeighbourFrame& f,
                       double* t, double* n, std::uint8_t* inside, double* sums, bool* all_inside);

// One pass over v[0, n) about a value t (statistics.cc's ranks from a guess).
struct PassAbout {
  std::size_t below = 0, equal = 0;     // values < t, == t
  double below_max = 0, above_min = 0;  // the largest < t (-inf if none), the smallest > t (+inf if none)
  bool nan = false;                     // a NaN among them (kAll only)
};
enum class Pass {
  kAll,   // all of PassAbout
  kUp,    // equal and above_min
  kDown,  // equal and below_max
};
PassAbout PassOver(SimdLevel level, Pass pass, const double* v, std::size_t n, double t);

// Copies the values of v[0, n) in [lo, hi] to out, in order (out holds n);
// counts those < lo and says whether one is NaN.
struct Between {
  std::size_t copied = 0, below = 0;
  bool nan = false;
};
Between CopyBetween(SimdLevel level, const double* v, std::size_t n, double lo, double hi, double* out);

// Of the first size - size % 4 points (t, n)[i], writes to outside[] in order
// the indices whose residual n - (p[0] + t (p[1] + t p[2])) lies outside [low,
// high] (NaN: outside), and returns how many; *tested = size - size % 4.
std::size_t OutsideBand(SimdLevel level, const double* t, const double* n, std::size_t size, const double* p,
                        double low, double high, std::uint32_t* outside, std::size_t* tested);

// jtj (cols x cols, column-major, both triangles) and jtr (cols; null: the
// residuals are not read) of the row-major rows x cols Jacobian j, cols 1 to
// 8 (common/normal_equations.h checks): the even rows summed in lane 0 and the
// odd ones in lane 1, each in row order, then the two lanes added.
void NormalEquations(SimdLevel level, const double* j, const double* r, std::size_t rows, int cols, double* jtj,
                     double* jtr);

}  // namespace limbus::kernels
