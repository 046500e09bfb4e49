#include "limbus/landmarks/landmark_solution.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Dense>

namespace limbus {

namespace {

constexpr double kOutlierChi2 = 13.8155;  // chi-square, 2 dof, 0.999 quantile
constexpr double kHuber = 2.5;            // Mahalanobis distance where the Huber weight starts to fall
// Chi-square per degree of freedom above which the solution warns: the
// Monte Carlo's chips (clouds pasted on) reach 1.5-2.3 with honest sigmas.
constexpr double kScatterWarning = 3.0;

// Probability that a chi-square of `dof` (1 to 3) degrees of freedom exceeds x.
double ChiSquareSurvival(double x, int dof) {
  if (dof <= 0) return 1.0;
  if (dof == 1) return std::erfc(std::sqrt(x / 2.0));
  if (dof == 2) return std::exp(-x / 2.0);
  return std::erfc(std::sqrt(x / 2.0)) + std::sqrt(2.0 * x / kPi) * std::exp(-x / 2.0);
}

// d pixel / d (pitch, roll, yaw) at each chip's coast point, px/rad.
std::vector<Eigen::Matrix<double, 2, 3>> AttitudeJacobians(const std::vector<LandmarkChip>& chips,
                                                           const ImageMetadata& metadata) {
  constexpr double h = 1e-6;
  std::array<ImageMetadata, 3> perturbed{metadata, metadata, metadata};
  perturbed[0].satellite.attitude.pitch_rad += h;
  perturbed[1].satellite.attitude.roll_rad += h;
  perturbed[2].satellite.attitude.yaw_rad += h;
  const ImagingGeometry nominal = metadata.Geometry();
  const std::array<ImagingGeometry, 3> moved{perturbed[0].Geometry(), perturbed[1].Geometry(), perturbed[2].Geometry()};
  std::vector<Eigen::Matrix<double, 2, 3>> jacobians(chips.size(), Eigen::Matrix<double, 2, 3>::Zero());
  for (size_t k = 0; k < chips.size(); ++k) {
    if (!chips[k].lon_lat_deg.allFinite()) continue;
    const Geodetic g{RadFromDeg(chips[k].lon_lat_deg.x()), RadFromDeg(chips[k].lon_lat_deg.y()), 0.0};
    const Eigen::Vector2d base = nominal.PixelFromGeodetic(g).pixel;
    for (int j = 0; j < 3; ++j)
      jacobians[k].col(j) = (moved[static_cast<size_t>(j)].PixelFromGeodetic(g).pixel - base) / h;
  }
  return jacobians;
}

// Why a correction the chips did not determine is not determined.
std::string NotDeterminedWhy(int index, const std::vector<LandmarkChip>& chips) {
  double spread_px = 0.0, max_angle_deg = 0.0;
  Eigen::Vector2d first_normal = Eigen::Vector2d::Zero();
  bool have = false, island = false;
  for (const LandmarkChip& a : chips) {
    if (a.flag != ChipFlag::kAccepted) continue;
    island = island || a.island;
    if (!have) first_normal = a.normal_px, have = true;
    const double c = std::min(1.0, std::abs(a.normal_px.dot(first_normal)));
    max_angle_deg = std::max(max_angle_deg, DegFromRad(std::acos(c)));
    for (const LandmarkChip& b : chips)
      if (b.flag == ChipFlag::kAccepted) spread_px = std::max(spread_px, (a.centre_px - b.centre_px).norm());
  }
  if (index < 2 && !island && max_angle_deg < 20.0)
    return "the accepted chips all lie along one coast direction (normals within " +
           std::to_string(static_cast<int>(std::lround(max_angle_deg))) + " deg): the shift along it is not measured";
  if (index == 2)
    return "the accepted chips span " + std::to_string(static_cast<int>(std::lround(spread_px))) +
           " px: too short a lever arm for the yaw";
  return "the chips do not halve its prior sigma";
}

// Huber-weighted least squares with the prior, the chips beyond the
// outlier bound flagged (from the third pass on, once the start is robust).
Eigen::Vector3d FitRobustly(std::vector<LandmarkChip>* chips, const std::vector<Eigen::Matrix<double, 2, 3>>& jac,
                            const Eigen::Matrix3d& prior_info, Eigen::Matrix3d* h_out, Eigen::Vector3d* b_out,
                            std::vector<double>* weights) {
  Eigen::Vector3d theta = Eigen::Vector3d::Zero();
  std::vector<double>& weight = *weights;
  weight.assign(chips->size(), 1.0);
  Eigen::Matrix3d& h_data = *h_out;
  Eigen::Vector3d& b_data = *b_out;
  for (int pass = 0; pass < 8; ++pass) {
    h_data.setZero();
    b_data.setZero();
    for (size_t k = 0; k < chips->size(); ++k) {
      const LandmarkChip& c = (*chips)[k];
      if (c.flag != ChipFlag::kAccepted) continue;
      const Eigen::Matrix<double, 3, 2> jtw = jac[k].transpose() * c.information_px * weight[k];
      h_data += jtw * jac[k];
      b_data += jtw * c.shift_px;
    }
    theta = (h_data + prior_info).ldlt().solve(b_data);
    bool changed = false;
    for (size_t k = 0; k < chips->size(); ++k) {
      LandmarkChip& c = (*chips)[k];
      if (c.flag != ChipFlag::kAccepted) continue;
      const Eigen::Vector2d e = c.shift_px - jac[k] * theta;
      const double m2 = e.dot(c.information_px * e);
      if (m2 > kOutlierChi2 && pass >= 2) {
        c.flag = ChipFlag::kOutlier;
        changed = true;
      }
      const double w = std::sqrt(m2) > kHuber ? kHuber / std::sqrt(m2) : 1.0;
      changed = changed || std::abs(w - weight[k]) > 1e-3;
      weight[k] = w;
    }
    if (!changed && pass >= 2) break;
  }
  return theta;
}

// Why there is no solution: the accepted chips and what the others were.
std::string TooFewChips(const std::vector<LandmarkChip>& chips, int accepted, int needed) {
  std::map<ChipFlag, int> count;
  for (const LandmarkChip& c : chips) ++count[c.flag];
  std::string why = std::to_string(accepted) + " clear chips of " + std::to_string(chips.size()) + " (" +
                    std::to_string(needed) + " needed)";
  std::string reasons;
  for (const auto& [flag, n] : count)
    if (flag != ChipFlag::kAccepted)
      reasons += (reasons.empty() ? "" : ", ") + std::to_string(n) + " " + ToString(flag);
  return reasons.empty() ? why : why + ": " + reasons;
}

}  // namespace

LandmarkSolution SolveLandmarkAttitude(std::vector<LandmarkChip>* chips, const ImageMetadata& metadata,
                                       const LandmarkPriors& priors) {
  LandmarkSolution sol;
  const double prior_sigma[3] = {priors.pointing_sigma_rad, priors.pointing_sigma_rad, priors.yaw_sigma_rad};
  for (int j = 0; j < 3; ++j) sol.prior_sigma_arcsec[static_cast<size_t>(j)] = ArcsecFromRad(prior_sigma[j]);
  sol.sigma_arcsec = sol.prior_sigma_arcsec;
  sol.chips_total = static_cast<int>(chips->size());
  const std::vector<Eigen::Matrix<double, 2, 3>> jac = AttitudeJacobians(*chips, metadata);
  Eigen::Matrix3d prior_info = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 3; ++j) prior_info(j, j) = 1.0 / (prior_sigma[j] * prior_sigma[j]);
  Eigen::Matrix3d h_data;
  Eigen::Vector3d b_data;
  std::vector<double> weight;
  const Eigen::Vector3d theta = FitRobustly(chips, jac, prior_info, &h_data, &b_data, &weight);
  double chi2 = 0.0, across2 = 0.0;
  int dof = -3;
  for (size_t k = 0; k < chips->size(); ++k) {
    const LandmarkChip& c = (*chips)[k];
    if (c.flag == ChipFlag::kOutlier) ++sol.chips_outliers;
    if (c.flag != ChipFlag::kAccepted) continue;
    ++sol.chips_accepted;
    const Eigen::Vector2d e = c.shift_px - jac[k] * theta;
    chi2 += weight[k] * e.dot(c.information_px * e);  // as the fit weighed it
    across2 += std::pow(e.dot(c.normal_px), 2);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c.information_px);
    dof += eig.eigenvalues()[0] > 1e-3 * eig.eigenvalues()[1] ? 2 : 1;  // a straight coast measures one component
  }
  if (sol.chips_accepted < priors.min_chips) {
    sol.why = TooFewChips(*chips, sol.chips_accepted, priors.min_chips);
    for (auto& w : sol.not_determined_why) w = sol.why;
    return sol;
  }
  sol.measured = true;
  for (size_t k = 0; k < chips->size(); ++k) (*chips)[k].predicted_shift_px = jac[k] * theta;
  sol.chi2_per_dof = dof > 0 ? chi2 / dof : 0.0;
  sol.birge_ratio = std::max(1.0, sol.chi2_per_dof);
  sol.rms_across_px = std::sqrt(across2 / sol.chips_accepted);
  sol.data_information = h_data;
  sol.data_vector = b_data;
  if (sol.chi2_per_dof > kScatterWarning)
    sol.warning = "the chips scatter more than their sigmas say (chi-square per degree of freedom " +
                  std::to_string(sol.chi2_per_dof).substr(0, 4) + "): the sigmas may be low by up to " +
                  std::to_string(std::sqrt(sol.chi2_per_dof)).substr(0, 4) + " times";
  sol.covariance_rad2 = (sol.data_information + prior_info).inverse();
  for (int j = 0; j < 3; ++j) {
    const size_t i = static_cast<size_t>(j);
    sol.value_arcsec[i] = ArcsecFromRad(theta[j]);
    sol.sigma_arcsec[i] = ArcsecFromRad(std::sqrt(sol.covariance_rad2(j, j)));
    const bool determined = sol.sigma_arcsec[i] < 0.5 * sol.prior_sigma_arcsec[i];
    sol.status[i] = determined ? ParameterStatus::kEstimated : ParameterStatus::kPrior;
    if (!determined) sol.not_determined_why[i] = NotDeterminedWhy(j, *chips);
  }
  return sol;
}

