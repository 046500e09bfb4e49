// The gather at the heart of rule (17)'s robust local arcs (outlier_rules.cc):
// a point's neighbours in its (t, n) frame and the sums of the least-squares
// fit n = p0 + p1 t + p2 t^2 over those within r_o. Private to the core;
// tests/simd_test.cc pins its order of summation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "limbus/common/simd.h"

namespace limbus::internal {

// The neighbourhood's point (cx, cy), r_o^2, and the frame: t = tx dx + ty dy,
// n = nx dx + ny dy for (dx, dy) = (x - cx, y - cy).
struct NeighbourFrame {
  double cx = 0, cy = 0, r_o2 = 0, tx = 0, ty = 0, nx = 0, ny = 0;
};

// Of the neighbours (x, y)[0, m): inside[i] = 1 where dx^2 + dy^2 < r_o^2 (0
// where not, or NaN), (t, n) of those inside (+0 for the others, which the
// caller drops), and into sums (st, st2, st3, st4, sn, snt, snt2, count) the
// terms of those inside, for the first m - m % 4 of them: neighbour i's terms
// summed in lane i % 4 in order, the lanes added as (0 + 2) + (1 + 3). The last
// m % 4 are left to the caller, which adds them after in order. Returns
// m - m % 4 (0 and sums of 0 where the build has no SSE2). AVX2 (`level`,
// simd.h) holds the four lanes in one register, SSE2 in two: the same bits
// either way.
// `all_inside`: no neighbour of those fell outside.
std::size_t GatherFour(SimdLevel level, const double* x, const double* y, std::size_t m, const NeighbourFrame& f,
                       double* t, double* n, std::uint8_t* inside, double* sums, bool* all_inside);

}  // namespace limbus::internal
