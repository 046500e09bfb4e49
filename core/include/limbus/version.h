// limbus/version.h -- limbus's version and the versions of the libraries the
// core was built with (Eigen, OpenCV, Ceres, GeographicLib).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace limbus {

std::string Version();
// The instruction set the core was built for: the compiler's default, or the
// LIMBUS_ARCH it was configured with (the numbers of two such builds agree to
// about 1e-7 relative, not to the bit), and ", AVX2 kernels" where the
// hand-written kernels run with AVX2 (limbus/simd.h: the same bits).
std::string InstructionSet();
// (library name, version) pairs for the core's dependencies, in a fixed order.
std::vector<std::pair<std::string, std::string>> CoreDependencyVersions();

}  // namespace limbus