std::string ToString(DeterminedBy by) {
  switch (by) {
    case DeterminedBy::kLimb:
      return "limb";
    case DeterminedBy::kLandmarks:
      return "landmarks";
    case DeterminedBy::kBoth:
      return "both";
    case DeterminedBy::kPrior:
      return "prior";
    case DeterminedBy::kFixed:
      return "fixed";
  }
  return "unknown";
}

std::string ToString(Measure measure) {
  return measure == Measure::kLimb ? "limb" : measure == Measure::kLandmarks ? "landmarks" : "both";
}

std::vector<std::pair<std::string, Measure>> MeasureNames() {
  return {{"limb", Measure::kLimb}, {"landmarks", Measure::kLandmarks}, {"both", Measure::kBoth}};
}

FusedEstimate FuseLimbAndLandmarks(const CorrectionEstimate& limb, const LandmarkSolution& landmarks,
                                   const LandmarkPriors& priors) {
  FusedEstimate fused;
  fused.estimate = limb;
  for (size_t k = 0; k < 6; ++k)
    fused.determined_by[k] = limb.status[k] == ParameterStatus::kEstimated ? DeterminedBy::kLimb
                             : limb.status[k] == ParameterStatus::kFixed   ? DeterminedBy::kFixed
                                                                           : DeterminedBy::kPrior;
  if (!landmarks.measured) return fused;
  const double prior_sigma[3] = {priors.pointing_sigma_rad, priors.pointing_sigma_rad, priors.yaw_sigma_rad};
  Eigen::Matrix3d info = landmarks.data_information;
  Eigen::Vector3d vec = landmarks.data_vector;
  for (int j = 0; j < 3; ++j) {
    const size_t i = static_cast<size_t>(j);
    const bool limb_measured = limb.ok && limb.status[i] == ParameterStatus::kEstimated;
    const double mean = limb_measured ? RadFromArcsec(limb.value[i]) : 0.0;
    const double sigma = limb_measured ? RadFromArcsec(limb.sigma[i]) : prior_sigma[j];
    info(j, j) += 1.0 / (sigma * sigma);
    vec[j] += mean / (sigma * sigma);
  }
  const Eigen::Matrix3d cov = info.inverse();
  const Eigen::Vector3d theta = cov * vec;
  std::vector<int> both;
  for (int j = 0; j < 3; ++j) {
    const size_t i = static_cast<size_t>(j);
    const bool by_limb = fused.determined_by[i] == DeterminedBy::kLimb;
    const bool by_marks = landmarks.status[i] == ParameterStatus::kEstimated;
    fused.estimate.value[i] = ArcsecFromRad(theta[j]);
    fused.estimate.sigma[i] = ArcsecFromRad(std::sqrt(cov(j, j)));
    if (by_limb && by_marks) both.push_back(j);
    fused.determined_by[i] = by_limb && by_marks ? DeterminedBy::kBoth
                             : by_marks          ? DeterminedBy::kLandmarks
                                                 : fused.determined_by[i];
    if (by_marks) fused.estimate.status[i] = ParameterStatus::kEstimated;
  }
  if (both.empty()) return fused;
  const int n = static_cast<int>(both.size());
  Eigen::VectorXd delta(n);
  Eigen::MatrixXd c(n, n);
  for (int a = 0; a < n; ++a) {
    const size_t ia = static_cast<size_t>(both[static_cast<size_t>(a)]);
    delta[a] = RadFromArcsec(limb.value[ia] - landmarks.value_arcsec[ia]);
    for (int b = 0; b < n; ++b) {
      const size_t ib = static_cast<size_t>(both[static_cast<size_t>(b)]);
      c(a, b) = landmarks.covariance_rad2(static_cast<Eigen::Index>(ia), static_cast<Eigen::Index>(ib)) +
                (a == b ? std::pow(RadFromArcsec(limb.sigma[ia]), 2) : 0.0);
    }
  }
  fused.consistency_dof = n;
  fused.consistency_chi2 = delta.dot(c.ldlt().solve(delta));
  fused.consistency_p = ChiSquareSurvival(fused.consistency_chi2, n);
  fused.consistent = fused.consistency_p >= 0.01;
  return fused;
}

}  // namespace limbus
