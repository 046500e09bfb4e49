// Internal: the landmark block of a report (io/landmark_files.h).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "limbus/landmarks/landmark_solution.h"

namespace limbus::internal {

// "landmarks": shorelines, chips per flag, the solution, and (beside a limb) the limb-only estimate,
// which measurement determined each correction and the consistency test.
nlohmann::ordered_json LandmarksJson(const LandmarkReport& report, const std::string& chips_path, bool with_limb);

}  // namespace limbus::internal
