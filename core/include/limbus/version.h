// limbus/version.h -- limbus's version and the versions of the libraries the
// core was built with (Eigen, OpenCV, Ceres, GeographicLib).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace limbus {

std::string Version();
// (library name, version) pairs for the core's dependencies, in a fixed order.
std::vector<std::pair<std::string, std::string>> CoreDependencyVersions();

}  // namespace limbus
