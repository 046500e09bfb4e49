// limbus/disk/correction_estimate.h -- the corrections as a maximum a
// posteriori estimate with priors, a 1-sigma each and a status (issue 16).
//
// The ellipse fit alone (disk/ellipse_fit.h) lets a short arc put any bias
// into the centre and the size together and cannot say how sure it is. Here
// the kept edge points are fitted directly in the corrections
//   theta = (pitch, roll, yaw, size, epsilon),  size = altitude or limb height,
// through the forward model E(theta) (the predicted limb ellipse on the
// auxiliary plane), with a Gaussian prior on each parameter:
//   cost = sum_i (d_i(E(theta)) / sigma_pt)^2 + sum_k ((theta_k - mu_k) / sigma_k)^2,
// d_i the Sampson distance of point i. The forward model inverts
// ComputeCorrections (disk/corrections.h): the centre from pitch and roll
// through the oblique limb cone, the tilt from yaw, the semi-axes from the
// limb seen from distance D + altitude (of the body raised by the limb
// height), and the lines squeezed by 1 / epsilon (SPEC 1.8: epsilon multiplies
// the scan function's r_y).
//
// sigma_pt is the RMS residual of the kept points about the estimate,
// inflated by N / N_eff, where N_eff counts the independent points left when
// neighbouring residuals along the limb are correlated (a systematic misfit:
// atmosphere, texture, a mask): N_eff = N / (1 + 2 sum_k rho_k), rho_k the
// residuals' autocorrelation at lag k along position angle, summed while
// positive. The covariance is (J^T J)^-1 at the estimate plus the response to
// an unknown radial bias of the edge (CorrectionPriors::edge_radial_sigma_m).
//
// Status: `fixed` when the parameter is not estimated (the altitude when the
// limb height is estimated, or the reverse); `prior` when the data did not
// halve its prior sigma (the arc does not determine it: the value is, to
// within the prior, the prior's); `estimated` otherwise.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "limbus/geometry/conic.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/reference_ellipse.h"

