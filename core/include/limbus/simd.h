// limbus/simd.h -- which vector instructions the core's kernels run with.
// Every x86-64 processor has SSE2, the build's baseline; where the processor
// also has AVX2 (checked once, at the first call), the kernels take four
// doubles a step in one register instead of two. Each kernel is written once
// and every level makes the same operations on each value and adds every sum's
// terms in the same order (no fused multiply-adds), so results are the same to
// the bit whichever runs (tests/kernels/kernels_test.cc; tests/kernels/simd_test.cc
// runs the disk pipeline at each level).
#pragma once

namespace limbus {

enum class SimdLevel {
  kPortable,  // plain C++, four doubles a step: any processor, and the reference
  kBaseline,  // SSE2 on x86-64; the same as kPortable elsewhere
  kAvx2,
};

// The level the kernels use now: the processor's best, unless SetSimdLevel lowered it.
SimdLevel ActiveSimdLevel();
// The best this processor runs (kPortable off x86-64).
SimdLevel SupportedSimdLevel();
// For tests and benchmarks: the kernels use `level`, or the supported one if
// that is lower, from the next call on (process-wide).
void SetSimdLevel(SimdLevel level);

}  // namespace limbus
