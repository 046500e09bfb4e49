#include "limbus/disk/correction_estimate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <tuple>

#include <ceres/ceres.h>

#include "common/compressed_cost.h"
#include "limbus/common/enum_names.h"
#include "limbus/common/normal_equations.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"

namespace limbus {
namespace {

using Vector5 = Eigen::Matrix<double, 5, 1>;

constexpr EnumName<SizeParameter> kSizeNames[] = {{"altitude", SizeParameter::kAltitude},
                                                  {"limb-height", SizeParameter::kLimbHeight},
                                                  {"nuisance", SizeParameter::kNuisance}};
constexpr EnumName<ParameterStatus> kStatusNames[] = {
    {"estimated", ParameterStatus::kEstimated}, {"prior", ParameterStatus::kPrior}, {"fixed", ParameterStatus::kFixed}};

// Finite-difference steps: 0.002" of angle moves the limb by 0.4 m, far above
// the rounding of a Sampson distance (1e-9 m) and far below the point noise.
const double kSteps[5] = {1e-8, 1e-8, 1e-8, 1.0, 1e-8};

// Centre of the cut of a limb cone of half-angle theta tilted by alpha with the plane at distance d.
double ConeCentre(double alpha, double theta, double d) {
  return d * std::sin(2 * alpha) / (std::cos(2 * theta) + std::cos(2 * alpha));
}

// Prior means and sigmas of theta; sigma 0 marks a parameter without a prior (a nuisance size).
void PriorVectors(const CorrectionPriors& p, Vector5* mean, Vector5* sigma) {
  *mean << 0.0, 0.0, 0.0, p.size == SizeParameter::kLimbHeight ? p.limb_height_mean_m : 0.0, 1.0;
  *sigma << p.pointing_sigma_rad, p.pointing_sigma_rad, p.yaw_sigma_rad,
      p.size == SizeParameter::kAltitude     ? p.altitude_sigma_m
      : p.size == SizeParameter::kLimbHeight ? p.limb_height_sigma_m
                                             : 0.0,
      p.epsilon_sigma;
}

// The point residuals and the priors' as one Ceres cost: E(theta) is computed once per
// evaluation, the Jacobian by central differences of the whole model.
class LimbCost final : public ceres::CostFunction {
 public:
  LimbCost(const std::vector<Eigen::Vector2d>& points, const CorrectionPriors& priors, const BodyEllipsoid& body,
           const Eigen::Vector3d& p0, double sigma_pt)
      : points_(points), priors_(priors), body_(body), p0_(p0), sigma_pt_(sigma_pt) {
    PriorVectors(priors, &mean_, &sigma_);
    set_num_residuals(static_cast<int>(points.size()) + 5);
    mutable_parameter_block_sizes()->push_back(5);
  }

  // The Jacobian by the chain rule: the predicted ellipse's derivatives by
  // central differences of the prediction (ten ellipses, no points), times each
  // point's exact Sampson gradient: central differences of the whole model
  // would take ten passes over the points per evaluation.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Vector5 theta = Eigen::Map<const Vector5>(parameters[0]);
    if (jacobians == nullptr || jacobians[0] == nullptr) return Residuals(theta, residuals);
    Eigen::Matrix<double, 5, 5> ellipse_from_theta;  // d (centre x, centre y, a, b, tilt) / d theta
    for (int k = 0; k < 5; ++k) {
      Vector5 up = theta, down = theta;
      up[k] += kSteps[k];
      down[k] -= kSteps[k];
      const Ellipse eu = PredictedLimbEllipse(up, priors_, body_, p0_),
                    ed = PredictedLimbEllipse(down, priors_, body_, p0_);
      if (!Usable(eu) || !Usable(ed)) return false;
      ellipse_from_theta.col(k) << eu.centre.x() - ed.centre.x(), eu.centre.y() - ed.centre.y(),
          eu.semi_major - ed.semi_major, eu.semi_minor - ed.semi_minor, std::remainder(eu.tilt_rad - ed.tilt_rad, kPi);
      ellipse_from_theta.col(k) /= 2 * kSteps[k];
    }
    const Ellipse e = PredictedLimbEllipse(theta, priors_, body_, p0_);
    if (!Usable(e)) return false;
    const std::size_t n = points_.size();
    double* jacobian = jacobians[0];
    SampsonDistancesAndGradients(e, points_, residuals, jacobian, 1.0 / sigma_pt_);
    using Row = Eigen::Map<Eigen::Matrix<double, 1, 5>>;
    for (std::size_t i = 0; i < n; ++i) {
      Row row(jacobian + 5 * i);
      row = (row * ellipse_from_theta).eval();
    }
    for (int k = 0; k < 5; ++k) {
      const std::size_t i = n + static_cast<std::size_t>(k);
      residuals[i] = sigma_[k] > 0 ? (theta[k] - mean_[k]) / sigma_[k] : 0.0;
      Row(jacobian + 5 * i).setZero();
      if (sigma_[k] > 0) jacobian[5 * i + static_cast<std::size_t>(k)] = 1.0 / sigma_[k];
    }
    return true;
  }

