#include "limbus/version.h"

#include <Eigen/Core>
#include <GeographicLib/Config.h>
#include <ceres/version.h>
#include <opencv2/core/version.hpp>

#include "limbus/simd.h"
#include "limbus_config.h"

#define LIMBUS_STR2(x) #x
#define LIMBUS_STR(x) LIMBUS_STR2(x)

namespace limbus {

std::string Version() { return LIMBUS_VERSION_STRING; }

namespace {

// The level the compiler targets by default, from its predefined macros.
const char* DefaultLevel() {
#if defined(__x86_64__) && defined(__AVX512F__)
  return "x86-64-v4";
#elif defined(__x86_64__) && defined(__AVX2__) && defined(__FMA__)
  return "x86-64-v3";
#elif defined(__x86_64__) && defined(__SSE4_2__)
  return "x86-64-v2";
#elif defined(__x86_64__)
  return "x86-64";
#elif defined(__aarch64__)
  return "aarch64";
#else
  return "an unnamed target";
#endif
}

}  // namespace

std::string InstructionSet() {
  const std::string arch = LIMBUS_ARCH_STRING;
  const std::string built =
      arch.empty() ? std::string("the compiler's default, ") + DefaultLevel() : arch + " (LIMBUS_ARCH)";
  // The kernels' level changes their speed, not their bits (simd.h).
  return ActiveSimdLevel() == SimdLevel::kAvx2 ? built + ", AVX2 kernels" : built;
}

std::vector<std::pair<std::string, std::string>> CoreDependencyVersions() {
  return {
      {"Eigen",
       LIMBUS_STR(EIGEN_WORLD_VERSION) "." LIMBUS_STR(EIGEN_MAJOR_VERSION) "." LIMBUS_STR(EIGEN_MINOR_VERSION)},
      {"OpenCV", CV_VERSION},
      {"Ceres", CERES_VERSION_STRING},
      {"GeographicLib", GEOGRAPHICLIB_VERSION_STRING},
  };
}

}  // namespace limbus
