// Internal: the JSON pieces more than one writer in core emits.
#pragma once

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "limbus/conventions.h"
#include "limbus/geometry/conic.h"

namespace limbus::internal {

// {"centre_<unit>": [x, y], "semi_major_<unit>", "semi_minor_<unit>", "tilt_deg"}.
inline nlohmann::ordered_json EllipseJson(const Ellipse& e, const std::string& unit) {
  return {{"centre_" + unit, {e.centre.x(), e.centre.y()}},
          {"semi_major_" + unit, e.semi_major},
          {"semi_minor_" + unit, e.semi_minor},
          {"tilt_deg", DegFromRad(e.tilt_rad)}};
}

// [x, y, z].
inline nlohmann::json Vector3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// [[row 0], [row 1], [row 2]].
inline nlohmann::json Matrix3Json(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

}  // namespace limbus::internal
