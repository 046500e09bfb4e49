// `limbus targets simulate|solve`: ground-target geolocation from a sequence
// of low-orbit exposures (paper 001, SPEC part 2).
#include <algorithm>
#include <chrono>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "limbus/conventions.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/io/output_files.h"
#include "limbus/io/target_observations.h"
#include "limbus/simulation/target_simulation.h"
#include "limbus/simulation/target_simulation_report.h"
#include "limbus/targets/target_geolocation.h"
#include "viewer/viewer.h"

namespace limbus::app {
namespace {

struct SimulateTargetsOptions {
  int table = 1;
  int variants = 100;
  std::optional<std::uint64_t> seed;
  std::string report, write_obs;
  CalibrationMode calibration = CalibrationMode::kGiven;
  ErrorDraw tracker_draw = ErrorDraw::kPerExposure;
  ExposureSchedule schedule = ExposureSchedule::kKeepPitch;
  std::optional<double> focal_length_m;
  double focal_length_error = 0.0;
  std::string obs_area = "A";
  int obs_target = 7;
  int obs_variant = 1;
};

struct SolveOptions {
  std::string obs, report, method = "all", screenshot, layout, size = "1024x512";
};

const char* kAxis[3] = {"sigma_x", "sigma_y", "sigma_z"};

// Three 4x4 matrices side by side: limbus, the paper, their ratio.
void PrintComparison(std::ostream& os, const TargetSigmaTable& ours, const TargetSigmaTable& paper) {
  os << "            limbus, m                    paper, m                     ratio limbus/paper\n";
  for (int axis = 0; axis < 3; ++axis) {
    for (int r = 0; r < 4; ++r) {
      os << "  " << std::left << std::setw(9) << (r == 0 ? kAxis[axis] : "") << std::right << std::fixed;
      for (int c = 0; c < 4; ++c) os << std::setw(6) << std::setprecision(1) << ours.sigma_m[axis](r, c);
      os << "   ";
      for (int c = 0; c < 4; ++c) os << std::setw(6) << std::setprecision(1) << paper.sigma_m[axis](r, c);
      os << "   ";
      for (int c = 0; c < 4; ++c)
        os << std::setw(6) << std::setprecision(2) << ours.sigma_m[axis](r, c) / paper.sigma_m[axis](r, c);
      os << "\n";
    }
  }
}

TargetSimulationConfig ConfigFromOptions(const SimulateTargetsOptions& o) {
  TargetSimulationConfig c = TargetSimulationConfig::PaperTable(o.table);
  c.variants = o.variants;
  if (o.seed) c.seed = *o.seed;
  c.calibration = o.calibration;
  c.tracker_draw = o.tracker_draw;
  c.schedule = o.schedule;
  if (o.focal_length_m) c.focal_length_m = *o.focal_length_m;
  c.focal_length_rel_sigma = o.focal_length_error;
  try {
    c.Check();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  return c;
}

void PrintSetUp(std::ostream& os, int table, const TargetSimulationConfig& c, const TargetSimulationResult& result,
                double seconds) {
  os << "Table " << table << " of Tkachenko 2018: " << c.variants << " Monte Carlo variants, seed " << c.seed << ", "
     << std::fixed << std::setprecision(2) << seconds << " s\n";
  const auto& ex = result.areas[0].geometry.exposures;
  os << std::setprecision(2) << "orbit: circular, " << c.altitude_m / 1e3 << " km, sun-synchronous (inclination "
     << result.inclination_deg << " deg), descending over " << c.area_lat_deg << " N " << c.area_lon_deg << " E\n";
  os << "exposures: " << c.exposures << ", " << result.interval_s << " s apart, pitch " << ex.front().pitch_deg
     << " to " << ex.back().pitch_deg << " deg ("
     << (c.schedule == ExposureSchedule::kKeepPitch ? "pitch range kept; 7 s spacing would give +-21.2 deg"
                                                    : "7 s spacing kept")
     << "), aimed at target 7\n";
  os << std::setprecision(1) << "star tracker: " << c.tracker_sigma_arcsec.transpose() << " arcsec, "
     << (c.tracker_draw == ErrorDraw::kPerExposure ? "per exposure" : "per variant") << "; GPS " << c.gps_sigma_m
     << " m per exposure; pixel " << c.pixel_pitch_m * 1e6 << " um, focal length " << std::setprecision(3)
     << c.focal_length_m << " m\n";
  os << std::setprecision(2) << "calibration residual ("
     << (c.calibration == CalibrationMode::kGiven ? "given" : "simulated calibration pass")
     << "), arcsec RMS over the variants: " << result.calibration_rms_arcsec.transpose() << " (model "
     << result.calibration_predicted_arcsec.transpose() << ")\n";
  if (c.focal_length_rel_sigma > 0.0)
    os << "extra term, not in the paper's budget: focal-length error " << c.focal_length_rel_sigma * 100
       << " % per variant\n";
}

// One area: the three estimators' tables beside the paper's and a summary.
void PrintArea(std::ostream& os, int paper_table, const AreaResult& ar, const TargetSigmaTable& paper) {
  const std::pair<const char*, const TargetSigmaTable*> estimators[] = {
      {"collinearity", &ar.collinearity}, {"sines", &ar.sines}, {"optimal", &ar.optimal}};
  for (const auto& [name, table] : estimators) {
    os << "\nArea " << ar.geometry.name << " (" << std::setprecision(0) << ar.geometry.side_m / 1e3 << " km), " << name
       << (std::string(name) == "sines" ? " (paper's Table " + std::to_string(paper_table) + " is this method)" : "")
       << "\n";
    PrintComparison(os, *table, paper);
  }
  const Eigen::Matrix4d total_sines = ar.sines.Total(), total_paper = paper.Total();
  os << std::setprecision(1) << "Area " << ar.geometry.name << " at target 7, sqrt(sx^2+sy^2+sz^2): collinearity "
     << ar.collinearity.Total()(2, 1) << " m, sines " << total_sines(2, 1) << " m, optimal " << ar.optimal.Total()(2, 1)
     << " m (its own sigma " << ar.optimal_predicted.Total()(2, 1) << ", Cramer-Rao " << ar.cramer_rao.Total()(2, 1)
     << "), paper " << total_paper(2, 1) << " m; far corner (target 13): sines " << total_sines(0, 3) << " m, paper "
     << total_paper(0, 3) << " m\n";
  os << "  collinearity and sines differ by at most " << std::setprecision(1) << 100.0 * CollinearitySinesGap(ar)
     << " % (total error, over the 16 targets)\n";
  os << "  sines pairs per target " << ar.sines_pairs_per_target << ", degenerate pairs skipped "
     << ar.sines_degenerate_pairs << ", rays the optimal estimator rejected " << ar.optimal_rejected_rays << "\n";
}

void WriteObservationFile(const SimulateTargetsOptions& o, const TargetSimulationConfig& c,
                          const OutputFiles& outputs) {
  const int area = o.obs_area == "A" ? 0 : 1;
  const SimulatedPass pass = SimulatePass(c, area, o.obs_variant - 1);
  TargetObservations obs;
  obs.rays = pass.rays[o.obs_target - 1];
  obs.model = pass.model;
  obs.truth_m = pass.geometry.targets_m[o.obs_target - 1];
  for (const auto& e : pass.geometry.exposures) obs.time_s.push_back(e.time_s);
  obs.name = "table " + std::to_string(o.table) + ", area " + o.obs_area + ", target " + std::to_string(o.obs_target) +
             ", variant " + std::to_string(o.obs_variant);
  outputs.WriteText(o.write_obs, TargetObservationsToJson(obs), "observation file");
}

int RunSimulateTargets(const SimulateTargetsOptions& o) {
  const TargetSimulationConfig c = ConfigFromOptions(o);
  OutputFiles outputs({{"--report", o.report}, {"--write-obs", o.write_obs}}, {});
  const auto start = std::chrono::steady_clock::now();
  int last_decile = -1;
  const TargetSimulationResult result = SimulateTargetTables(c, [&](int done, int total) {
    const int decile = 10 * done / total;
    if (total >= 1000 && decile != last_decile) {
      std::cerr << "targets simulate: " << done << " / " << total << " variants\n";
      last_decile = decile;
    }
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::ostream& os = std::cout;
  PrintSetUp(os, o.table, c, result, seconds);
  for (int area = 0; area < 2; ++area) PrintArea(os, o.table, result.areas[area], PaperSigmaTable(o.table, area));
  os << "\nMedian ratio limbus/paper over the 32 targets (total error, law of sines): " << std::setprecision(2)
     << MedianSinesToPaperRatio(result, o.table) << "\n";
  if (!o.report.empty()) outputs.WriteText(o.report, TargetSimulationReportJson(result, o.table, seconds), "report");
  if (!o.write_obs.empty()) WriteObservationFile(o, c, outputs);
  outputs.Commit();
  if (!o.report.empty()) os << "\nwrote " << o.report << "\n";
  if (!o.write_obs.empty()) os << "wrote " << o.write_obs << "\n";
  return 0;
}

void PrintEstimate(std::ostream& os, const std::string& name, const Eigen::Vector3d& p,
                   const std::optional<Eigen::Vector3d>& truth) {
  const Geodetic g = BodyEllipsoid::Wgs84().GeodeticFromEcef(p);
  os << std::left << std::setw(13) << name << std::right << std::fixed << std::setprecision(2) << " x " << std::setw(13)
     << p.x() << "  y " << std::setw(13) << p.y() << "  z " << std::setw(13) << p.z() << " m   lat "
     << std::setprecision(6) << DegFromRad(g.lat_rad) << "  lon " << DegFromRad(g.lon_rad) << "  h "
     << std::setprecision(1) << g.height_m << " m";
  if (truth) os << "   error " << std::setprecision(2) << (p - *truth).norm() << " m";
  os << "\n";
}

}  // namespace

namespace {

// Every camera must be in front of the estimate along its ray, and the
// estimate's geodetic height that of a ground target: more than 1 km plus 5
// sigma below the ellipsoid (the lowest land is 430 m below sea level, the
// geoid within 110 m of the ellipsoid) or 10 km plus 5 sigma above it (the
// highest summit is 8.8 km) is not one.
void CheckEstimate(const std::string& method, const Eigen::Vector3d& p, const std::vector<TargetRay>& rays,
                   double sigma_up_m) {
  const std::vector<int> away = RaysPointingAway(rays, p);
  if (!away.empty()) {
    std::ostringstream msg;
    msg << method << ": the estimate lies behind the camera of " << away.size() << " of " << rays.size()
        << " rays (first: exposures[" << away.front()
        << "]); each direction must point from the target to its camera -- are they reversed?";
    throw TargetGeolocationError(msg.str());
  }
  const double h = BodyEllipsoid::Wgs84().GeodeticFromEcef(p).height_m;
  if (h < -(1000.0 + 5.0 * sigma_up_m)) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(0) << method << ": the estimate is " << -h
        << " m below the WGS84 ellipsoid, not a ground target; check the rays' frame (ECEF) and units (metres)";
    throw TargetGeolocationError(msg.str());
  }
  if (h > 10000.0 + 5.0 * sigma_up_m) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(0) << method << ": the estimate is " << h
        << " m above the WGS84 ellipsoid, not a ground target; do the directions point from the target to the camera?";
    throw TargetGeolocationError(msg.str());
  }
}

}  // namespace

TargetReport SolveTargetObservations(const std::string& obs_path, const std::string& method, std::ostream& os) {
  const TargetObservations obs = LoadTargetObservations(obs_path);
  os << obs_path << ": " << obs.rays.size() << " rays" << (obs.name.empty() ? "" : " (" + obs.name + ")") << "\n";
  TargetReport report;
  report.observations = obs_path;
  report.rays = obs.rays;
  report.time_s = obs.time_s;
  report.truth_m = obs.truth_m;
  const bool all = method == "all";
  // With --method all, a method that cannot run on these rays is said and the others still run.
  auto attempt = [&](const std::string& name, const std::function<void()>& run) {
    if (!all && method != name) return;
    try {
      run();
    } catch (const TargetGeolocationError& e) {
      if (!all) throw;
      report.not_estimated[name] = e.what();
      os << std::left << std::setw(13) << name << std::right << " not estimated: " << e.what() << "\n";
    }
  };
  attempt("collinearity", [&] {
    const CollinearityResult r = EstimateByCollinearity(obs.rays);
    CheckEstimate("collinearity", r.position_m, obs.rays, 0.0);
    report.collinearity = r;
    PrintEstimate(os, "collinearity", r.position_m, obs.truth_m);
  });
  attempt("sines", [&] {
    const SinesResult r = EstimateByLawOfSines(obs.rays);
    CheckEstimate("sines", r.position_m, obs.rays, 0.0);
    report.sines = r;
    PrintEstimate(os, "sines", r.position_m, obs.truth_m);
    os << "              " << r.pairs_used << " pairs (paper's rule), " << r.pairs_degenerate
       << " degenerate skipped\n";
  });
  attempt("optimal", [&] {
    const OptimalResult r = EstimateOptimal(obs.rays, obs.model);
    CheckEstimate("optimal", r.position_m, obs.rays, std::sqrt(r.covariance_m2.maxCoeff()));
    report.optimal = r;
    PrintEstimate(os, "optimal", r.position_m, obs.truth_m);
    const Eigen::Vector3d sigma = r.covariance_m2.diagonal().cwiseSqrt();
    os << std::setprecision(2) << "              sigma x " << sigma.x() << "  y " << sigma.y() << "  z " << sigma.z()
       << " m (covariance in the report), chi2 " << r.chi2 << "\n";
    if (!r.rejected_rays.empty()) {
      os << "              rejected rays (whitened residual):";
      for (int i : r.rejected_rays) os << " " << i << " (" << std::setprecision(1) << r.whitened_residuals[i] << ")";
      os << "\n";
    }
  });
  if (!report.collinearity && !report.sines && !report.optimal)
    throw TargetGeolocationError(obs_path + ": no method could estimate the target (see the reasons above)");
  return report;
}

namespace {

int RunSolve(const SolveOptions& o) {
  if (!o.layout.empty() && o.screenshot.empty()) throw InputError("--layout " + o.layout + ": needs --screenshot");
  OutputFiles outputs({{"--report", o.report}, {"--screenshot", o.screenshot}, {"--layout", o.layout}},
                      {{"observation file", o.obs}});
  std::ostream& os = std::cout;
  const TargetReport report = SolveTargetObservations(o.obs, o.method, os);
  if (!o.report.empty()) outputs.WriteText(o.report, TargetReportToJson(report), "report");
  if (!o.screenshot.empty()) {
    ViewOptions v;
    v.screenshot = o.screenshot;
    v.write_to = outputs.Staging(o.screenshot);
    if (!o.layout.empty()) v.layout_to = outputs.Staging(o.layout);
    ParseSize(o.size, &v);
    const int status = ShowTargetScene(TargetSceneInputFromReport(report), v);
    if (status != 0) return status;
  }
  outputs.Commit();
  if (!o.report.empty()) os << "wrote " << o.report << "\n";
  return 0;
}

}  // namespace

Command RegisterTargets(CLI::App& app) {
  CLI::App* targets = app.add_subcommand("targets", "Geolocation of ground targets from low-orbit image sequences");
  targets->require_subcommand(1);

  auto s = std::make_shared<SimulateTargetsOptions>();
  CLI::App* sim = targets->add_subcommand("simulate", "The paper's Monte Carlo (Tables 1 and 2) beside its figures");
  sim->add_option("--table", s->table, "Paper table: 1 (star tracker 5, 5, 12 arcsec) or 2 (1, 1, 20)")
      ->check(CLI::IsMember({1, 2}));
  sim->add_option("--variants", s->variants, "Monte Carlo variants (default 100)")->check(CLI::Range(1, 1000000));
  sim->add_option("--seed", s->seed, "Random seed, a whole number >= 0")->check(WholeNumber());
  sim->add_option("--report", s->report, "Output report JSON (areas.A|B.collinearity|sines|optimal.sigma_x|y|z)");
  const std::map<std::string, CalibrationMode> calibrations = {{"given", CalibrationMode::kGiven},
                                                               {"simulated", CalibrationMode::kSimulated}};
  sim->add_option("--calibration", s->calibration,
                  "Calibration residual: given (2.7, 3.1, 54.6 arcsec) or simulated (a star calibration pass)")
      ->transform(CLI::CheckedTransformer(calibrations, CLI::ignore_case));
  const std::map<std::string, ErrorDraw> draws = {{"per-exposure", ErrorDraw::kPerExposure},
                                                  {"per-variant", ErrorDraw::kPerVariant}};
  sim->add_option("--tracker-draw", s->tracker_draw, "Star-tracker errors drawn per exposure (default) or per variant")
      ->transform(CLI::CheckedTransformer(draws, CLI::ignore_case));
  const std::map<std::string, ExposureSchedule> schedules = {{"keep-pitch", ExposureSchedule::kKeepPitch},
                                                             {"keep-interval", ExposureSchedule::kKeepInterval}};
  sim->add_option("--schedule", s->schedule, "keep-pitch (+-25 deg, default) or keep-interval (7 s)")
      ->transform(CLI::CheckedTransformer(schedules, CLI::ignore_case));
  sim->add_option("--focal-length-m", s->focal_length_m, "Camera focal length, m (default 0.75)")
      ->check(FiniteRange(1e-3, 100.0));
  sim->add_option("--focal-length-error", s->focal_length_error,
                  "Extra error term: relative focal-length error sigma per variant (default 0)")
      ->check(FiniteRange(0.0, 0.1));
  sim->add_option("--write-obs", s->write_obs,
                  "Also write one target's observations (for `targets solve` and the viewer)");
  sim->add_option("--obs-area", s->obs_area, "Area of --write-obs: A or B (default A)")
      ->check(CLI::IsMember({"A", "B"}));
  sim->add_option("--obs-target", s->obs_target, "Target of --write-obs, 1..16 (default 7)")->check(CLI::Range(1, 16));
  sim->add_option("--obs-variant", s->obs_variant, "Variant of --write-obs, 1-based (default 1)")
      ->check(CLI::Range(1, 1000000));

  auto v = std::make_shared<SolveOptions>();
  CLI::App* solve = targets->add_subcommand("solve", "Estimate a target's position from its observations");
  solve->add_option("observations", v->obs, "Observation JSON (docs/targets.md)")->required();
  solve->add_option("--method", v->method, "collinearity, sines, optimal or all (default)")
      ->check(CLI::IsMember({"collinearity", "sines", "optimal", "all"}));
  solve->add_option("--report", v->report, "Output JSON: estimates, covariance, rays (limbus view shows it)");
  CLI::Option* shot =
      solve->add_option("--screenshot", v->screenshot, "Also render the target scene offscreen to this PNG");
  solve->add_option("--size", v->size, "Screenshot size WxH (default 1024x512)")->needs(shot);
  AddLayoutOption(solve, &v->layout);

  return {targets, [s, v, sim, solve] {
            if (sim->parsed()) return RunSimulateTargets(*s);
            if (solve->parsed()) return RunSolve(*v);
            return 2;
          }};
}

}  // namespace limbus::app
