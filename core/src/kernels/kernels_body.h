// The kernels of kernels.h, written once on Lanes4; kernels_portable.cc,
// kernels_sse2.cc and kernels_avx2.cc each compile them for their level into
// namespace limbus::kernels::<level>, where kernels.cc finds them.
#pragma once

#include <array>
#include <limits>
#include <utility>

#include "kernels/kernels.h"
#include "kernels/lanes4.h"

namespace limbus::kernels::LIMBUS_KERNEL_LEVEL {

std::size_t GatherFour(const double* x, const double* y, std::size_t m, const NeighbourFrame& f, double* t, double* n,
                       std::uint8_t* inside, double* sums, bool* all_inside) {
  const Lanes4 cx = Set(f.cx), cy = Set(f.cy), limit = Set(f.r_o2), tx = Set(f.tx), ty = Set(f.ty);
  const Lanes4 nx = Set(f.nx), ny = Set(f.ny), one = Set(1.0);
  Lanes4 a[8];
  for (auto& v : a) v = Set(0.0);
  int all = 15;
  std::size_t i = 0;
  for (; i + 4 <= m; i += 4) {
    const Lanes4 dx = Sub(Load(x + i), cx), dy = Sub(Load(y + i), cy);
    const Lanes4 in = Lt(Add(Mul(dx, dx), Mul(dy, dy)), limit);  // NaN: out
    const Lanes4 tm = And(in, Add(Mul(tx, dx), Mul(ty, dy))), nm = And(in, Add(Mul(nx, dx), Mul(ny, dy)));
    const Lanes4 t2 = Mul(tm, tm);
    Store(t + i, tm), Store(n + i, nm);
    const int bits = MoveMask(in);
    for (int k = 0; k < 4; ++k) inside[i + static_cast<std::size_t>(k)] = (bits >> k) & 1;
    all &= bits;
    a[0] = Add(a[0], tm), a[1] = Add(a[1], t2), a[2] = Add(a[2], Mul(t2, tm)), a[3] = Add(a[3], Mul(t2, t2));
    a[4] = Add(a[4], nm), a[5] = Add(a[5], Mul(nm, tm)), a[6] = Add(a[6], Mul(nm, t2));
    a[7] = Add(a[7], And(in, one));
  }
  for (int k = 0; k < 8; ++k) sums[k] = SumLanes(a[k]);
  *all_inside = all == 15;
  return i;
}

template <Pass kPass>
PassAbout PassOverAs(const double* v, std::size_t n, double t) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr bool kAll = kPass == Pass::kAll, kUp = kPass == Pass::kUp, kDown = kPass == Pass::kDown;
  const Lanes4 inf = Set(kInf), minus_inf = Set(-kInf), at = Set(t);
  Lanes4 lo = minus_inf, hi = inf, nan = Set(0.0);
  Count4 below, equal;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const Lanes4 x = Load(v + i);
    equal.Add(Eq(x, at));
    if (kAll || kDown) {
      const Lanes4 b = Lt(x, at);
      lo = Max(lo, Select(b, x, minus_inf));
      if (kAll) below.Add(b), nan = Or(nan, Unordered(x));
    }
    if (kAll || kUp) hi = Min(hi, Select(Gt(x, at), x, inf));
  }
  PassAbout out{below.Total(), equal.Total(), MaxLane(lo), MinLane(hi), MoveMask(nan) != 0};
  for (; i < n; ++i) {  // the last n % 4, one at a time
    const double x = v[i];
    out.nan = out.nan || x != x;
    out.below += x < t, out.equal += x == t;
    if (x < t && x > out.below_max) out.below_max = x;
    if (x > t && x < out.above_min) out.above_min = x;
  }
  return out;
}

PassAbout PassOver(Pass pass, const double* v, std::size_t n, double t) {
  switch (pass) {
    case Pass::kUp:
      return PassOverAs<Pass::kUp>(v, n, t);
    case Pass::kDown:
      return PassOverAs<Pass::kDown>(v, n, t);
    case Pass::kAll:
      break;
  }
  return PassOverAs<Pass::kAll>(v, n, t);
}

