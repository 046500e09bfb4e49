// limbus/io/target_observations.h -- a target's observations as a file
// (docs/targets.md, "limbus-target-observations"): the rays, the error model
// and, for simulated data, the true position; and the report `limbus targets
// solve` writes of them ("limbus-target-report"), written and read here.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/targets/target_geolocation.h"

namespace limbus {

// A target's observations as a file (docs/targets.md): the rays, the error
// model and, for simulated data, the true position.
struct TargetObservations {
  std::vector<TargetRay> rays;
  TargetErrorModel model;
  std::vector<double> time_s;              // per ray, optional (empty when absent)
  std::optional<Eigen::Vector3d> truth_m;  // known for simulated data
  std::string name;                        // free text, e.g. "area A target 7 variant 1"
};

// Throws TargetGeolocationError naming the file and the field.
TargetObservations LoadTargetObservations(const std::filesystem::path& path);
TargetObservations ParseTargetObservations(const std::string& json_text, const std::string& source);
std::string TargetObservationsToJson(const TargetObservations& obs);

// What `limbus targets solve` found: each method's result that ran, the rays
// (positions and directions; the error model stays in the observation file).
struct TargetReport {
  std::string observations;  // the observation file's path, as given
  std::vector<TargetRay> rays;
  std::vector<double> time_s;  // per ray, or empty
  std::optional<CollinearityResult> collinearity;
  std::optional<SinesResult> sines;
  std::optional<OptimalResult> optimal;
  std::optional<Eigen::Vector3d> truth_m;
  std::map<std::string, std::string> not_estimated;  // method -> why it could not run
};

std::string TargetReportToJson(const TargetReport& report);
// InputError naming `source` and the field.
TargetReport ParseTargetReport(const std::string& json_text, const std::string& source);

}  // namespace limbus
