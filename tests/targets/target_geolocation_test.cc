// The three target estimators of paper 001 on rays with known truth.
#include "limbus/targets/target_geolocation.h"

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/io/target_observations.h"

namespace limbus {
namespace {

const Eigen::Vector3d kTarget(3.9e6, 2.3e6, 4.8e6);

// Twelve camera positions along a straight 80 km track 700 km above the
// target, the first and last ~28 deg off the vertical.
std::vector<Eigen::Vector3d> TrackPositions(int n = 12) {
  const Eigen::Vector3d up = kTarget.normalized();
  const Eigen::Vector3d along = up.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d side = up.cross(along);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double s = -370e3 + 740e3 * i / (n - 1);
    out.push_back(kTarget + 700e3 * up + s * along + 2e3 * side);
  }
  return out;
}

std::vector<TargetRay> ExactRays(const std::vector<Eigen::Vector3d>& positions, double direction_sigma_arcsec = 5.0,
                                 double position_sigma_m = 3.0) {
  std::vector<TargetRay> rays;
  for (const auto& p : positions) {
    TargetRay r;
    r.camera_position_m = p;
    r.direction = (p - kTarget).normalized();
    const double s = RadFromArcsec(direction_sigma_arcsec);
    r.direction_cov_rad2 = s * s * (Eigen::Matrix3d::Identity() - r.direction * r.direction.transpose());
    r.position_cov_m2 = Eigen::Matrix3d::Identity() * position_sigma_m * position_sigma_m;
    rays.push_back(r);
  }
  return rays;
}

// A random direction error of the ray's covariance and a GPS error.
void Perturb(std::vector<TargetRay>& rays, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& r : rays) {
    const Eigen::LLT<Eigen::Matrix3d> pos(r.position_cov_m2);
    r.camera_position_m += pos.matrixL() * Eigen::Vector3d(n(rng), n(rng), n(rng));
    // direction_cov is s^2 (I - e e^T) here: s * (a random vector across e).
    const double s = std::sqrt(r.direction_cov_rad2.trace() / 2.0);
    Eigen::Vector3d d(n(rng), n(rng), n(rng));
    d -= d.dot(r.direction) * r.direction;
    r.direction = (r.direction + s * d).normalized();
  }
}

TEST(TargetGeolocation, AllEstimatorsExactOnNoiseFreeRays) {
  const auto rays = ExactRays(TrackPositions());
  EXPECT_LT((EstimateByCollinearity(rays).position_m - kTarget).norm(), 1e-6);
  const SinesResult sines = EstimateByLawOfSines(rays);
  EXPECT_LT((sines.position_m - kTarget).norm(), 1e-6);
  EXPECT_EQ(sines.pairs_used, 45);
  EXPECT_EQ(sines.estimates, 90);
  const OptimalResult opt = EstimateOptimal(rays);
  EXPECT_LT((opt.position_m - kTarget).norm(), 1e-6);
  EXPECT_TRUE(opt.rejected_rays.empty());
  // Two rays are enough.
  const auto two = ExactRays({TrackPositions()[0], TrackPositions()[11]});
  EXPECT_LT((EstimateByCollinearity(two).position_m - kTarget).norm(), 1e-6);
  SinesOptions all_pairs;
  all_pairs.rule = SinesPairRule::kMinAngle;
  EXPECT_LT((EstimateByLawOfSines(two, all_pairs).position_m - kTarget).norm(), 1e-6);
}

TEST(TargetGeolocation, PaperPairRuleAndMinimumAngleRule) {
  const auto rays = ExactRays(TrackPositions());
  const auto pairs = SinesPairs(rays, {});
  ASSERT_EQ(pairs.size(), 45u);  // 1 + 2 + ... + 9
  for (const auto& [i, k] : pairs) {
    EXPECT_GE(i, 3);
    EXPECT_LE(k, i - 3);
  }
  EXPECT_EQ(pairs.front(), std::make_pair(3, 0));  // the paper's i = 4, k = 1
  EXPECT_EQ(pairs.back(), std::make_pair(11, 8));  // i = 12, k = 9

  SinesOptions by_angle;
  by_angle.rule = SinesPairRule::kMinAngle;
  by_angle.min_angle_rad = RadFromDeg(20.0);
  int expected = 0;
  for (size_t i = 0; i < rays.size(); ++i)
    for (size_t k = i + 1; k < rays.size(); ++k)
      expected += std::acos(rays[i].direction.dot(rays[k].direction)) >= by_angle.min_angle_rad;
  EXPECT_GT(expected, 0);
  EXPECT_LT(expected, 66);
  EXPECT_EQ(static_cast<int>(SinesPairs(rays, by_angle).size()), expected);
}

