// limbus/target_geolocation.h -- position of a ground target from a sequence
// of exposures (SPEC part 2; Tkachenko 2018, paper 001).
//
// Each exposure i gives the camera centre R_i and the unit direction e_i FROM
// the target M TO the camera, both in one Earth-fixed frame J (conventions.h:
// ECEF; the estimators only need some Earth-fixed Cartesian frame and use no
// ellipsoid). Three estimators:
//   - collinearity, paper (2): e_i x r = e_i x R_i stacked over the exposures
//     and solved by least squares;
//   - law of sines, paper (5): each pair of exposures gives two estimates
//     r = R_i - p_i e_i, r = R_k - p_k e_k; the result is their mean;
//   - optimal: maximum likelihood under each ray's error model (Ceres): the
//     angular residual of every ray whitened by its covariance (direction
//     error plus the camera-position error seen from the target), a shared
//     rotation of all rays in the camera frame (the calibration residual)
//     estimated with its prior, a robust pass that names the rays it
//     rejects, and the covariance of the estimate.
// Bad input (fewer than two rays, non-unit or non-finite vectors, parallel
// rays) throws TargetGeolocationError with the ray and the field named.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/common/errors.h"

namespace limbus {

class TargetGeolocationError : public InputError {
 public:
  using InputError::InputError;
};

// One exposure's ray to the target, in the Earth-fixed frame J.
struct TargetRay {
  Eigen::Vector3d camera_position_m = Eigen::Vector3d::Zero();  // R_i (GPS)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();         // e_i, unit, target -> camera
  // Error model, used by the optimal estimator only.
  // Covariance of the direction error in J, rad^2 (only its part normal to
  // e_i matters); per exposure, independent between exposures.
  Eigen::Matrix3d direction_cov_rad2 = Eigen::Matrix3d::Identity() * 1e-10;
  // Covariance of the camera position error, m^2, per exposure.
  Eigen::Matrix3d position_cov_m2 = Eigen::Matrix3d::Identity();
  // The camera frame K of this exposure as the processing knew it: columns
  // are K's axes in J. Needed only when a shared camera-frame rotation is
  // estimated (TargetErrorModel::shared_rotation_cov_rad2).
  std::optional<Eigen::Matrix3d> j_from_camera;
};

// Errors common to all rays of a sequence.
struct TargetErrorModel {
  // Prior covariance of a rotation shared by every ray, about the camera axes
  // (x, y cross, z boresight), rad^2: the camera/star-tracker calibration
  // residual (and any star-tracker error constant over the pass). Zero: no
  // shared rotation is estimated.
  Eigen::Matrix3d shared_rotation_cov_rad2 = Eigen::Matrix3d::Zero();
};

struct CollinearityResult {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  int rays_used = 0;
  double min_eigenvalue = 0.0;  // of sum (I - e e^T); small means nearly parallel rays
};

enum class SinesPairRule {
  kPaper,     // each i = 4..N with each k = 1..i-3 (1-based): index gap >= 3
  kMinAngle,  // every pair whose angle beta is at least min_angle_rad
};

struct SinesOptions {
  SinesPairRule rule = SinesPairRule::kPaper;
  double min_angle_rad = 0.1745329251994;     // 10 deg, for kMinAngle
  double degenerate_angle_rad = 1.745329e-3;  // 0.1 deg: pairs below are skipped and counted
  // Both pair rules are quadratic in the rays; more candidate pairs than this is an error (10^7: about a second).
  double max_pairs = 1e7;
  // TargetGeolocationError unless degenerate_angle_rad is in (0, pi) and min_angle_rad in [0, pi).
  void Check() const;
};

struct SinesResult {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  int pairs_used = 0;
  int pairs_degenerate = 0;  // pairs the rule chose but beta was below degenerate_angle_rad
  int estimates = 0;         // two per used pair
};

struct OptimalOptions {
  // Least squares first. If a ray's whitened residual norm exceeds this, a
  // pass with a Cauchy loss follows; the rays still above it are rejected and
  // a final least-squares pass runs without them. 4.3 is the 99.99 % point of
  // the chi distribution with 2 degrees of freedom.
  double reject_whitened_residual = 4.3;
  bool robust = true;
  int max_iterations = 50;
  // TargetGeolocationError unless reject_whitened_residual > 0 and max_iterations in [1, 10000].
  void Check() const;
};

struct OptimalResult {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();        // of position_m, J frame
  Eigen::Vector3d shared_rotation_rad = Eigen::Vector3d::Zero();  // estimated, camera axes
  std::vector<int> rejected_rays;                                 // 0-based ray indices left out of the final pass
  std::vector<double> whitened_residuals;                         // per ray, final estimate, norm of the 2-vector
  double chi2 = 0.0;                                              // sum over the kept rays (and the prior)
  int iterations = 0;
};

// Throw TargetGeolocationError unless there are >= 2 rays with finite
// positions, unit directions (|1 - |e|| <= 1e-6) and positive semi-definite
// covariances, not all parallel (largest angle between two rays >= 1e-6 rad).
void ValidateTargetRays(const std::vector<TargetRay>& rays, const std::string& source = "rays");

CollinearityResult EstimateByCollinearity(const std::vector<TargetRay>& rays);
SinesResult EstimateByLawOfSines(const std::vector<TargetRay>& rays, const SinesOptions& options = {});
// Throws TargetGeolocationError when robust rejection leaves fewer than two rays.
OptimalResult EstimateOptimal(const std::vector<TargetRay>& rays, const TargetErrorModel& model = {},
                              const OptimalOptions& options = {});

// The Cramer-Rao bound of the target position for rays with this error model
// at the true position (linearised Gaussian model, shared rotation with its
// prior marginalised): the floor any unbiased estimator's covariance meets.
Eigen::Matrix3d TargetCramerRaoBound(const std::vector<TargetRay>& rays, const Eigen::Vector3d& true_position_m,
                                     const TargetErrorModel& model = {});

// The rays whose camera is not in front of `target_m` along the ray: a ray
// points from the target to its camera, so (R_i - r) . e_i must be > 0. A
// reversed direction or a target behind the cameras shows here.
std::vector<int> RaysPointingAway(const std::vector<TargetRay>& rays, const Eigen::Vector3d& target_m);

// The pair list of a rule, 0-based (i, k), before the degenerate test;
// TargetGeolocationError above options.max_pairs candidates.
std::vector<std::pair<int, int>> SinesPairs(const std::vector<TargetRay>& rays, const SinesOptions& options);

}  // namespace limbus
