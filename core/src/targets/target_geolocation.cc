#include "limbus/targets/target_geolocation.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "limbus/conventions.h"

namespace limbus {
namespace {

std::string RayName(const std::string& source, size_t i) { return source + ": ray " + std::to_string(i); }

bool IsPsd(const Eigen::Matrix3d& m) {
  if (!m.allFinite()) return false;
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1e-300, m.cwiseAbs().maxCoeff())) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m, Eigen::EigenvaluesOnly);
  return eig.eigenvalues().minCoeff() >= -1e-12 * std::max(1e-300, eig.eigenvalues().cwiseAbs().maxCoeff());
}

// Two orthonormal rows normal to the unit vector e.
Eigen::Matrix<double, 2, 3> TangentBasis(const Eigen::Vector3d& e) {
  const Eigen::Vector3d helper = std::abs(e.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = e.cross(helper).normalized();
  const Eigen::Vector3d t2 = e.cross(t1);
  Eigen::Matrix<double, 2, 3> t;
  t.row(0) = t1.transpose();
  t.row(1) = t2.transpose();
  return t;
}

// The angular residual of one ray, whitened: W T (e_meas - J_K Exp(b) K_J u(r)),
// u(r) = (R - r) / |R - r|, with W the inverse Cholesky factor of the ray's
// 2x2 covariance across the measured direction.
struct RayResidual {
  Eigen::Vector3d camera_position_m;
  Eigen::Vector3d measured;
  Eigen::Matrix<double, 2, 3> whitened_basis;  // W T
  Eigen::Matrix3d j_from_camera;

  template <typename T>
  bool operator()(const T* position, const T* shared_rotation, T* residual) const {
    Eigen::Matrix<T, 3, 1> u;
    for (int k = 0; k < 3; ++k) u[k] = T(camera_position_m[k]) - position[k];
    u /= u.norm();
    // To the camera frame, rotate by the shared rotation, back to J.
    const Eigen::Matrix<T, 3, 1> u_camera = j_from_camera.transpose().cast<T>() * u;
    Eigen::Matrix<T, 3, 1> rotated;
    ceres::AngleAxisRotatePoint(shared_rotation, u_camera.data(), rotated.data());
    const Eigen::Matrix<T, 3, 1> predicted = j_from_camera.cast<T>() * rotated;
    const Eigen::Matrix<T, 3, 1> diff = measured.cast<T>() - predicted;
    const Eigen::Matrix<T, 2, 1> r = whitened_basis.cast<T>() * diff;
    residual[0] = r[0];
    residual[1] = r[1];
    return true;
  }
};

struct PriorResidual {
  Eigen::Matrix3d whitening;  // L^-1 of the prior covariance
  template <typename T>
  bool operator()(const T* shared_rotation, T* residual) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> b(shared_rotation);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = whitening.cast<T>() * b;
    return true;
  }
};

using RayCost = ceres::AutoDiffCostFunction<RayResidual, 2, 3, 3>;

RayResidual MakeRayResidual(const TargetRay& ray, const Eigen::Vector3d& position_guess_m, size_t index,
                            const std::string& source) {
  const double range_m = (ray.camera_position_m - position_guess_m).norm();
  const Eigen::Matrix<double, 2, 3> t = TangentBasis(ray.direction);
  const Eigen::Matrix3d cov3 = ray.direction_cov_rad2 + ray.position_cov_m2 / (range_m * range_m);
  const Eigen::Matrix2d cov = t * cov3 * t.transpose();
  const Eigen::LLT<Eigen::Matrix2d> llt(cov);
  if (llt.info() != Eigen::Success || !(cov.determinant() > 0.0))
    throw TargetGeolocationError(RayName(source, index) +
                                 ": direction_cov and position_cov give no uncertainty across the ray; the optimal "
                                 "estimator needs a positive-definite error model");
  const Eigen::Matrix2d w = llt.matrixL().solve(Eigen::Matrix2d::Identity());
  return {ray.camera_position_m, ray.direction, w * t, ray.j_from_camera.value_or(Eigen::Matrix3d::Identity())};
}

// A shared rotation is about the camera axes: every ray needs its camera frame.
void RequireCameraFrames(const std::vector<TargetRay>& rays) {
  for (size_t i = 0; i < rays.size(); ++i)
    if (!rays[i].j_from_camera)
      throw TargetGeolocationError(RayName("rays", i) +
                                   ": j_from_camera is needed when a shared camera rotation is modelled");
}

bool HasSharedRotation(const TargetErrorModel& model) {
  return model.shared_rotation_cov_rad2.cwiseAbs().maxCoeff() > 0.0;
}

