#include "limbus/simulation/target_simulation_report.h"

#include <algorithm>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/json_writer.h"

namespace limbus {
namespace {

using internal::Vector3Json;

nlohmann::json MatrixJson(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

nlohmann::json TableJson(const TargetSigmaTable& t) {
  return {{"sigma_x", MatrixJson(t.sigma_m[0])},
          {"sigma_y", MatrixJson(t.sigma_m[1])},
          {"sigma_z", MatrixJson(t.sigma_m[2])},
          {"total", MatrixJson(t.Total())}};
}

nlohmann::json ConfigJson(const TargetSimulationConfig& c, const TargetSimulationResult& result) {
  return {{"altitude_m", c.altitude_m},
          {"inclination_deg", result.inclination_deg},
          {"area_lat_deg", c.area_lat_deg},
          {"area_lon_deg", c.area_lon_deg},
          {"exposures", c.exposures},
          {"interval_s", result.interval_s},
          {"schedule", c.schedule == ExposureSchedule::kKeepPitch ? "keep-pitch" : "keep-interval"},
          {"focal_length_m", c.focal_length_m},
          {"pixel_pitch_m", c.pixel_pitch_m},
          {"tracker_sigma_arcsec", Vector3Json(c.tracker_sigma_arcsec)},
          {"tracker_draw", c.tracker_draw == ErrorDraw::kPerExposure ? "per-exposure" : "per-variant"},
          {"calibration", c.calibration == CalibrationMode::kGiven ? "given" : "simulated"},
          {"calibration_rms_arcsec", Vector3Json(result.calibration_rms_arcsec)},
          {"calibration_model_arcsec", Vector3Json(result.calibration_predicted_arcsec)},
          {"gps_sigma_m", c.gps_sigma_m},
          {"focal_length_rel_sigma", c.focal_length_rel_sigma}};
}

nlohmann::json AreaJson(const AreaResult& ar, const TargetSigmaTable& paper) {
  nlohmann::json a;
  a["side_m"] = ar.geometry.side_m;
  a["collinearity_sines_max_relative_difference"] = CollinearitySinesGap(ar);
  a["collinearity"] = TableJson(ar.collinearity);
  a["sines"] = TableJson(ar.sines);
  a["optimal"] = TableJson(ar.optimal);
  a["optimal_predicted"] = TableJson(ar.optimal_predicted);
  a["cramer_rao"] = TableJson(ar.cramer_rao);
  a["paper"] = TableJson(paper);
  a["sines_pairs_per_target"] = ar.sines_pairs_per_target;
  a["sines_degenerate_pairs"] = ar.sines_degenerate_pairs;
  a["optimal_rejected_rays"] = ar.optimal_rejected_rays;
  a["first_last_ray_angle_deg"] = ar.geometry.first_last_angle_deg;
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : ar.geometry.targets_m) targets.push_back(Vector3Json(t));
  a["targets_m"] = targets;
  nlohmann::json exposures = nlohmann::json::array();
  for (const auto& e : ar.geometry.exposures)
    exposures.push_back({{"time_s", e.time_s},
                         {"pitch_deg", e.pitch_deg},
                         {"roll_deg", e.roll_deg},
                         {"camera_position_m", Vector3Json(e.camera_position_m)}});
  a["exposures"] = exposures;
  return a;
}

}  // namespace

double CollinearitySinesGap(const AreaResult& ar) {
  return (ar.collinearity.Total().cwiseQuotient(ar.sines.Total()).array() - 1.0).abs().maxCoeff();
}

double MedianSinesToPaperRatio(const TargetSimulationResult& result, int table) {
  std::vector<double> ratios;  // total error, law of sines / paper, both areas
  for (int area = 0; area < 2; ++area) {
    const Eigen::Matrix4d ratio = result.areas[area].sines.Total().cwiseQuotient(PaperSigmaTable(table, area).Total());
    ratios.insert(ratios.end(), ratio.data(), ratio.data() + 16);
  }
  std::sort(ratios.begin(), ratios.end());
  return 0.5 * (ratios[15] + ratios[16]);
}

std::string TargetSimulationReportJson(const TargetSimulationResult& result, int table, double seconds) {
  const TargetSimulationConfig& c = result.config;
  nlohmann::json report;
  report["table"] = table;
  report["variants"] = c.variants;
  report["seed"] = c.seed;
  report["seconds"] = seconds;
  report["units"] = "metres; sigma_* are RMS errors in J (ECEF) over the variants; [r][c] is target 4c + r + 1";
  report["config"] = ConfigJson(c, result);
  for (int area = 0; area < 2; ++area) {
    const AreaResult& ar = result.areas[area];
    report["areas"][ar.geometry.name] = AreaJson(ar, PaperSigmaTable(table, area));
  }
  report["median_ratio_sines_to_paper"] = MedianSinesToPaperRatio(result, table);
  return report.dump(2) + "\n";
}

}  // namespace limbus