 private:
  static bool Usable(const Ellipse& e) {
    return std::isfinite(e.semi_major) && std::isfinite(e.semi_minor) && e.semi_minor > 0 && e.centre.allFinite() &&
           std::isfinite(e.tilt_rad);
  }

  bool Residuals(const Vector5& theta, double* r) const {
    const Ellipse e = PredictedLimbEllipse(theta, priors_, body_, p0_);
    if (!Usable(e)) return false;
    const std::size_t n = points_.size();
    SampsonDistances(e, points_, r, 1.0 / sigma_pt_);
    for (int k = 0; k < 5; ++k)
      r[n + static_cast<std::size_t>(k)] = sigma_[k] > 0 ? (theta[k] - mean_[k]) / sigma_[k] : 0.0;
    return true;
  }

  const std::vector<Eigen::Vector2d>& points_;
  CorrectionPriors priors_;
  BodyEllipsoid body_;
  Eigen::Vector3d p0_;
  double sigma_pt_;
  Vector5 mean_, sigma_;
};

// The residuals in order of position angle about the ellipse's centre (for
// EffectivePointCount). The order is kept from call to call and only mended
// where it changed: between the estimate's passes the centre moves by pixels
// and the order hardly at all, and sorting 8000 (angle, residual) pairs anew
// each time took a third of the estimate's instructions (10 of 31 M). The
// result is std::sort's: the same pairs in the same order.
class ResidualsAlongLimb {
 public:
  std::vector<double> operator()(const std::vector<Eigen::Vector2d>& points, const Ellipse& e) {
    const std::size_t n = points.size();
    distance_.resize(n);
    angle_.resize(n);
    SampsonDistances(e, points, distance_.data());
    for (std::size_t i = 0; i < n; ++i)
      angle_[i] = AngleOrderKey(points[i].y() - e.centre.y(), points[i].x() - e.centre.x());
    auto before = [&](std::size_t i, std::size_t j) {
      return angle_[i] < angle_[j] || (angle_[i] == angle_[j] && distance_[i] < distance_[j]);
    };
    if (order_.size() != n) {
      // The radix sort by angle (std::sort's comparisons took 0.85 % of a
      // pipeline benchmark run, 1.6 % of the pipeline), then runs of equal
      // angles by distance as `before` orders them; points equal in both
      // give the same residuals in either order.
      keyed_.resize(n);
      for (std::size_t i = 0; i < n; ++i) keyed_[i] = {angle_[i], i};
      SortPairs(keyed_);
      order_.resize(n);
      for (std::size_t k = 0; k < n; ++k) order_[k] = keyed_[k].second;
      for (std::size_t a = 0, b; a < n; a = b) {
        for (b = a + 1; b < n && keyed_[b].first == keyed_[a].first;) ++b;
        if (b - a > 1)
          std::sort(order_.begin() + static_cast<std::ptrdiff_t>(a), order_.begin() + static_cast<std::ptrdiff_t>(b),
                    before);
      }
    } else {
      MendOrder(before);
    }
    std::vector<double> out(n);
    for (std::size_t k = 0; k < n; ++k) out[k] = distance_[order_[k]];
    return out;
  }

