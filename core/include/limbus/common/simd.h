// limbus/common/simd.h -- which vector instructions limbus's hand-written
// kernels run with. Every x86-64 processor has SSE2, the build's baseline;
// where the processor also has AVX2 (checked once, at the first call), the
// kernels that gain from it take four doubles a step instead of two. Either
// way each value goes through the same operations and every sum adds the same
// terms in the same order (no fused multiply-adds: the AVX2 kernels are built
// for AVX2 alone), so results are the same to the bit whichever runs
// (tests/simd_test.cc runs the disk pipeline both ways).
#pragma once

namespace limbus {

enum class SimdLevel {
  kBaseline,  // SSE2 on x86-64; what the compiler targets elsewhere
  kAvx2,
};

// The level the kernels use now: the processor's best, unless SetSimdLevel lowered it.
SimdLevel ActiveSimdLevel();
// The best this processor runs (kBaseline off x86-64).
SimdLevel SupportedSimdLevel();
// For tests and benchmarks: the kernels use `level`, or the supported one if
// that is lower, from the next call on (process-wide).
void SetSimdLevel(SimdLevel level);

}  // namespace limbus

// Marks a function whose body is compiled for AVX2 (x86-64 with GCC or clang):
// call it only where ActiveSimdLevel() is kAvx2.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LIMBUS_HAVE_AVX2_KERNELS 1
#define LIMBUS_AVX2_KERNEL __attribute__((target("avx2")))
#else
#define LIMBUS_HAVE_AVX2_KERNELS 0
#endif
