// limbus/target_simulation.h -- the Monte Carlo of Tkachenko 2018 (paper 001,
// SPEC part 2): a low-orbit camera images 4x4 grids of ground targets in
// areas A and B while pitching over them; every estimator of
// target_geolocation.h runs on every target of every variant, and the spread
// of the errors in the Earth-fixed frame J is tabulated in the paper's layout.
//
// Geometry (the paper's unstated choices, each a parameter here):
//   - circular sun-synchronous orbit (inclination from the J2 nodal rate) at
//     altitude_m above the WGS84 equatorial radius, descending over the area;
//   - J is ECEF (conventions.h): z along the rotation axis, x, y equatorial;
//   - each area is a square centred on the ground track (the satellite's
//     geocentric nadir passes over its centre at t = 0); its 4x4 grid is
//     aligned with the track: columns advance along the flight (column 1 is
//     overflown first), rows to the right of it; cells side/3;
//   - targets are numbered down each column (Fortran order): target t
//     (1-based) is row (t-1) % 4, column (t-1) / 4, so target 7 is column 2,
//     row 3; the optical axis is aimed exactly at target 7 at every exposure,
//     the camera's x axis along the flight;
//   - exposures: with exact aiming from 670 km, 12 exposures 7 s apart span
//     only +-21.2 deg of pitch, and +-25 deg needs 8.45 s between them. The
//     default keeps the pitch range (it fixes the angle between the first and
//     last rays, which sets the accuracy; the paper stresses that angle) and
//     spaces the 12 exposures evenly in time; `keep = kInterval` keeps 7 s.
// Error sources (sigma; how drawn):
//   - star tracker: rotations about its two cross axes and its boresight
//     (Table 1: 5, 5, 12 arcsec; Table 2: 1, 1, 20), per exposure by default;
//   - camera/star-tracker calibration residual theta: one per variant, either
//     given (by default: 2.7, 3.1, 54.6 arcsec, the paper's one stated
//     residual, for both tables) or the result of simulating the in-flight
//     calibration (`kSimulated`: a pass of `calibration_frames` exposures of
//     stars with the same star tracker, so that the residual follows from the
//     tracker's accuracy; its defaults give the paper's residual with Table
//     1's tracker). docs/accuracy.md: why the given residual is the default;
//   - GPS: 3 m per axis, per exposure;
//   - aiming: exact on average, with a per-exposure control error
//     (pointing_sigma_arcsec) that only moves the targets on the detector;
//   - pixel quantisation: the image point rounds to the centre of its 9 um
//     pixel (focal length a parameter, 0.75 m by default: 8 m on the ground
//     at nadir from 670 km);
//   - optional, not in the paper's budget: a relative focal-length error per
//     variant (a field-dependent error), to show what would make the errors
//     grow away from target 7.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/targets/target_geolocation.h"

namespace limbus {

enum class ErrorDraw { kPerExposure, kPerVariant };
enum class CalibrationMode { kSimulated, kGiven };
enum class ExposureSchedule { kKeepPitch, kKeepInterval };

struct TargetSimulationConfig {
  // Orbit and pass.
  double altitude_m = 670e3;
  double area_lat_deg = 50.0;  // area centre, geodetic (the paper does not say; Kyiv's latitude)
  double area_lon_deg = 30.5;
  int exposures = 12;
  double interval_s = 7.0;        // kKeepInterval
  double pitch_first_deg = 25.0;  // kKeepPitch: pitch at the first and last exposure
  double pitch_last_deg = -25.0;
  ExposureSchedule schedule = ExposureSchedule::kKeepPitch;
  std::array<double, 2> area_side_m = {10e3, 20e3};  // A, B
  // Camera.
  double focal_length_m = 0.75;
  double pixel_pitch_m = 9e-6;
  bool quantise_pixels = true;
  // Errors.
  Eigen::Vector3d tracker_sigma_arcsec{5.0, 5.0, 12.0};
  ErrorDraw tracker_draw = ErrorDraw::kPerExposure;
  CalibrationMode calibration = CalibrationMode::kGiven;
  Eigen::Vector3d calibration_sigma_arcsec{2.7, 3.1, 54.6};  // kGiven
  int calibration_frames = 3;                                // kSimulated: exposures in the calibration pass
  int calibration_stars_per_frame = 4;        // evenly on a ring, random angle and sub-pixel offset per frame
  double calibration_star_field_deg = 0.218;  // ring radius (field angle)
  double gps_sigma_m = 3.0;
  // Attitude-control error of the aiming, per exposure: the true attitude
  // differs from exact aiming by this (known through the star tracker), so
  // target 7 lands at a random sub-pixel place instead of exactly on the
  // centre of the boresight pixel, where it would have no quantisation error.
  double pointing_sigma_arcsec = 30.0;
  double focal_length_rel_sigma = 0.0;  // extra term, per variant; 0 = the paper's budget
  // Monte Carlo.
  int variants = 100;
  std::uint64_t seed = 20180369;
  SinesOptions sines;
  OptimalOptions optimal;