 private:
  // Insertion sort of a nearly sorted order: one pass when nothing moved;
  // past 4 n moves (the centre moved far) a full sort instead.
  template <typename Before>
  void MendOrder(const Before& before) {
    const std::size_t n = order_.size();
    std::size_t moves = 0;
    for (std::size_t i = 1; i < n; ++i) {
      const std::size_t key = order_[i];
      std::size_t j = i;
      for (; j > 0 && before(key, order_[j - 1]); --j) order_[j] = order_[j - 1];
      order_[j] = key;
      moves += i - j;
      if (moves > 4 * n) {
        std::sort(order_.begin(), order_.end(), before);
        return;
      }
    }
  }

  std::vector<double> distance_, angle_;  // angle_: AngleOrderKey, in the order of the position angle
  std::vector<std::size_t> order_;
  std::vector<std::pair<double, std::size_t>> keyed_;  // (angle, point), for the first sort
};

double Rms(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

bool Solve(ceres::Problem& problem, double* theta) {
  ceres::Solver::Options options;
  // Normal equations: five parameters, Jacobi-scaled by Ceres (pitch in radians
  // and heights in metres), a third of dense QR's time on 8000 rows.
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 50;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  (void)theta;
  return summary.IsSolutionUsable();
}

// Report units: arcsec for the angles, metres, epsilon as is.
void FillValues(const Vector5& theta, const Eigen::Matrix<double, 5, 5>& cov, const CorrectionPriors& priors,
                CorrectionEstimate* out) {
  Vector5 mean, sigma;
  PriorVectors(priors, &mean, &sigma);
  out->size = priors.size;
  const double unit[5] = {ArcsecFromRad(1.0), ArcsecFromRad(1.0), ArcsecFromRad(1.0), 1.0, 1.0};
  // Parameter k of theta goes to slot k, except the size: altitude (3) or limb height (5).
  const int size_slot = priors.size == SizeParameter::kLimbHeight ? 5 : 3;
  for (int k = 0; k < 5; ++k) {
    const int slot = k == 3 ? size_slot : k;
    const auto s = static_cast<std::size_t>(slot);
    out->value[s] = theta[k] * unit[k];
    out->sigma[s] = std::sqrt(std::max(0.0, cov(k, k))) * unit[k];
    out->prior_mean[s] = mean[k] * unit[k];
    out->prior_sigma[s] = sigma[k] * unit[k];
    out->status[s] = out->sigma[s] > 0.5 * out->prior_sigma[s] ? ParameterStatus::kPrior : ParameterStatus::kEstimated;
  }
  const auto fixed_slot = static_cast<std::size_t>(size_slot == 3 ? 5 : 3);
  out->value[fixed_slot] = size_slot == 3 ? priors.fixed_limb_height_m : 0.0;
  out->sigma[fixed_slot] = out->prior_sigma[fixed_slot] = 0.0;
  out->prior_mean[fixed_slot] = out->value[fixed_slot];
  out->status[fixed_slot] = ParameterStatus::kFixed;
  if (priors.size == SizeParameter::kNuisance) {
    // A masked edge: the mask is drawn on the image grid, so its centre and size
    // say where the provider put it, not where the Earth is. The mask's centre is
    // kept as a diagnostic; every correction is its prior.
    out->mask_centre_measured = true;
    out->mask_centre_arcsec = {out->value[0], out->value[1]};
    out->mask_centre_sigma_arcsec = {out->sigma[0], out->sigma[1]};
    out->prior_mean[3] = 0.0;
    out->prior_sigma[3] = priors.altitude_sigma_m;
    out->prior_mean[5] = priors.limb_height_mean_m;
    out->prior_sigma[5] = priors.limb_height_sigma_m;
    for (std::size_t s = 0; s < 6; ++s) {
      out->value[s] = out->prior_mean[s];
      out->sigma[s] = out->prior_sigma[s];
      out->status[s] = ParameterStatus::kPrior;
    }
  }
}

}  // namespace

std::string ToString(SizeParameter size) { return NameOf(kSizeNames, size); }
std::string ToString(ParameterStatus status) { return NameOf(kStatusNames, status); }
std::vector<std::pair<std::string, SizeParameter>> EstimateNames() {
  return {{"altitude", SizeParameter::kAltitude}, {"limb-height", SizeParameter::kLimbHeight}};
}

Ellipse PredictedLimbEllipse(const Vector5& theta, const CorrectionPriors& priors, const BodyEllipsoid& body,
                             const Eigen::Vector3d& p0) {
  const bool limb_height = priors.size == SizeParameter::kLimbHeight;
  const double h = limb_height ? theta[3] : priors.fixed_limb_height_m;
  const double altitude = limb_height ? 0.0 : theta[3];
  const BodyEllipsoid raised = body.Raised(h);
  const ReferenceEllipse ref = ReferenceEllipse::Compute(raised, p0);
  const double d = ref.S().dot(p0);
  const Eigen::Vector3d moved_p0 = p0.normalized() * (p0.norm() + altitude);
  const ReferenceEllipse moved = altitude == 0.0 ? ref : ReferenceEllipse::Compute(raised, moved_p0);
  const double plane = moved.S().dot(moved_p0);
  Ellipse e;
  e.semi_major = moved.semi_major_m / plane * d;
  e.semi_minor = moved.semi_minor_m / plane * d;
  e.centre = {ConeCentre(-theta[0], std::atan(ref.semi_major_m / d), d),
              ConeCentre(-theta[1], std::atan(ref.semi_minor_m / d), d)};
  e.tilt_rad = theta[2];
  // Epsilon multiplies the scan function's r_y (SPEC 1.8): the lines are seen
  // 1 / epsilon apart, the whole limb (centre and tilt too) squeezed in y, as
  // the simulator does. (Not the axis ratio split over both axes, sqrt(eps)
  // each: its isotropic part goes into the altitude, 2.1 km per 1e-4.)
  const auto stretched = theta[4] > 0.0 ? ScaledAlongY(e, 1.0 / theta[4]) : std::nullopt;
  if (!stretched) e.semi_minor = std::numeric_limits<double>::quiet_NaN();  // not Usable()
  return stretched ? *stretched : e;
}

using JacobianMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>>;

// Errors shared by groups of points (SharedEdgeError): every point of group g
// moves by delta_g, independent between groups; the estimate moves by
// -cov sum_g (J_g^T 1) delta_g / sigma_pt, and the covariance of that is
// added. Returns the number of groups and their RMS sigma.
std::pair<int, double> AddSharedErrorCovariance(const std::vector<SharedEdgeError>& errors, const JacobianMap& j,
                                                double sigma_pt, bool hold_shape,
                                                const Eigen::Matrix<double, 5, 5>& data_cov,
                                                Eigen::Matrix<double, 5, 5>* cov) {
  int groups = 0;
  for (const auto& e : errors) groups = std::max(groups, e.group + 1);
  std::vector<Vector5> sum(static_cast<std::size_t>(groups), Vector5::Zero());
  std::vector<double> sigma(static_cast<std::size_t>(groups), 0.0);
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (errors[i].group < 0) continue;
    const auto g = static_cast<std::size_t>(errors[i].group);
    sum[g] += j.row(static_cast<long>(i)).transpose();
    sigma[g] = errors[i].sigma_m;
  }
  Eigen::Matrix<double, 5, 5> meat = Eigen::Matrix<double, 5, 5>::Zero();
  int used = 0;
  double sum_var = 0.0;
  for (std::size_t g = 0; g < sum.size(); ++g) {
    if (!(sigma[g] > 0.0)) continue;
    Vector5 s = sum[g] * (sigma[g] / sigma_pt);
    if (hold_shape) s[2] = s[4] = 0.0;
    meat += s * s.transpose();
    ++used, sum_var += sigma[g] * sigma[g];
  }
  *cov += data_cov * meat * data_cov;
  return {used, used > 0 ? std::sqrt(sum_var / used) : 0.0};
}

