// limbus/landmarks/landmark_solution.h -- pitch, roll and yaw from the
// accepted chips (shoreline_chips.h), and one estimate from the limb and the
// landmarks together (issue 41).
//
// Each accepted chip k says s_k = J_k dtheta + e_k, s_k its shift (px),
// dtheta = (pitch, roll, yaw) the attitude correction in radians ("true minus
// nominal", conventions.h), J_k the derivative of the chip's predicted pixel
// by the attitude (numerical, through the image's navigation), e_k of
// information W_k (the chip's). The solution is the weighted least squares
// with the same Gaussian priors as the limb estimate, made robust by Huber
// weights and the rejection of chips whose e_k^T W_k e_k exceeds the chi-square
// (2 dof) 0.999 quantile (13.8): flagged "outlier". The sigmas are the
// fit's covariance: in the GSHHG Monte Carlo (tests/landmarks) its error /
// sigma has an RMS of 0.98-1.15 by geometry (0.61-0.79, cautious, where
// east-west coasts leave the pitch weak), where dividing the information
// by the Birge ratio (chi-square per degree of freedom, 1.5-2.3 there) made
// it 0.56-0.91, too cautious. The ratio is reported, and above 3 a warning
// says the sigmas may be low.
//
// A correction is `estimated` when the chips halve its prior sigma, `prior`
// otherwise (with the reason: too few chips, all along one coast direction,
// too short a lever arm for the yaw).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "limbus/disk/correction_estimate.h"
#include "limbus/geometry/image_metadata.h"
#include "limbus/landmarks/shoreline_chips.h"

namespace limbus {

struct LandmarkPriors {
  double pointing_sigma_rad = RadFromArcsec(200.0);  // pitch and roll, 1-sigma
  double yaw_sigma_rad = RadFromArcsec(600.0);
  int min_chips = 6;  // accepted chips needed for any estimate, [1, 10^6]
};

struct LandmarkSolution {
  bool measured = false;  // false: `why` says why (then every status is prior)
  std::string why;
  int chips_total = 0, chips_accepted = 0, chips_outliers = 0;
  // pitch, roll, yaw in arcsec (kCorrectionNames' first three), 1-sigma, status, prior.
  std::array<double, 3> value_arcsec{}, sigma_arcsec{}, prior_sigma_arcsec{};
  std::array<ParameterStatus, 3> status{ParameterStatus::kPrior, ParameterStatus::kPrior, ParameterStatus::kPrior};
  std::array<std::string, 3> not_determined_why;  // for a status prior
  double chi2_per_dof = 0.0;                      // of the accepted chips about the solution, Huber-weighted as fitted
  double birge_ratio = 1.0;                       // max(1, chi2_per_dof), reported (not applied)
  std::string warning;                            // the chips scatter more than their sigmas say: empty when not
  double rms_across_px = 0.0;  // of the accepted chips' shifts across their coast, about the solution
  // The data alone (no prior): information and information-weighted mean, rad^-2 and rad^-1.
  Eigen::Matrix3d data_information = Eigen::Matrix3d::Zero();
  Eigen::Vector3d data_vector = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_rad2 = Eigen::Matrix3d::Zero();  // posterior, with the prior
};

// Flags the outliers among `chips` (kAccepted -> kOutlier) and solves.
LandmarkSolution SolveLandmarkAttitude(std::vector<LandmarkChip>* chips, const ImageMetadata& metadata,
                                       const LandmarkPriors& priors = {});

// Which measurement determined a correction of the fused estimate.
enum class DeterminedBy { kLimb, kLandmarks, kBoth, kPrior, kFixed };
std::string ToString(DeterminedBy by);  // "limb", "landmarks", "both", "prior", "fixed"

struct FusedEstimate {
  CorrectionEstimate estimate;                  // the limb's, with pitch, roll and yaw fused
  std::array<DeterminedBy, 6> determined_by{};  // per correction (kCorrectionNames)
  // Limb-only versus landmarks-only on the corrections both determine:
  // chi-square, its degrees of freedom and the probability of a larger one.
  int consistency_dof = 0;
  double consistency_chi2 = 0.0, consistency_p = 1.0;
  bool consistent = true;  // p >= 0.01 (or nothing to compare)
};

// The limb's posterior (diagonal: its sigmas) for pitch, roll and yaw where
// the limb estimated them, else the landmarks' prior, multiplied by the
// chips' likelihood. The altitude, scale and limb height stay the limb's.
FusedEstimate FuseLimbAndLandmarks(const CorrectionEstimate& limb, const LandmarkSolution& landmarks,
                                   const LandmarkPriors& priors);

// What measures the corrections (`--measure`).
enum class Measure { kLimb, kLandmarks, kBoth };
std::string ToString(Measure measure);  // "limb", "landmarks", "both"
std::vector<std::pair<std::string, Measure>> MeasureNames();

// The landmark measurement of one image as a report carries it.
struct LandmarkReport {
  Measure measure = Measure::kBoth;
  std::string shorelines;  // where they came from (ShorelineSourceDescription)
  int shorelines_read = 0;
  std::vector<LandmarkChip> chips;
  LandmarkSolution solution;
  CorrectionEstimate limb;  // the limb's own estimate (its pitch, roll and yaw not used with kLandmarks)
  FusedEstimate fused;      // what the report's corrections are
  double time_ms = 0.0;     // shorelines, chips and solution
};

}  // namespace limbus
