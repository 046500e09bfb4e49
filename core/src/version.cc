#include "limbus/version.h"

#include <Eigen/Core>
#include <GeographicLib/Config.h>
#include <ceres/version.h>
#include <opencv2/core/version.hpp>

#include "limbus_config.h"

#define LIMBUS_STR2(x) #x
#define LIMBUS_STR(x) LIMBUS_STR2(x)

namespace limbus {

std::string Version() { return LIMBUS_VERSION_STRING; }

std::string InstructionSet() {
  const std::string arch = LIMBUS_ARCH_STRING;
  return arch.empty() ? "the compiler's default" : arch + " (LIMBUS_ARCH)";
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
