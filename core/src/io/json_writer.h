// Internal: the JSON pieces more than one writer in core emits.
#pragma once

#include <string>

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

}  // namespace limbus::internal
