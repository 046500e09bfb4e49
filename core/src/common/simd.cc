#include "limbus/common/simd.h"

#include <algorithm>
#include <atomic>

namespace limbus {
namespace {

SimdLevel Detect() {
#if defined(__AVX2__)
  return SimdLevel::kAvx2;
#elif LIMBUS_HAVE_AVX2_KERNELS
  return __builtin_cpu_supports("avx2") ? SimdLevel::kAvx2 : SimdLevel::kBaseline;
#else
  return SimdLevel::kBaseline;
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

}  // namespace limbus