  // The paper's set-up for Table 1 or 2 (the star tracker differs).
  static TargetSimulationConfig PaperTable(int table);
  // Throws std::invalid_argument naming the bad field.
  void Check() const;
};

// sigma_x, sigma_y, sigma_z in J, metres, each 4x4 in the paper's layout:
// (r, c) is target 4c + r + 1, 0-based r and c.
struct TargetSigmaTable {
  std::array<Eigen::Matrix4d, 3> sigma_m{Eigen::Matrix4d::Zero(), Eigen::Matrix4d::Zero(), Eigen::Matrix4d::Zero()};
  // sqrt(sx^2 + sy^2 + sz^2) per target.
  Eigen::Matrix4d Total() const;
};

// The paper's Tables 1 and 2 (what we compare with), area 0 = A, 1 = B.
TargetSigmaTable PaperSigmaTable(int table, int area);

struct ExposureGeometry {
  double time_s = 0.0;  // from the area centre's overflight
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  Eigen::Vector3d camera_position_m = Eigen::Vector3d::Zero();  // true, J
  Eigen::Matrix3d j_from_camera = Eigen::Matrix3d::Identity();  // true attitude, columns K axes in J
};

struct AreaGeometry {
  std::string name;  // "A", "B"
  double side_m = 0.0;
  std::array<Eigen::Vector3d, 16> targets_m;  // true, J, Fortran order
  std::vector<ExposureGeometry> exposures;
  double first_last_angle_deg = 0.0;  // between the first and last rays to target 7
};

struct AreaResult {
  AreaGeometry geometry;
  TargetSigmaTable collinearity, sines, optimal;
  TargetSigmaTable optimal_predicted;  // RMS over variants of the estimator's own sigma
  TargetSigmaTable cramer_rao;         // floor for the modelled errors (no focal-length error)
  int sines_pairs_per_target = 0;
  long sines_degenerate_pairs = 0;
  long optimal_rejected_rays = 0;
};

struct TargetSimulationResult {
  TargetSimulationConfig config;
  std::array<AreaResult, 2> areas;
  Eigen::Vector3d calibration_rms_arcsec = Eigen::Vector3d::Zero();        // measured over variants
  Eigen::Vector3d calibration_predicted_arcsec = Eigen::Vector3d::Zero();  // sigma of the model
  double inclination_deg = 0.0;
  double interval_s = 0.0;
};

// One variant's rays for every target of one area: rays[target][exposure],
// with the error model the optimal estimator uses.
struct SimulatedPass {
  AreaGeometry geometry;
  std::array<std::vector<TargetRay>, 16> rays;
  TargetErrorModel model;
};

AreaGeometry BuildAreaGeometry(const TargetSimulationConfig& config, int area);
// The rays of variant `variant` (0-based) for `area`, the same as inside
// SimulateTargetTables for that variant.
SimulatedPass SimulatePass(const TargetSimulationConfig& config, int area, int variant);
// progress(done_variants, total) may be empty.
TargetSimulationResult SimulateTargetTables(const TargetSimulationConfig& config,
                                            const std::function<void(int, int)>& progress = {});

}  // namespace limbus
