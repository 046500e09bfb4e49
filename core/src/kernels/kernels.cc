#include "kernels/kernels.h"

#include <algorithm>
#include <atomic>

namespace limbus {
namespace {

SimdLevel Detect() {
#if LIMBUS_KERNELS_AVX2
  return __builtin_cpu_supports("avx2") ? SimdLevel::kAvx2 : SimdLevel::kBaseline;
#elif LIMBUS_KERNELS_SSE2
  return SimdLevel::kBaseline;
#else
  return SimdLevel::kPortable;
#endif
}

std::atomic<SimdLevel>& Active() {
  static std::atomic<SimdLevel> level{SupportedSimdLevel()};
  return level;
}

}  // namespace

SimdLevel SupportedSimdLevel() {
  static const SimdLevel supported = Detect();
  return supported;
}

SimdLevel ActiveSimdLevel() { return Active().load(std::memory_order_relaxed); }

void SetSimdLevel(SimdLevel level) { Active().store(std::min(level, SupportedSimdLevel()), std::memory_order_relaxed); }

namespace kernels {

// Each level's kernels (kernels_body.h), by the names of its namespace.
#define LIMBUS_KERNELS_OF_LEVEL(level)                                                                              \
  namespace level {                                                                                                 \
  std::size_t GatherFour(const double*, const double*, std::size_t, const NeighbourFrame&, double*, double*,        \
                         std::uint8_t*, double*, bool*);                                                            \
  PassAbout PassOver(Pass, const double*, std::size_t, double);                                                     \
  Between CopyBetween(const double*, std::size_t, double, double, double*);                                         \
  std::size_t OutsideBand(const double*, const double*, std::size_t, const double*, double, double, std::uint32_t*, \
                          std::size_t*);                                                                            \
  void NormalEquations(const double*, const double*, std::size_t, int, double*, double*);                           \
  }
LIMBUS_KERNELS_OF_LEVEL(portable)
#if LIMBUS_KERNELS_SSE2
LIMBUS_KERNELS_OF_LEVEL(sse2)
#endif
#if LIMBUS_KERNELS_AVX2
LIMBUS_KERNELS_OF_LEVEL(avx2)
#endif
#undef LIMBUS_KERNELS_OF_LEVEL

// The level's function `name` called with the arguments that follow.
#if LIMBUS_KERNELS_AVX2
#define LIMBUS_DISPATCH(level, name, ...)          \
  switch (std::min(level, SupportedSimdLevel())) { \
    case SimdLevel::kAvx2:                         \
      return avx2::name(__VA_ARGS__);              \
    case SimdLevel::kBaseline:                     \
      return sse2::name(__VA_ARGS__);              \
    case SimdLevel::kPortable:                     \
      break;                                       \
  }                                                \
  return portable::name(__VA_ARGS__)
#elif LIMBUS_KERNELS_SSE2
#define LIMBUS_DISPATCH(level, name, ...)                                                            \
  return std::min(level, SupportedSimdLevel()) == SimdLevel::kPortable ? portable::name(__VA_ARGS__) \
                                                                       : sse2::name(__VA_ARGS__)
#else
#define LIMBUS_DISPATCH(level, name, ...) \
  (void)level;                            \
  return portable::name(__VA_ARGS__)
#endif

std::size_t GatherFour(SimdLevel level, const double* x, const double* y, std::size_t m, const NeighbourFrame& f,
                       double* t, double* n, std::uint8_t* inside, double* sums, bool* all_inside) {
  LIMBUS_DISPATCH(level, GatherFour, x, y, m, f, t, n, inside, sums, all_inside);
}

PassAbout PassOver(SimdLevel level, Pass pass, const double* v, std::size_t n, double t) {
  LIMBUS_DISPATCH(level, PassOver, pass, v, n, t);
}

Between CopyBetween(SimdLevel level, const double* v, std::size_t n, double lo, double hi, double* out) {
  LIMBUS_DISPATCH(level, CopyBetween, v, n, lo, hi, out);
}

std::size_t OutsideBand(SimdLevel level, const double* t, const double* n, std::size_t size, const double* p,
                        double low, double high, std::uint32_t* outside, std::size_t* tested) {
  LIMBUS_DISPATCH(level, OutsideBand, t, n, size, p, low, high, outside, tested);
}

void NormalEquations(SimdLevel level, const double* j, const double* r, std::size_t rows, int cols, double* jtj,
                     double* jtr) {
  LIMBUS_DISPATCH(level, NormalEquations, j, r, rows, cols, jtj, jtr);
}

#undef LIMBUS_DISPATCH

}  // namespace kernels
}  // namespace limbus