namespace limbus {

enum class SizeParameter {
  kAltitude,    // the satellite's distance error (the limb height fixed at its option value)
  kLimbHeight,  // the apparent height of the limb above the body (the distance known)
  kNuisance,    // a masked edge: the size is free and says nothing about either
};
std::string ToString(SizeParameter size);                            // "altitude", "limb-height", "nuisance"
std::vector<std::pair<std::string, SizeParameter>> EstimateNames();  // the two a user chooses from

enum class ParameterStatus { kEstimated, kPrior, kFixed };
std::string ToString(ParameterStatus status);  // "estimated", "prior", "fixed"

// The corrections' names in the report, in the order of CorrectionEstimate's arrays.
inline constexpr const char* kCorrectionNames[6] = {"pitch_arcsec", "roll_arcsec",   "yaw_arcsec",
                                                    "altitude_m",   "scale_epsilon", "limb_height_m"};

// A point's part in an error it shares with the other points of its group:
// all of them move by one draw of 1-sigma sigma_m, m; group < 0: none.
struct SharedEdgeError {
  int group = -1;
  double sigma_m = 0.0;
};

struct CorrectionPriors {
  // 1-sigma of the priors; the means are 0 (epsilon 1) except the limb height's.
  double pointing_sigma_rad = 0.0;  // pitch and roll
  double yaw_sigma_rad = 0.0;
  double altitude_sigma_m = 0.0;
  double limb_height_mean_m = 0.0, limb_height_sigma_m = 0.0;
  double epsilon_sigma = 0.0;
  double fixed_limb_height_m = 0.0;  // with SizeParameter::kAltitude
  // 1-sigma of a radial bias common to all edge points (the edge locator's, on
  // this kind of limb), m; added to the covariance through the estimate's
  // linear response. It goes mostly into the size, and on a short arc into the
  // centre too.
  double edge_radial_sigma_m = 0.0;
  // The limb's texture (land, ocean, cloud): edge errors of 1-sigma
  // edge_texture_sigma_m, m, shared by runs of edge_texture_run_points
  // consecutive points along the limb and independent between runs; added
  // like the radial bias. A fit cannot see the part of such errors that looks
  // like a centre shift, so the residuals alone underestimate it.
  double edge_texture_sigma_m = 0.0;
  double edge_texture_run_points = 1.0;
  // Edge errors shared by the points of each sector whose limb profile
  // refined them (its sampling error, EdgePointRecord::profile_sigma_px):
  // one entry per point, in the points' order; empty: none. Added like the
  // texture term.
  std::vector<SharedEdgeError> edge_profile_errors;
  SizeParameter size = SizeParameter::kAltitude;
};

struct CorrectionEstimate {
  bool ok = false;
  std::string message;
  SizeParameter size = SizeParameter::kAltitude;  // what the size was taken to measure
  // pitch_arcsec, roll_arcsec, yaw_arcsec, altitude_m, scale_epsilon, limb_height_m (kCorrectionNames)
  std::array<double, 6> value{}, sigma{}, prior_mean{}, prior_sigma{};
  std::array<ParameterStatus, 6> status{};
  Ellipse ellipse_aux_m;        // E(theta) at the estimate
  double point_sigma_m = 0.0;   // RMS residual about the estimate
  double effective_points = 0;  // N_eff
  long long points = 0;         // N
  // The texture term used (CorrectionPriors::edge_texture_*): 0 when none.
  double edge_texture_sigma_m = 0.0, edge_texture_run_points = 0.0;
  // The profile term used (CorrectionPriors::edge_profile_errors): its groups
  // and their RMS 1-sigma, m; 0 when none.
  int edge_profile_groups = 0;
  double edge_profile_sigma_m = 0.0;
  double edge_radial_sigma_m = 0.0;  // the radial bias budget used (CorrectionPriors), m
  double rms_residual_m = 0.0;       // about the estimate (sigma_pt before the N / N_eff inflation)
  // A masked edge (SizeParameter::kNuisance) measures the mask, not the Earth:
  // a provider's mask is drawn on the image grid, so the corrections are the
  // priors (status prior) and where the mask's centre lies from the navigated
  // disk centre is kept here, as pitch and roll with their 1-sigma, arcsec.
  bool mask_centre_measured = false;
  Eigen::Vector2d mask_centre_arcsec = Eigen::Vector2d::Zero(), mask_centre_sigma_arcsec = Eigen::Vector2d::Zero();
};

// The limb ellipse on the nominal auxiliary plane predicted for theta =
// (pitch_rad, roll_rad, yaw_rad, size, epsilon); `size` is the altitude (m)
// or the limb height (m) as priors.size says (nuisance: a distance change, m).
Ellipse PredictedLimbEllipse(const Eigen::Matrix<double, 5, 1>& theta, const CorrectionPriors& priors,
                             const BodyEllipsoid& body, const Eigen::Vector3d& satellite_in_ecef_m);

// The MAP estimate from the kept points (auxiliary plane, metres) ordered by
// nothing in particular; `start` is where the search begins (the ellipse
// fit's corrections, or zeros). `hold_shape`: the yaw and epsilon stay at
// their prior means with the priors' sigmas (status prior), and the others'
// sigmas include what a held value off the truth by its prior's sigma does to
// them (a consider covariance). For edges with a systematic error the
// residuals cannot show, on arcs too short to tell the ellipse's tilt and axis
// ratio (the pipeline: visible crescents): on the simulator's 80 %-unlit
// visible crescent (epsilon drawn with sigma 1e-4) a free epsilon took the
// edge's error for an aspect change, pitch 2.2" RMS with error/sigma 1.46;
// held, 4.8" and 1.03.
CorrectionEstimate EstimateCorrections(const std::vector<Eigen::Vector2d>& kept_aux_m, const CorrectionPriors& priors,
                                       const BodyEllipsoid& body, const Eigen::Vector3d& satellite_in_ecef_m,
                                       const Eigen::Matrix<double, 5, 1>& start, bool hold_shape = false);

}  // namespace limbus