Eigen::Matrix3d PriorWhitening(const TargetErrorModel& model) {
  // A prior that is zero on some axis pins it: a floor of 1e-12 of the largest
  // variance keeps the factorisation finite.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(model.shared_rotation_cov_rad2);
  const double floor = 1e-12 * eig.eigenvalues().maxCoeff();
  const Eigen::Vector3d values = eig.eigenvalues().cwiseMax(floor);
  return values.cwiseSqrt().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
}

// Gauss-Newton information of (position, shared rotation) at a point, from
// the whitened Jacobians of the given rays.
Eigen::Matrix<double, 6, 6> Information(const std::vector<RayResidual>& residuals, const Eigen::Vector3d& position_m,
                                        const Eigen::Vector3d& shared_rotation_rad) {
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  const double* params[2] = {position_m.data(), shared_rotation_rad.data()};
  for (const RayResidual& r : residuals) {
    RayCost cost(new RayResidual(r));
    double res[2];
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jp = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>::Zero();
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jb = jp;
    double* jac[2] = {jp.data(), jb.data()};
    cost.Evaluate(params, res, jac);
    Eigen::Matrix<double, 2, 6> j;
    j << jp, jb;
    info += j.transpose() * j;
  }
  return info;
}

Eigen::Matrix3d PositionCovariance(const Eigen::Matrix<double, 6, 6>& info, bool shared,
                                   const Eigen::Matrix3d& prior_w) {
  if (!shared) return info.topLeftCorner<3, 3>().ldlt().solve(Eigen::Matrix3d::Identity());
  Eigen::Matrix<double, 6, 6> full = info;
  full.bottomRightCorner<3, 3>() += prior_w.transpose() * prior_w;
  const Eigen::Matrix<double, 6, 6> inv = full.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  return inv.topLeftCorner<3, 3>();
}

}  // namespace

void ValidateTargetRays(const std::vector<TargetRay>& rays, const std::string& source) {
  if (rays.size() < 2)
    throw TargetGeolocationError(source + ": " + std::to_string(rays.size()) +
                                 " usable ray(s); at least 2 non-parallel rays are needed");
  for (size_t i = 0; i < rays.size(); ++i) {
    const TargetRay& r = rays[i];
    if (!r.camera_position_m.allFinite())
      throw TargetGeolocationError(RayName(source, i) + ": camera_position_m is not finite");
    if (!r.direction.allFinite()) throw TargetGeolocationError(RayName(source, i) + ": direction is not finite");
    if (std::abs(r.direction.norm() - 1.0) > 1e-6) {
      std::ostringstream msg;
      msg << RayName(source, i)
          << ": direction must be a unit vector (|e| = 1 within 1e-6), got |e| = " << r.direction.norm();
      throw TargetGeolocationError(msg.str());
    }
    if (!IsPsd(r.direction_cov_rad2))
      throw TargetGeolocationError(RayName(source, i) + ": direction_cov is not a finite symmetric PSD matrix");
    if (!IsPsd(r.position_cov_m2))
      throw TargetGeolocationError(RayName(source, i) + ": position_cov is not a finite symmetric PSD matrix");
    if (r.j_from_camera) {
      const Eigen::Matrix3d& m = *r.j_from_camera;
      if (!m.allFinite() || (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
          m.determinant() < 0.0)
        throw TargetGeolocationError(RayName(source, i) + ": j_from_camera is not a rotation matrix");
    }
  }
  // Linear in the rays: the largest angle from the first ray. When it is below
  // 1e-6 rad, every pair is within 2e-6 rad of parallel.
  double max_angle = 0.0;
  for (size_t k = 1; k < rays.size(); ++k)
    max_angle = std::max(max_angle, std::atan2(rays[0].direction.cross(rays[k].direction).norm(),
                                               rays[0].direction.dot(rays[k].direction)));
  if (max_angle < 1e-6) {
    std::ostringstream msg;
    msg << source << ": the rays are parallel (largest angle from the first ray " << max_angle
        << " rad, need >= 1e-6): the target's distance along them is undetermined";
    throw TargetGeolocationError(msg.str());
  }
}

namespace {

// Paper (2) on rays already validated.
CollinearityResult SolveCollinearity(const std::vector<TargetRay>& rays) {
  const int n = static_cast<int>(rays.size());
  // Paper (2), one 3-vector equation per exposure: [e_i x] r = [e_i x] R_i.
  Eigen::MatrixXd a(3 * n, 3);
  Eigen::VectorXd rhs(3 * n);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& e = rays[i].direction;
    const Eigen::Matrix3d ex = CrossMatrix(e);
    a.middleRows<3>(3 * i) = ex;
    rhs.segment<3>(3 * i) = ex * rays[i].camera_position_m;
    normal += Eigen::Matrix3d::Identity() - e * e.transpose();
  }
  CollinearityResult out;
  out.position_m = a.colPivHouseholderQr().solve(rhs);
  out.rays_used = n;
  out.min_eigenvalue = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(normal, Eigen::EigenvaluesOnly).eigenvalues()[0];
  return out;
}

}  // namespace