// The texture term of CorrectionPriors: runs of consecutive points (in
// position angle) share an error, independent between runs.
void AddTextureCovariance(const std::vector<Eigen::Vector2d>& points, const JacobianMap& j, double sigma_pt,
                          const CorrectionPriors& priors, bool hold_shape, const Eigen::Matrix<double, 5, 5>& data_cov,
                          Eigen::Matrix<double, 5, 5>* cov) {
  const std::size_t n = points.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p / static_cast<double>(n);
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    order.emplace_back(AngleOrderKey(points[i].y() - mean.y(), points[i].x() - mean.x()), i);
  SortPairs(order);
  const auto run =
      static_cast<std::size_t>(std::clamp(std::lround(priors.edge_texture_run_points), 1L, static_cast<long>(n)));
  std::vector<SharedEdgeError> runs(n);
  for (std::size_t k = 0; k < n; ++k) runs[order[k].second] = {static_cast<int>(k / run), priors.edge_texture_sigma_m};
  AddSharedErrorCovariance(runs, j, sigma_pt, hold_shape, data_cov, cov);
}

// The edge's errors its residuals cannot show (CorrectionPriors): the
// texture's runs, the sector profiles' sampling errors, and the radial bias
// common to all points (one group: the estimate moves by -cov J^T 1 delta /
// sigma_pt), each through the data's covariance, taken before any is added.
void AddEdgeErrorCovariance(const std::vector<Eigen::Vector2d>& points, const JacobianMap& j, double sigma_pt,
                            const CorrectionPriors& priors, bool hold_shape, CorrectionEstimate* out,
                            Eigen::Matrix<double, 5, 5>* cov) {
  const Eigen::Matrix<double, 5, 5> data_cov = *cov;
  if (priors.edge_texture_sigma_m > 0.0) {
    AddTextureCovariance(points, j, sigma_pt, priors, hold_shape, data_cov, cov);
    out->edge_texture_sigma_m = priors.edge_texture_sigma_m;
    out->edge_texture_run_points = priors.edge_texture_run_points;
  }
  if (priors.edge_profile_errors.size() == points.size())
    std::tie(out->edge_profile_groups, out->edge_profile_sigma_m) =
        AddSharedErrorCovariance(priors.edge_profile_errors, j, sigma_pt, hold_shape, data_cov, cov);
  if (priors.edge_radial_sigma_m > 0.0) {
    AddSharedErrorCovariance(std::vector<SharedEdgeError>(points.size(), {0, priors.edge_radial_sigma_m}), j, sigma_pt,
                             hold_shape, data_cov, cov);
    out->edge_radial_sigma_m = priors.edge_radial_sigma_m;
  }
}

