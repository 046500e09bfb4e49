// The bad-metadata cases shared by metadata_test.cc and cli_test.cc: each
// takes the SEVIRI sample, breaks one thing, and names what the error message
// must say.
#pragma once

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace limbus::test {

struct BadMetadataCase {
  std::string name;
  std::function<std::string(nlohmann::json)> make;  // sample JSON -> bad text
  std::vector<std::string> message_parts;           // all must appear
};

inline nlohmann::json SampleJson() {
  std::ifstream in(ResourcePath("meta/seviri_fulldisk_0deg.json"));
  return nlohmann::json::parse(in);
}

inline std::vector<BadMetadataCase> BadMetadataCases() {
  auto edit = [](std::function<void(nlohmann::json&)> f) {
    return [f](nlohmann::json j) {
      f(j);
      return j.dump(2);
    };
  };
  return {
      {"missing_field", edit([](auto& j) { j["sensor"].erase("cfac"); }), {"'sensor.cfac'", "missing"}},
      {"missing_section", edit([](auto& j) { j.erase("satellite"); }), {"'satellite'", "missing"}},
      {"nan_literal",
       [](nlohmann::json j) {
         std::string s = j.dump(2);
         const std::string key = "\"coff\": 1856";
         s.replace(s.find(key), key.size(), "\"coff\": NaN");
         return s;
       },
       {"not valid JSON", "line"}},
      {"nan_string", edit([](auto& j) { j["sensor"]["loff"] = "NaN"; }), {"'sensor.loff'", "a finite number"}},
      {"overflowing_number",
       [](nlohmann::json j) {
         std::string s = j.dump(2);
         const std::string key = "\"distance_m\": 42164000.0";
         s.replace(s.find(key), key.size(), "\"distance_m\": 1e999");
         return s;
       },
       {"not valid JSON", "overflow", "1e999"}},
      {"satellite_inside_body",
       edit([](auto& j) { j["satellite"]["distance_m"] = 6000000.0; }),
       {"'satellite.distance_m'", "inside", "6378137"}},
      {"satellite_inside_body_xyz",
       edit([](auto& j) {
         j["satellite"].erase("distance_m");
         j["satellite"].erase("subsatellite_lon_deg");
         j["satellite"]["position_ecef_m"] = {1000.0, 2000.0, 3000.0};
       }),
       {"'satellite.position_ecef_m'", "inside"}},
      {"zero_cfac", edit([](auto& j) { j["sensor"]["cfac"] = 0; }), {"'sensor.cfac'", "non-zero", "got 0"}},
      {"zero_lfac", edit([](auto& j) { j["sensor"]["lfac"] = 0.0; }), {"'sensor.lfac'", "non-zero"}},
      {"empty_image_width", edit([](auto& j) { j["image"]["width_px"] = 0; }), {"'image.width_px'", "integer in [1,"}},
      {"empty_image_height", edit([](auto& j) { j["image"]["height_px"] = -5; }), {"'image.height_px'", "got -5"}},
      {"fractional_size", edit([](auto& j) { j["image"]["height_px"] = 10.5; }), {"'image.height_px'", "integer"}},
      {"bad_band", edit([](auto& j) { j["image"]["band"] = "radar"; }), {"'image.band'", "\"visible\""}},
      {"bad_sweep", edit([](auto& j) { j["sensor"]["sweep"] = "z"; }), {"'sensor.sweep'", "\"x\""}},
      {"bad_utc", edit([](auto& j) { j["image"]["utc"] = "2024-02-30T00:00:00Z"; }), {"'image.utc'", "no such date"}},
      {"typo_field", edit([](auto& j) { j["sensor"]["cfak"] = 1; }), {"'sensor.cfak'", "not part of the schema"}},
      {"wrong_format", edit([](auto& j) { j["format"] = "something"; }), {"'format'", "limbus-image-metadata"}},
      {"not_an_object", [](nlohmann::json) { return std::string("[1, 2, 3]"); }, {"JSON object"}},
      {"prolate_body",
       edit([](auto& j) {
         j["body"] = {{"name", "egg"}, {"equatorial_radius_m", 1e6}, {"polar_radius_m", 2e6}};
       }),
       {"'body.polar_radius_m'", "must not exceed"}},
  };
}

}  // namespace limbus::test
