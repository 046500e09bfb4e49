# Warnings and sanitizers for limbus's own targets (not for dependencies).
add_library(limbus_warnings INTERFACE)
target_compile_options(limbus_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2
  $<$<BOOL:${LIMBUS_WERROR}>:-Werror>)

# Math functions need not set errno (nothing here reads it): clang then
# computes sin and cos of one angle in one sincos call, as GCC does anyway
# (clang's aux-plane stage took 0.52 ms against GCC's 0.29), and either
# compiler inlines sqrt without its errno call. The values are the same.
add_compile_options(-fno-math-errno)

# LIMBUS_ARCH (README, "Speed"): e.g. x86-64-v3 (AVX2, 2013 on) takes 7 % off
# the disk pipeline, and a binary that will not start on an older processor.
# Without contraction into fused multiply-adds, so that the arithmetic is the
# portable build's; only Eigen's vectorised sums add in another order (reports
# within 2.3e-7 relative of the portable build's, flags and points the same).
if(LIMBUS_ARCH)
  add_compile_options(-march=${LIMBUS_ARCH} -ffp-contract=off)
endif()

if(LIMBUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(LIMBUS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LIMBUS_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14 cmake ...")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