// Held at their prior means, the yaw and epsilon are still only known to their
// priors' sigmas, and a held value off the truth moves the free parameters:
// by -H_FF^-1 H_FC (c - c0) (a "consider" covariance; F = pitch, roll, size,
// C = yaw, epsilon, H the information of the data and the priors). A tilted
// limb ellipse fitted untilted moves the centre of a short arc: on the
// noise-free 1/10 polar cap with the scenario's true yaw of 150" pitch came
// out 0.134" off (0.008 px; its edge points 0.000 px off in x), and without
// this term the Monte Carlo's pitch sigma there was 1.65x too small.
void AddHeldParameterCovariance(const Eigen::Matrix<double, 5, 5>& h_all, const Eigen::Matrix<double, 5, 5>& data_cov,
                                const double prior_sigma[5], Eigen::Matrix<double, 5, 5>* cov) {
  constexpr int kFree[3] = {0, 1, 3}, kHeld[2] = {2, 4};
  Eigen::Matrix3d cov_ff;
  Eigen::Matrix<double, 3, 2> h_fc;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) cov_ff(a, b) = data_cov(kFree[a], kFree[b]);
    for (int b = 0; b < 2; ++b) h_fc(a, b) = h_all(kFree[a], kHeld[b]);
  }
  const Eigen::Matrix<double, 3, 2> sensitivity = -cov_ff * h_fc;  // d free / d held
  const Eigen::Vector2d held_var(prior_sigma[2] * prior_sigma[2], prior_sigma[4] * prior_sigma[4]);
  const Eigen::Matrix3d added = sensitivity * held_var.asDiagonal() * sensitivity.transpose();
  const Eigen::Matrix<double, 3, 2> cross = sensitivity * held_var.asDiagonal();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) (*cov)(kFree[a], kFree[b]) += added(a, b);
    for (int b = 0; b < 2; ++b) (*cov)(kFree[a], kHeld[b]) = (*cov)(kHeld[b], kFree[a]) = cross(a, b);
  }
}