CollinearityResult EstimateByCollinearity(const std::vector<TargetRay>& rays) {
  ValidateTargetRays(rays);
  return SolveCollinearity(rays);
}

std::vector<std::pair<int, int>> SinesPairs(const std::vector<TargetRay>& rays, const SinesOptions& options) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(rays.size());
  // Both rules take O(N^2) pairs: refuse a sequence that would take minutes.
  const double candidate_pairs = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
  if (candidate_pairs > options.max_pairs) {
    std::ostringstream msg;
    msg << "law of sines: " << n << " rays give up to " << candidate_pairs << " pairs, more than the limit of "
        << options.max_pairs
        << " (SinesOptions::max_pairs); the collinearity and optimal estimators are linear in the rays";
    throw TargetGeolocationError(msg.str());
  }
  if (options.rule == SinesPairRule::kPaper) {
    // The paper's rule, 1-based: i = 4..N with k = 1..i-3.
    for (int i = 3; i < n; ++i)
      for (int k = 0; k <= i - 3; ++k) pairs.emplace_back(i, k);
  } else {
    for (int i = 0; i < n; ++i)
      for (int k = i + 1; k < n; ++k) {
        const double beta =
            std::atan2(rays[i].direction.cross(rays[k].direction).norm(), rays[i].direction.dot(rays[k].direction));
        if (beta >= options.min_angle_rad) pairs.emplace_back(k, i);
      }
  }
  return pairs;
}

void SinesOptions::Check() const {
  if (!(max_pairs >= 1.0)) throw TargetGeolocationError("law of sines options: max_pairs must be >= 1");
  if (!(degenerate_angle_rad > 0.0 && degenerate_angle_rad < kPi) || !(min_angle_rad >= 0.0 && min_angle_rad < kPi))
    throw TargetGeolocationError(
        "law of sines options: degenerate_angle_rad must be in (0, pi) and min_angle_rad in [0, pi)");
}

void OptimalOptions::Check() const {
  if (!(reject_whitened_residual > 0.0) || max_iterations < 1 || max_iterations > 10000)
    throw TargetGeolocationError(
        "optimal estimator options: reject_whitened_residual must be > 0 and max_iterations in [1, 10000]");
}

SinesResult EstimateByLawOfSines(const std::vector<TargetRay>& rays, const SinesOptions& options) {
  ValidateTargetRays(rays);
  options.Check();
  SinesResult out;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [i, k] : SinesPairs(rays, options)) {
    const TargetRay& ri = rays[i];
    const TargetRay& rk = rays[k];
    const Eigen::Vector3d baseline = rk.camera_position_m - ri.camera_position_m;
    const double b = baseline.norm();
    const double sin_beta = ri.direction.cross(rk.direction).norm();
    if (!(b > 0.0) || std::asin(std::min(1.0, sin_beta)) < options.degenerate_angle_rad) {
      ++out.pairs_degenerate;
      continue;
    }
    const Eigen::Vector3d n = baseline / b;
    // Sines of the angles between the lines, taken positive (paper (5)).
    const double sin_alpha_i = n.cross(ri.direction).norm();
    const double sin_alpha_k = n.cross(rk.direction).norm();
    const double p_i = b * sin_alpha_k / sin_beta;
    const double p_k = b * sin_alpha_i / sin_beta;
    sum += ri.camera_position_m - p_i * ri.direction;
    sum += rk.camera_position_m - p_k * rk.direction;
    ++out.pairs_used;
    out.estimates += 2;
  }
  if (out.pairs_used == 0)
    throw TargetGeolocationError("law of sines: no usable pair of rays (" + std::to_string(out.pairs_degenerate) +
                                 " pairs with beta below the degenerate threshold; the rule chose no other)");
  out.position_m = sum / out.estimates;
  return out;
}

namespace {

// Dense QR to tight tolerances: a target problem has 3 to 6 unknowns.
ceres::Solver::Options OptimalSolverOptions(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-16;
  o.logging_type = ceres::SILENT;
  return o;
}

void CheckSharedRotationModel(const std::vector<TargetRay>& rays, const TargetErrorModel& model) {
  if (!IsPsd(model.shared_rotation_cov_rad2))
    throw TargetGeolocationError("error model: shared_rotation_cov is not a finite symmetric PSD matrix");
  RequireCameraFrames(rays);
}

}  // namespace