Between CopyBetween(const double* v, std::size_t n, double lo, double hi, double* out) {
  const Lanes4 low = Set(lo), high = Set(hi);
  Count4 below;
  Lanes4 nan = Set(0.0);
  Between r;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const Lanes4 x = Load(v + i);
    below.Add(Lt(x, low)), nan = Or(nan, Unordered(x));
    const int in = MoveMask(And(Ge(x, low), Le(x, high)));
    // Each stored, kept by the count: a branch on them is mispredicted on fresh values.
    for (int k = 0; k < 4; ++k) out[r.copied] = Lane(x, k), r.copied += static_cast<std::size_t>((in >> k) & 1);
  }
  r.below = below.Total(), r.nan = MoveMask(nan) != 0;
  for (; i < n; ++i) {
    const double x = v[i];
    r.below += x < lo, r.nan = r.nan || x != x;
    if (x >= lo && x <= hi) out[r.copied++] = x;
  }
  return r;
}

std::size_t OutsideBand(const double* t, const double* n, std::size_t size, const double* p, double low, double high,
                        std::uint32_t* outside, std::size_t* tested) {
  const Lanes4 s0 = Set(p[0]), s1 = Set(p[1]), s2 = Set(p[2]), lower = Set(low), upper = Set(high);
  std::size_t count = 0, i = 0;
  for (; i + 4 <= size; i += 4) {
    const Lanes4 tt = Load(t + i);
    const Lanes4 r = Sub(Load(n + i), Add(s0, Mul(tt, Add(s1, Mul(tt, s2)))));
    const int out = MoveMask(Not(And(Ge(r, lower), Le(r, upper))));  // NaN: out
    if (out == 0) continue;
    for (int k = 0; k < 4; ++k)
      if (out & (1 << k)) outside[count++] = static_cast<std::uint32_t>(i + static_cast<std::size_t>(k));
  }
  *tested = i;
  return count;
}

template <int P>
void NormalEquationsOf(const double* j, const double* r, std::size_t rows, double* jtj, double* jtr) {
  constexpr int kUpper = P * (P + 1) / 2;  // jtj's upper triangle row by row, then jtr
  Lanes2 h[kUpper], g[P], b[P];
  for (auto& v : h) v = Set2(0.0);
  for (auto& v : g) v = Set2(0.0);
  const auto add_rows = [&](const double* even, const double* odd, double r_even, double r_odd) {
    for (int a = 0; a < P; ++a) b[a] = Pair(even[a], odd[a]);
    const Lanes2 rr = Pair(r_even, r_odd);
    int k = 0;
    for (int a = 0; a < P; ++a) {
      for (int c = a; c < P; ++c, ++k) h[k] = Add(h[k], Mul(b[a], b[c]));
      g[a] = Add(g[a], Mul(b[a], rr));
    }
  };
  std::size_t i = 0;
  for (; i + 2 <= rows; i += 2) add_rows(j + P * i, j + P * (i + 1), jtr ? r[i] : 0.0, jtr ? r[i + 1] : 0.0);
  double h0[kUpper], h1[kUpper], g0[P], g1[P];
  for (int k = 0; k < kUpper; ++k) h0[k] = Lane(h[k], 0), h1[k] = Lane(h[k], 1);
  for (int a = 0; a < P; ++a) g0[a] = Lane(g[a], 0), g1[a] = Lane(g[a], 1);
  if (i < rows) {  // the last of an odd count, an even row: lane 0's
    const double* row = j + P * i;
    int k = 0;
    for (int a = 0; a < P; ++a) {
      for (int c = a; c < P; ++c, ++k) h0[k] += row[a] * row[c];
      if (jtr) g0[a] += row[a] * r[i];
    }
  }
  int k = 0;
  for (int a = 0; a < P; ++a) {
    for (int c = a; c < P; ++c, ++k) jtj[a * P + c] = jtj[c * P + a] = h0[k] + h1[k];
    if (jtr) jtr[a] = g0[a] + g1[a];
  }
}

using NormalKernel = void (*)(const double*, const double*, std::size_t, double*, double*);
template <int... K>
constexpr std::array<NormalKernel, sizeof...(K)> NormalKernels(std::integer_sequence<int, K...>) {
  return {&NormalEquationsOf<K + 1>...};
}

void NormalEquations(const double* j, const double* r, std::size_t rows, int cols, double* jtj, double* jtr) {
  static constexpr auto kKernels = NormalKernels(std::make_integer_sequence<int, 8>{});
  kKernels[static_cast<std::size_t>(cols - 1)](j, r, rows, jtj, jtr);
}

}  // namespace limbus::kernels::LIMBUS_KERNEL_LEVEL