CorrectionEstimate EstimateCorrections(const std::vector<Eigen::Vector2d>& points, const CorrectionPriors& priors,
                                       const BodyEllipsoid& body, const Eigen::Vector3d& p0, const Vector5& start,
                                       bool hold_shape) {
  CorrectionEstimate out;
  out.points = static_cast<long long>(points.size());
  if (points.size() < 6) {
    out.message = "fewer than 6 points";
    return out;
  }
  Vector5 theta = start;
  if (hold_shape) {
    theta[2] = 0.0;
    theta[4] = 1.0;
  }
  ResidualsAlongLimb residuals_along_limb;
  double sigma_pt = std::max(1.0, Rms(residuals_along_limb(points, PredictedLimbEllipse(theta, priors, body, p0))));
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    problem.AddResidualBlock(new CompressedCost<5>(std::make_unique<LimbCost>(points, priors, body, p0, sigma_pt)),
                             nullptr, theta.data());
    if (hold_shape) problem.SetManifold(theta.data(), new ceres::SubsetManifold(5, {2, 4}));
    if (!Solve(problem, theta.data())) {
      out.message = "the estimate did not converge";
      return out;
    }
    const std::vector<double> r = residuals_along_limb(points, PredictedLimbEllipse(theta, priors, body, p0));
    out.rms_residual_m = Rms(r);
    out.effective_points = EffectivePointCount(r);
    sigma_pt =
        std::max(1e-3, out.rms_residual_m * std::sqrt(static_cast<double>(points.size()) / out.effective_points));
  }
  out.point_sigma_m = sigma_pt;
  // The covariance with the final sigma_pt: (J^T J)^-1 at the estimate, inverted
  // with the columns scaled to unit norm (pitch in radians and heights in metres
  // differ by 10^7 in scale; an unscaled solver would drop the small directions).
  const LimbCost cost(points, priors, body, p0, sigma_pt);
  const auto n = static_cast<std::size_t>(cost.num_residuals());
  std::vector<double> residuals(n), jacobian(n * 5);
  const double* parameters[1] = {theta.data()};
  double* jacobians[1] = {jacobian.data()};
  if (!cost.Evaluate(parameters, residuals.data(), jacobians)) {
    out.message = "no Jacobian at the estimate";
    return out;
  }
  const JacobianMap j(jacobian.data(), static_cast<long>(n), 5);
  Eigen::Matrix<double, 5, 5> h_all;
  NormalEquations(jacobian.data(), nullptr, n, 5, h_all.data(), nullptr);
  Eigen::Matrix<double, 5, 5> h = h_all;
  const double prior_sigma[5] = {0.0, 0.0, priors.yaw_sigma_rad, 0.0, priors.epsilon_sigma};
  if (hold_shape) {  // not estimated: their uncertainty is their prior's (the others' below)
    for (const int k : {2, 4}) {
      h.row(k).setZero();
      h.col(k).setZero();
      h(k, k) = 1.0 / (prior_sigma[k] * prior_sigma[k]);
    }
  }
  const Vector5 scale = h.diagonal().cwiseSqrt().cwiseInverse();
  Eigen::Matrix<double, 5, 5> cov =
      scale.asDiagonal() * (scale.asDiagonal() * h * scale.asDiagonal()).inverse() * scale.asDiagonal();
  const Eigen::Matrix<double, 5, 5> data_cov = cov;
  AddEdgeErrorCovariance(points, j, sigma_pt, priors, hold_shape, &out, &cov);
  if (hold_shape) AddHeldParameterCovariance(h_all, data_cov, prior_sigma, &cov);
  if (!cov.allFinite()) {
    out.message = "no covariance at the estimate";
    return out;
  }
  FillValues(theta, cov, priors, &out);
  out.ellipse_aux_m = PredictedLimbEllipse(theta, priors, body, p0);
  out.ok = true;
  return out;
}

}  // namespace limbus