OptimalResult EstimateOptimal(const std::vector<TargetRay>& rays, const TargetErrorModel& model,
                              const OptimalOptions& options) {
  ValidateTargetRays(rays);
  options.Check();
  const bool shared = HasSharedRotation(model);
  if (shared) CheckSharedRotationModel(rays, model);
  const Eigen::Matrix3d prior_w = shared ? PriorWhitening(model) : Eigen::Matrix3d::Identity();

  OptimalResult out;
  Eigen::Vector3d position = SolveCollinearity(rays).position_m;  // validated above
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  std::vector<bool> kept(rays.size(), true);

  auto solve = [&](bool robust_pass) {
    std::vector<RayResidual> residuals;
    ceres::Problem::Options problem_options;
    ceres::Problem problem(problem_options);
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!kept[i]) continue;
      residuals.push_back(MakeRayResidual(rays[i], position, i, "rays"));
      problem.AddResidualBlock(new RayCost(new RayResidual(residuals.back())),
                               robust_pass ? new ceres::CauchyLoss(1.0) : nullptr, position.data(), rotation.data());
    }
    if (shared)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, 3, 3>(new PriorResidual{prior_w}),
                               nullptr, rotation.data());
    else
      problem.SetParameterBlockConstant(rotation.data());
    ceres::Solver::Summary summary;
    ceres::Solve(OptimalSolverOptions(options.max_iterations), &problem, &summary);
    out.iterations += static_cast<int>(summary.iterations.size());
    if (!position.allFinite() || !rotation.allFinite())
      throw TargetGeolocationError("optimal estimator: the solution is not finite (" + summary.message + ")");
  };

  // Plain least squares first; only when a ray then stands out (whitened
  // residual above the threshold) does the robust pass run, from which the
  // outlying rays are named and left out of a final least-squares pass.
  auto outlying = [&]() {
    std::vector<int> out_rays;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (!kept[i]) continue;
      const RayResidual r = MakeRayResidual(rays[i], position, i, "rays");
      double res[2];
      r(position.data(), rotation.data(), res);
      if (std::hypot(res[0], res[1]) > options.reject_whitened_residual) out_rays.push_back(static_cast<int>(i));
    }
    return out_rays;
  };
  solve(false);
  if (options.robust && !outlying().empty()) {
    solve(true);
    out.rejected_rays = outlying();
    for (int i : out.rejected_rays) kept[i] = false;
    if (std::count(kept.begin(), kept.end(), true) < 2)
      throw TargetGeolocationError("optimal estimator: robust rejection left fewer than 2 rays (" +
                                   std::to_string(out.rejected_rays.size()) + " rejected)");
    solve(false);
  }

  std::vector<RayResidual> final_residuals;
  out.whitened_residuals.resize(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    const RayResidual r = MakeRayResidual(rays[i], position, i, "rays");
    double res[2];
    r(position.data(), rotation.data(), res);
    out.whitened_residuals[i] = std::hypot(res[0], res[1]);
    if (kept[i]) {
      out.chi2 += res[0] * res[0] + res[1] * res[1];
      final_residuals.push_back(r);
    }
  }
  if (shared) out.chi2 += (prior_w * rotation).squaredNorm();
  out.position_m = position;
  out.shared_rotation_rad = rotation;
  out.covariance_m2 = PositionCovariance(Information(final_residuals, position, rotation), shared, prior_w);
  return out;
}

Eigen::Matrix3d TargetCramerRaoBound(const std::vector<TargetRay>& rays, const Eigen::Vector3d& true_position_m,
                                     const TargetErrorModel& model) {
  ValidateTargetRays(rays);
  const bool shared = HasSharedRotation(model);
  if (shared) RequireCameraFrames(rays);
  std::vector<RayResidual> residuals;
  for (size_t i = 0; i < rays.size(); ++i) {
    TargetRay truth_ray = rays[i];
    truth_ray.direction = (rays[i].camera_position_m - true_position_m).normalized();
    residuals.push_back(MakeRayResidual(truth_ray, true_position_m, i, "rays"));
  }
  return PositionCovariance(Information(residuals, true_position_m, Eigen::Vector3d::Zero()), shared,
                            shared ? PriorWhitening(model) : Eigen::Matrix3d::Identity());
}

std::vector<int> RaysPointingAway(const std::vector<TargetRay>& rays, const Eigen::Vector3d& target_m) {
  std::vector<int> away;
  for (size_t i = 0; i < rays.size(); ++i)
    if ((rays[i].camera_position_m - target_m).dot(rays[i].direction) <= 0.0) away.push_back(static_cast<int>(i));
  return away;
}

}  // namespace limbus