TEST(TargetGeolocation, DegeneratePairsAreSkippedAndCounted) {
  auto positions = TrackPositions();
  // Camera 3 on the line through the target and camera 0: the pair (3, 0)
  // has beta = 0 and tells nothing about the distance.
  positions[3] = kTarget + 1.3 * (positions[0] - kTarget);
  const auto rays = ExactRays(positions);
  const SinesResult s = EstimateByLawOfSines(rays);
  EXPECT_EQ(s.pairs_degenerate, 1);
  EXPECT_EQ(s.pairs_used, 44);
  EXPECT_LT((s.position_m - kTarget).norm(), 1e-6);
}

TEST(TargetGeolocation, BadInputIsAClearError) {
  auto rays = ExactRays(TrackPositions());
  auto expect_error = [](const std::vector<TargetRay>& r, const std::string& part) {
    try {
      EstimateByCollinearity(r);
      ADD_FAILURE() << "no error; expected one mentioning '" << part << "'";
    } catch (const TargetGeolocationError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error({rays[0]}, "at least 2");
  expect_error({}, "at least 2");
  auto nan = rays;
  nan[4].direction.x() = std::nan("");
  expect_error(nan, "ray 4: direction is not finite");
  auto inf = rays;
  inf[2].camera_position_m.z() = std::numeric_limits<double>::infinity();
  expect_error(inf, "ray 2: camera_position_m is not finite");
  auto not_unit = rays;
  not_unit[1].direction *= 1.01;
  expect_error(not_unit, "ray 1: direction must be a unit vector");
  // Parallel rays: every camera on one line through the target.
  std::vector<Eigen::Vector3d> on_line;
  for (int i = 1; i <= 4; ++i) on_line.push_back(kTarget + i * 200e3 * kTarget.normalized());
  expect_error(ExactRays(on_line), "parallel");
  // The optimal estimator needs an error model across each ray.
  auto no_model = rays;
  for (auto& r : no_model) {
    r.direction_cov_rad2.setZero();
    r.position_cov_m2.setZero();
  }
  EXPECT_THROW(EstimateOptimal(no_model), TargetGeolocationError);
  // A shared camera rotation needs each ray's camera frame.
  TargetErrorModel shared;
  shared.shared_rotation_cov_rad2 = Eigen::Matrix3d::Identity() * 1e-10;
  EXPECT_THROW(EstimateOptimal(rays, shared), TargetGeolocationError);
  EXPECT_THROW(TargetCramerRaoBound(rays, kTarget, shared), TargetGeolocationError);
  auto bad_cov = rays;
  bad_cov[0].direction_cov_rad2(0, 1) = 1.0;  // not symmetric
  EXPECT_THROW(EstimateOptimal(bad_cov), TargetGeolocationError);
}

// The optimal estimator's covariance is what its errors do, and equals the
// Cramer-Rao bound; weighting beats the unweighted estimators when the rays
// differ in quality.
TEST(TargetGeolocation, OptimalCovarianceMatchesItsErrorsAndTheBound) {
  const auto positions = TrackPositions();
  auto exact = ExactRays(positions);
  // Half the rays ten times noisier.
  for (size_t i = 0; i < exact.size(); i += 2) exact[i].direction_cov_rad2 *= 100.0;
  const Eigen::Matrix3d crb = TargetCramerRaoBound(exact, kTarget);
  std::mt19937_64 rng(7);
  const int n = 600;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  double opt_ms = 0.0, col_ms = 0.0, sin_ms = 0.0;
  for (int k = 0; k < n; ++k) {
    auto rays = exact;
    Perturb(rays, rng);
    const OptimalResult o = EstimateOptimal(rays);
    const Eigen::Vector3d err = o.position_m - kTarget;
    scatter += err * err.transpose();
    predicted += o.covariance_m2;
    opt_ms += err.squaredNorm();
    col_ms += (EstimateByCollinearity(rays).position_m - kTarget).squaredNorm();
    sin_ms += (EstimateByLawOfSines(rays).position_m - kTarget).squaredNorm();
  }
  scatter /= n;
  predicted /= n;
  for (int a = 0; a < 3; ++a) {
    // 600 draws: a variance is known to +-6 % (1 sigma); 20 % is > 3 sigma.
    EXPECT_NEAR(scatter(a, a) / predicted(a, a), 1.0, 0.2) << "axis " << a;
    EXPECT_NEAR(predicted(a, a) / crb(a, a), 1.0, 0.02) << "axis " << a;
  }
  const double opt = std::sqrt(opt_ms / n), col = std::sqrt(col_ms / n), sin = std::sqrt(sin_ms / n);
  std::cout << "RMS error, mixed-quality rays: optimal " << opt << " m, collinearity " << col << " m, sines " << sin
            << " m, sqrt(trace CRB) " << std::sqrt(crb.trace()) << " m\n";
  EXPECT_LT(opt, 0.8 * col);
  EXPECT_LT(opt, 0.8 * sin);
}

TEST(TargetGeolocation, OptimalNamesAndRejectsOneMisidentifiedRay) {
  // Over 20 noise draws (one draw alone makes the error ratio below a matter
  // of luck: one build saw 4.2, another 7): ray 5 points at a neighbouring
  // feature 300 arcsec away, and the robust estimator names it every time.
  const auto misidentify_ray_5 = [](std::vector<TargetRay> rays) {
    const Eigen::Vector3d across = rays[5].direction.cross(Eigen::Vector3d::UnitZ()).normalized();
    rays[5].direction = Eigen::AngleAxisd(RadFromArcsec(300.0), across) * rays[5].direction;
    return rays;
  };
  std::mt19937_64 rng(11);
  const int draws = 20;
  double col_sq = 0.0;
  double robust_sq = 0.0;
  double robust_var = 0.0;
  for (int k = 0; k < draws; ++k) {
    auto rays = ExactRays(TrackPositions());
    Perturb(rays, rng);
    const OptimalResult clean = EstimateOptimal(rays);
    EXPECT_TRUE(clean.rejected_rays.empty()) << "draw " << k;
    const auto bad = misidentify_ray_5(rays);
    const OptimalResult robust = EstimateOptimal(bad);
    ASSERT_EQ(robust.rejected_rays, std::vector<int>{5}) << "draw " << k;
    EXPECT_GT(robust.whitened_residuals[5], 20.0) << "draw " << k;  // 300" against 2" per ray
    // Without ray 5 the estimate is the clean one less one ray's information.
    const double sigma = std::sqrt(robust.covariance_m2.trace());
    EXPECT_LT((robust.position_m - clean.position_m).norm(), sigma) << "draw " << k;
    col_sq += (EstimateByCollinearity(bad).position_m - kTarget).squaredNorm();
    robust_sq += (robust.position_m - kTarget).squaredNorm();
    robust_var += robust.covariance_m2.trace();
  }
  // Ray 5 moved by 300" misses the target by d = 300" x its range (about
  // 1020 m); least squares over 12 rays of similar weight across the track
  // moves by about d / 12. The robust estimate stays within its own sigma.
  const double range_m = (TrackPositions()[5] - kTarget).norm();
  const double pull_m = RadFromArcsec(300.0) * range_m / 12.0;
  EXPECT_GT(std::sqrt(col_sq / draws), 0.8 * pull_m);
  EXPECT_LT(std::sqrt(robust_sq / draws), 1.5 * std::sqrt(robust_var / draws));
  EXPECT_LT(std::sqrt(robust_sq / draws), 0.5 * pull_m);
  auto rays = ExactRays(TrackPositions());
  Perturb(rays, rng);
  OptimalOptions plain;
  plain.robust = false;
  EXPECT_TRUE(EstimateOptimal(misidentify_ray_5(rays), {}, plain).rejected_rays.empty());
}

// A rotation shared by all rays about their camera axes (the calibration
// residual) is estimated with its prior; the covariance accounts for it.
TEST(TargetGeolocation, SharedRotationPriorIsPartOfTheCovariance) {
  const auto positions = TrackPositions();
  auto exact = ExactRays(positions, 2.0, 1.0);
  for (auto& r : exact) {
    const Eigen::Vector3d z = -r.direction;
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d m;
    m.col(0) = x;
    m.col(1) = z.cross(x);
    m.col(2) = z;
    r.j_from_camera = m;
  }
  TargetErrorModel model;
  const Eigen::Vector3d prior_sigma = Eigen::Vector3d(3.0, 3.0, 50.0) * kRadPerArcsec;
  model.shared_rotation_cov_rad2 = prior_sigma.cwiseProduct(prior_sigma).asDiagonal();
  const Eigen::Matrix3d crb = TargetCramerRaoBound(exact, kTarget, model);
  const Eigen::Matrix3d crb_without = TargetCramerRaoBound(exact, kTarget);
  EXPECT_GT(crb.trace(), 2.0 * crb_without.trace());  // 3" over 700 km dominates 2" per ray over 12 rays

  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  const int n = 600;
  for (int k = 0; k < n; ++k) {
    auto rays = exact;
    Perturb(rays, rng);
    const Eigen::Vector3d b(prior_sigma.x() * nd(rng), prior_sigma.y() * nd(rng), prior_sigma.z() * nd(rng));
    for (auto& r : rays) {
      const Eigen::Matrix3d& jk = *r.j_from_camera;
      r.direction = jk * Eigen::AngleAxisd(b.norm(), b.normalized()).toRotationMatrix() * jk.transpose() * r.direction;
    }
    const OptimalResult o = EstimateOptimal(rays, model);
    const Eigen::Vector3d err = o.position_m - kTarget;
    scatter += err * err.transpose();
  }
  scatter /= n;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(scatter(a, a) / crb(a, a), 1.0, 0.2) << "axis " << a;
}

TEST(TargetObservationsFile, RoundTripsAndNamesBadFields) {
  TargetObservations obs;
  obs.rays = ExactRays(TrackPositions());
  obs.truth_m = kTarget;
  obs.name = "test";
  for (size_t i = 0; i < obs.rays.size(); ++i) obs.time_s.push_back(7.0 * i);
  const TargetObservations back = ParseTargetObservations(TargetObservationsToJson(obs), "mem.json");
  ASSERT_EQ(back.rays.size(), obs.rays.size());
  for (size_t i = 0; i < obs.rays.size(); ++i) {
    EXPECT_EQ(back.rays[i].direction, obs.rays[i].direction);
    EXPECT_EQ(back.rays[i].camera_position_m, obs.rays[i].camera_position_m);
    EXPECT_EQ(back.rays[i].direction_cov_rad2, obs.rays[i].direction_cov_rad2);
  }
  EXPECT_EQ(*back.truth_m, kTarget);
  EXPECT_EQ(back.time_s, obs.time_s);

  auto expect_error = [](const std::string& text, const std::string& part) {
    try {
      ParseTargetObservations(text, "obs.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const TargetGeolocationError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("obs.json"), std::string::npos) << e.what();
    }
  };
  const std::string ray =
      R"({"camera_position_m": [7000000, 0, 0], "direction": [1, 0, 0], "position_sigma_m": 3, "direction_sigma_arcsec": 5})";
  const std::string ray2 =
      R"({"camera_position_m": [6900000, 700000, 0], "direction": [0.6, 0.8, 0], "position_sigma_m": 3, "direction_sigma_arcsec": 5})";
  expect_error("{", "not valid JSON");
  expect_error(R"({"exposures": [)" + ray + "]}", "at least 2");
  expect_error(R"({"exposures": []})", "at least 2");
  expect_error(R"({"exposures": [)" + ray + "," + ray2 + R"(], "colour": 1})", "'colour' is not part of the schema");
  expect_error(R"({"exposures": [{"camera_position_m": [7000000, 0, 0], "direction": [1, 0, 0]}, )" + ray2 + "]}",
               "exposures[0].position_sigma_m");
  expect_error(
      R"({"exposures": [{"camera_position_m": [7000000, 0], "direction": [1, 0, 0], "position_sigma_m": 3, "direction_sigma_arcsec": 5}, )" +
          ray2 + "]}",
      "exposures[0].camera_position_m");
  expect_error(
      R"({"exposures": [{"camera_position_m": [7000000, 0, 0], "direction": [0.9, 0, 0], "position_sigma_m": 3, "direction_sigma_arcsec": 5}, )" +
          ray2 + "]}",
      "exposures[0].direction': expected a unit vector");
  expect_error(
      R"({"exposures": [{"camera_position_m": [7000000, 0, 0], "direction": [1, 0, 0], "position_sigma_m": -3, "direction_sigma_arcsec": 5}, )" +
          ray2 + "]}",
      "exposures[0].position_sigma_m");
  // Two valid rays parse.
  EXPECT_EQ(ParseTargetObservations(R"({"exposures": [)" + ray + "," + ray2 + "]}", "obs.json").rays.size(), 2u);
}

}  // namespace
}  // namespace limbus
