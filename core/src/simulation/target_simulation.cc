#include "limbus/simulation/target_simulation.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "limbus/constants.h"
#include "limbus/conventions.h"
#include "limbus/geometry/ellipsoid.h"

namespace limbus {
namespace {

// A circular orbit whose geocentric nadir passes over `centre` at t = 0,
// descending; J = ECEF coincides with the inertial frame at t = 0.
struct CircularOrbit {
  double radius_m, mean_motion, inclination;
  Eigen::Vector3d p, q;  // ascending node and the in-plane normal to it, inertial
  double u0;             // argument of latitude at t = 0

  CircularOrbit(double altitude_m, const Eigen::Vector3d& centre_ecef) {
    radius_m = BodyEllipsoid::Wgs84().equatorial_radius_m() + altitude_m;
    mean_motion = std::sqrt(kEarthGm_m3_per_s2 / (radius_m * radius_m * radius_m));
    const double re = BodyEllipsoid::Wgs84().equatorial_radius_m();
    // J2 nodal rate = -1.5 n J2 (Re/a)^2 cos i = the Sun's mean motion.
    const double cos_i =
        -kSunSynchronousNodalRate_rad_per_s / (1.5 * mean_motion * kEarthJ2 * (re / radius_m) * (re / radius_m));
    inclination = std::acos(cos_i);
    const Eigen::Vector3d dir = centre_ecef.normalized();
    const double lat_c = std::asin(dir.z());
    const double lon_c = std::atan2(dir.y(), dir.x());
    const double s = std::sin(lat_c) / std::sin(inclination);
    if (std::abs(s) > 1.0) throw std::invalid_argument("area_lat_deg: the orbit never passes over this latitude");
    u0 = kPi - std::asin(s);  // descending
    const double node = lon_c - std::atan2(std::cos(inclination) * std::sin(u0), std::cos(u0));
    p = {std::cos(node), std::sin(node), 0.0};
    q = {-std::sin(node) * std::cos(inclination), std::cos(node) * std::cos(inclination), std::sin(inclination)};
  }
  Eigen::Matrix3d EcefFromInertial(double t) const {
    return Eigen::AngleAxisd(-kEarthRotationRate_rad_per_s * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  Eigen::Vector3d Position(double t) const {
    const double u = u0 + mean_motion * t;
    return EcefFromInertial(t) * (radius_m * (std::cos(u) * p + std::sin(u) * q));
  }
  // The inertial velocity, in ECEF axes: the flight direction of the orbit frame.
  Eigen::Vector3d InertialVelocity(double t) const {
    const double u = u0 + mean_motion * t;
    return EcefFromInertial(t) * (radius_m * mean_motion * (-std::sin(u) * p + std::cos(u) * q));
  }
  // Ground-relative velocity in ECEF.
  Eigen::Vector3d EcefVelocity(double t) const {
    return InertialVelocity(t) - Eigen::Vector3d(0, 0, kEarthRotationRate_rad_per_s).cross(Position(t));
  }
};

struct PointingAngles {
  double pitch_rad, roll_rad;
};

PointingAngles Pointing(const CircularOrbit& orbit, double t, const Eigen::Vector3d& aim) {
  const Eigen::Vector3d r = orbit.Position(t);
  const Eigen::Vector3d z = -r.normalized();
  const Eigen::Vector3d v = orbit.InertialVelocity(t);
  const Eigen::Vector3d x = (v - v.dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const Eigen::Vector3d b = (aim - r).normalized();
  return {std::atan2(b.dot(x), b.dot(z)), std::atan2(-b.dot(y), b.dot(z))};
}

double TimeOfPitch(const CircularOrbit& orbit, const Eigen::Vector3d& aim, double pitch_rad) {
  // Pitch falls monotonically through the pass; bisection over +-600 s.
  double lo = -600.0, hi = 600.0;
  if (!(Pointing(orbit, lo, aim).pitch_rad > pitch_rad && Pointing(orbit, hi, aim).pitch_rad < pitch_rad))
    throw std::invalid_argument("pitch_first_deg/pitch_last_deg: the pass does not reach this pitch");
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (Pointing(orbit, mid, aim).pitch_rad > pitch_rad ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Eigen::Matrix3d DiagArcsec2(const Eigen::Vector3d& sigma_arcsec) {
  const Eigen::Vector3d s = sigma_arcsec * kRadPerArcsec;
  return s.cwiseProduct(s).asDiagonal();
}

Eigen::Vector3d Normal3(std::mt19937_64& rng, const Eigen::Vector3d& sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double a = n(rng), b = n(rng), c = n(rng);
  return {sigma.x() * a, sigma.y() * b, sigma.z() * c};
}

// Independent streams: 0 for the variant's own draws, 1 + area for a pass.
std::mt19937_64 Stream(std::uint64_t seed, int variant, int stream) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(variant), static_cast<std::uint32_t>(stream)};
  return std::mt19937_64(seq);
}

double QuantisationSigmaRad(const TargetSimulationConfig& c) {
  return c.quantise_pixels ? c.pixel_pitch_m / (c.focal_length_m * std::sqrt(12.0)) : 0.0;
}

// The image of a camera-frame direction toward the scene, back to a unit
// direction toward the scene, after rounding to the pixel centre; the camera's
// true focal length may differ from the one the processing assumes.
Eigen::Vector3d ImageDirection(const TargetSimulationConfig& c, const Eigen::Vector3d& toward_scene_camera,
                               double focal_scale) {
  const double f_true = c.focal_length_m * focal_scale;
  double u = f_true * toward_scene_camera.x() / toward_scene_camera.z();
  double v = f_true * toward_scene_camera.y() / toward_scene_camera.z();
  if (c.quantise_pixels) {
    u = c.pixel_pitch_m * std::round(u / c.pixel_pitch_m);
    v = c.pixel_pitch_m * std::round(v / c.pixel_pitch_m);
  }
  return Eigen::Vector3d(u, v, c.focal_length_m).normalized();
}

// The in-flight calibration of the camera/star-tracker misalignment from
// `frames` exposures of stars: linear least squares for the small rotation
// theta (C_EK = Exp(theta), truly identity) from s_K = Exp(-theta) w, where w
// is each star's direction predicted from the star tracker. Returns theta.
Eigen::Vector3d SimulateCalibration(const TargetSimulationConfig& c, std::mt19937_64& rng) {
  const Eigen::Vector3d tracker_sigma = c.tracker_sigma_arcsec * kRadPerArcsec;
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  const double field = RadFromDeg(c.calibration_star_field_deg);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int f = 0; f < c.calibration_frames; ++f) {
    const Eigen::Vector3d delta = Normal3(rng, tracker_sigma);
    const Eigen::Matrix3d tracker_error = RotationFromVector(-delta);
    // Stars evenly spaced on a ring about the boresight (so that the
    // boresight rotation separates from the cross axes), at a random position
    // angle and a random sub-pixel offset of the whole field (without it the
    // symmetric stars round to the pixel grid coherently, round(-x) = -round(x),
    // and would not average).
    const double psi0 = phase(rng);
    const double ring_m = c.focal_length_m * std::tan(field);
    const double du = c.pixel_pitch_m * (phase(rng) / (2.0 * kPi) - 0.5);
    const double dv = c.pixel_pitch_m * (phase(rng) / (2.0 * kPi) - 0.5);
    for (int s = 0; s < c.calibration_stars_per_frame; ++s) {
      const double psi = psi0 + 2.0 * kPi * s / c.calibration_stars_per_frame;
      const Eigen::Vector3d star =
          Eigen::Vector3d(ring_m * std::cos(psi) + du, ring_m * std::sin(psi) + dv, c.focal_length_m).normalized();
      const Eigen::Vector3d measured = ImageDirection(c, star, 1.0);
      const Eigen::Vector3d predicted = tracker_error * star;  // w
      const Eigen::Matrix3d h = CrossMatrix(predicted);
      normal += h.transpose() * h;
      rhs += h.transpose() * (measured - predicted);
    }
  }
  return normal.ldlt().solve(rhs);
}

// Covariance of SimulateCalibration's theta: tracker errors (one per frame)
// and pixel quantisation (independent per star), through the same normal
// equations (stars at phase 0; for >= 3 stars on a ring the phase does not matter).
Eigen::Matrix3d CalibrationCovariance(const TargetSimulationConfig& c) {
  const Eigen::Matrix3d tracker_cov = DiagArcsec2(c.tracker_sigma_arcsec);
  const double q = QuantisationSigmaRad(c);
  const Eigen::Matrix3d quant_cov = Eigen::Vector3d(q * q, q * q, 0.0).asDiagonal();
  const double field = RadFromDeg(c.calibration_star_field_deg);
  Eigen::Matrix3d frame_normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d frame_quant = Eigen::Matrix3d::Zero();
  for (int s = 0; s < c.calibration_stars_per_frame; ++s) {
    const double psi = 2.0 * kPi * s / c.calibration_stars_per_frame;
    const Eigen::Vector3d star(std::sin(field) * std::cos(psi), std::sin(field) * std::sin(psi), std::cos(field));
    const Eigen::Matrix3d h = CrossMatrix(star);
    frame_normal += h.transpose() * h;
    frame_quant += h.transpose() * quant_cov * h;
  }
  const double n = c.calibration_frames;
  const Eigen::Matrix3d inv = (n * frame_normal).inverse();
  const Eigen::Matrix3d middle = n * (frame_normal * tracker_cov * frame_normal + frame_quant);
  return inv * middle * inv.transpose();
}

// The calibration residual's covariance: as given, or that of the simulated pass.
Eigen::Matrix3d CalibrationModelCovariance(const TargetSimulationConfig& c) {
  return c.calibration == CalibrationMode::kGiven ? DiagArcsec2(c.calibration_sigma_arcsec) : CalibrationCovariance(c);
}

// The prior of the rotation shared by a pass's rays: the calibration residual,
// plus the star tracker's error when it is drawn once per variant.
Eigen::Matrix3d SharedRotationPrior(const TargetSimulationConfig& c) {
  Eigen::Matrix3d cov = CalibrationModelCovariance(c);
  if (c.tracker_draw == ErrorDraw::kPerVariant) cov += DiagArcsec2(c.tracker_sigma_arcsec);
  return cov;
}

// The errors of one variant that are shared by all its exposures.
struct VariantErrors {
  Eigen::Vector3d calibration_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d tracker_bias_rad = Eigen::Vector3d::Zero();
  double focal_scale = 1.0;
};

VariantErrors DrawVariant(const TargetSimulationConfig& c, int variant) {
  std::mt19937_64 rng = Stream(c.seed, variant, 0);
  VariantErrors v;
  v.calibration_rad = c.calibration == CalibrationMode::kGiven
                          ? Normal3(rng, c.calibration_sigma_arcsec * kRadPerArcsec)
                          : SimulateCalibration(c, rng);
  if (c.tracker_draw == ErrorDraw::kPerVariant)
    v.tracker_bias_rad = Normal3(rng, c.tracker_sigma_arcsec * kRadPerArcsec);
  std::normal_distribution<double> n(0.0, 1.0);
  const double f = n(rng);
  v.focal_scale = 1.0 + c.focal_length_rel_sigma * f;
  return v;
}

TargetSigmaTable RmsTable(const std::array<std::vector<Eigen::Vector3d>, 16>& errors) {
  TargetSigmaTable t;
  for (int target = 0; target < 16; ++target) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& e : errors[target]) sum += e.cwiseProduct(e);
    const Eigen::Vector3d rms = (sum / std::max<size_t>(1, errors[target].size())).cwiseSqrt();
    for (int axis = 0; axis < 3; ++axis) t.sigma_m[axis](target % 4, target / 4) = rms[axis];
  }
  return t;
}

}  // namespace

Eigen::Matrix4d TargetSigmaTable::Total() const {
  return (sigma_m[0].cwiseProduct(sigma_m[0]) + sigma_m[1].cwiseProduct(sigma_m[1]) +
          sigma_m[2].cwiseProduct(sigma_m[2]))
      .cwiseSqrt();
}

TargetSimulationConfig TargetSimulationConfig::PaperTable(int table) {
  if (table != 1 && table != 2) throw std::invalid_argument("table: expected 1 or 2, got " + std::to_string(table));
  TargetSimulationConfig c;
  c.tracker_sigma_arcsec = table == 1 ? Eigen::Vector3d(5.0, 5.0, 12.0) : Eigen::Vector3d(1.0, 1.0, 20.0);
  return c;
}

void TargetSimulationConfig::Check() const {
  auto fail = [](const std::string& field, const std::string& expected, double got) {
    std::ostringstream msg;
    msg << field << ": expected " << expected << ", got " << got;
    throw std::invalid_argument(msg.str());
  };
  if (!(altitude_m >= 150e3 && altitude_m <= 5000e3)) fail("altitude_m", "a number in [150e3, 5e6]", altitude_m);
  if (!(std::abs(area_lat_deg) <= 80.0)) fail("area_lat_deg", "a number in [-80, 80]", area_lat_deg);
  if (!(std::abs(area_lon_deg) <= 180.0)) fail("area_lon_deg", "a number in [-180, 180]", area_lon_deg);
  if (!(exposures >= 2 && exposures <= 1000)) fail("exposures", "an integer in [2, 1000]", exposures);
  if (!(interval_s > 0.0 && interval_s <= 60.0)) fail("interval_s", "a number in (0, 60]", interval_s);
  if (!(pitch_first_deg > pitch_last_deg && pitch_first_deg < 60.0 && pitch_last_deg > -60.0))
    fail("pitch_first_deg", "a number in (pitch_last_deg, 60) with pitch_last_deg > -60", pitch_first_deg);
  for (double s : area_side_m)
    if (!(s > 0.0 && s <= 200e3)) fail("area_side_m", "a number in (0, 200e3]", s);
  if (!(focal_length_m > 0.0 && focal_length_m <= 100.0))
    fail("focal_length_m", "a number in (0, 100]", focal_length_m);
  if (!(pixel_pitch_m > 0.0 && pixel_pitch_m <= 1e-3)) fail("pixel_pitch_m", "a number in (0, 1e-3]", pixel_pitch_m);
  for (int i = 0; i < 3; ++i) {
    if (!(tracker_sigma_arcsec[i] >= 0.0 && tracker_sigma_arcsec[i] <= 3600.0))
      fail("tracker_sigma_arcsec", "numbers in [0, 3600]", tracker_sigma_arcsec[i]);
    if (!(calibration_sigma_arcsec[i] >= 0.0 && calibration_sigma_arcsec[i] <= 3600.0))
      fail("calibration_sigma_arcsec", "numbers in [0, 3600]", calibration_sigma_arcsec[i]);
  }
  if (!(calibration_frames >= 1 && calibration_frames <= 10000))
    fail("calibration_frames", "an integer in [1, 10000]", calibration_frames);
  if (!(calibration_stars_per_frame >= 3 && calibration_stars_per_frame <= 1000))
    fail("calibration_stars_per_frame", "an integer in [3, 1000]", calibration_stars_per_frame);
  if (!(calibration_star_field_deg > 0.0 && calibration_star_field_deg <= 20.0))
    fail("calibration_star_field_deg", "a number in (0, 20]", calibration_star_field_deg);
  if (!(gps_sigma_m >= 0.0 && gps_sigma_m <= 1e4)) fail("gps_sigma_m", "a number in [0, 1e4]", gps_sigma_m);
  if (!(pointing_sigma_arcsec >= 0.0 && pointing_sigma_arcsec <= 3600.0))
    fail("pointing_sigma_arcsec", "a number in [0, 3600]", pointing_sigma_arcsec);
  if (!(focal_length_rel_sigma >= 0.0 && focal_length_rel_sigma <= 0.1))
    fail("focal_length_rel_sigma", "a number in [0, 0.1]", focal_length_rel_sigma);
  if (!(variants >= 1 && variants <= 1000000)) fail("variants", "an integer in [1, 1e6]", variants);
}

TargetSigmaTable PaperSigmaTable(int table, int area) {
  // Tkachenko 2018, Tables 1 and 2, metres; rows as printed.
  static const double kTable[2][2][3][4][4] = {
      {{{{20.3, 19.3, 17.9, 17.3}, {18.2, 17.4, 16.3, 16.0}, {15.5, 15.1, 15.0, 15.2}, {15.0, 14.9, 15.3, 15.9}},
        {{13.7, 11.9, 15.6, 19.8}, {13.1, 11.6, 16.1, 20.6}, {12.1, 11.5, 17.2, 21.9}, {12.0, 11.6, 17.9, 22.6}},
        {{16.6, 18.0, 21.0, 22.4}, {13.2, 14.2, 16.9, 18.3}, {11.7, 11.3, 11.6, 12.1}, {14.1, 13.0, 11.8, 11.8}}},
       {{{40.4, 35.9, 27.3, 23.2}, {29.6, 25.2, 17.3, 14.3}, {11.4, 10.1, 13.7, 17.4}, {12.0, 14.9, 22.7, 27.2}},
        {{14.9, 16.2, 19.5, 21.9}, {14.6, 15.5, 18.5, 20.8}, {15.1, 15.0, 17.1, 18.9}, {15.4, 15.1, 16.3, 17.8}},
        {{10.8, 16.2, 35.2, 45.7}, {10.6, 12.8, 30.9, 41.3}, {15.4, 9.9, 22.7, 32.9}, {19.1, 11.5, 19.0, 28.7}}}},
      {{{{13.3, 12.0, 10.0, 9.0}, {10.3, 9.3, 7.4, 6.9}, {6.1, 5.5, 5.9, 6.6}, {5.6, 5.9, 7.5, 8.5}},
        {{12.9, 10.0, 12.5, 16.9}, {12.1, 9.5, 13.0, 17.7}, {10.9, 9.1, 14.2, 19.1}, {10.7, 9.1, 15.0, 19.8}},
        {{13.7, 15.4, 18.9, 20.5}, {9.1, 10.6, 14.0, 15.7}, {5.5, 4.9, 5.8, 6.8}, {9.1, 7.6, 5.6, 5.4}}},
       {{{39.4, 34.7, 25.9, 21.6}, {28.3, 23.7, 15.2, 11.7}, {8.0, 6.2, 11.3, 15.7}, {9.0, 12.7, 21.5, 26.2}},
        {{5.5, 7.6, 13.1, 16.2}, {4.8, 6.1, 11.6, 14.6}, {5.8, 4.8, 8.6, 11.5}, {6.7, 4.8, 7.3, 10.1}},
        {{9.4, 15.1, 34.6, 45.1}, {9.3, 11.5, 30.2, 40.8}, {14.7, 8.4, 21.9, 32.3}, {18.6, 10.4, 18.1, 28.0}}}}};
  if ((table != 1 && table != 2) || (area != 0 && area != 1))
    throw std::invalid_argument("PaperSigmaTable: table 1|2, area 0|1");
  TargetSigmaTable t;
  for (int axis = 0; axis < 3; ++axis)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t.sigma_m[axis](r, c) = kTable[table - 1][area][axis][r][c];
  return t;
}

AreaGeometry BuildAreaGeometry(const TargetSimulationConfig& c, int area) {
  c.Check();
  if (area != 0 && area != 1) throw std::invalid_argument("area: expected 0 (A) or 1 (B)");
  const BodyEllipsoid wgs84 = BodyEllipsoid::Wgs84();
  const Eigen::Vector3d centre = wgs84.EcefFromGeodetic({RadFromDeg(c.area_lon_deg), RadFromDeg(c.area_lat_deg), 0.0});
  const CircularOrbit orbit(c.altitude_m, centre);

  AreaGeometry g;
  g.name.assign(1, area == 0 ? 'A' : 'B');
  g.side_m = c.area_side_m[area];
  // The grid: columns along the ground track, rows to its right, on the ellipsoid.
  const Eigen::Vector3d up = wgs84.Normal(centre).normalized();
  const Eigen::Vector3d track = orbit.EcefVelocity(0.0);
  const Eigen::Vector3d along = (track - track.dot(up) * up).normalized();
  const Eigen::Vector3d right = along.cross(up);
  const double cell = g.side_m / 3.0;
  for (int t = 0; t < 16; ++t) {
    const int row = t % 4, col = t / 4;
    const Eigen::Vector3d flat = centre + (col - 1.5) * cell * along + (row - 1.5) * cell * right;
    Geodetic geo = wgs84.GeodeticFromEcef(flat);
    geo.height_m = 0.0;
    g.targets_m[t] = wgs84.EcefFromGeodetic(geo);
  }
  const Eigen::Vector3d aim = g.targets_m[6];

  std::vector<double> times(c.exposures);
  if (c.schedule == ExposureSchedule::kKeepPitch) {
    const double t0 = TimeOfPitch(orbit, aim, RadFromDeg(c.pitch_first_deg));
    const double t1 = TimeOfPitch(orbit, aim, RadFromDeg(c.pitch_last_deg));
    for (int i = 0; i < c.exposures; ++i) times[i] = t0 + (t1 - t0) * i / (c.exposures - 1);
  } else {
    const double mid = TimeOfPitch(orbit, aim, 0.0);
    for (int i = 0; i < c.exposures; ++i) times[i] = mid + (i - 0.5 * (c.exposures - 1)) * c.interval_s;
  }
  for (double t : times) {
    ExposureGeometry e;
    e.time_s = t;
    e.camera_position_m = orbit.Position(t);
    const PointingAngles angles = Pointing(orbit, t, aim);
    e.pitch_deg = DegFromRad(angles.pitch_rad);
    e.roll_deg = DegFromRad(angles.roll_rad);
    const Eigen::Vector3d z = (aim - e.camera_position_m).normalized();
    const Eigen::Vector3d v = orbit.InertialVelocity(t);
    const Eigen::Vector3d x = (v - v.dot(z) * z).normalized();
    e.j_from_camera.col(0) = x;
    e.j_from_camera.col(1) = z.cross(x);
    e.j_from_camera.col(2) = z;
    g.exposures.push_back(e);
  }
  const Eigen::Vector3d first = (g.exposures.front().camera_position_m - aim).normalized();
  const Eigen::Vector3d last = (g.exposures.back().camera_position_m - aim).normalized();
  g.first_last_angle_deg = DegFromRad(std::atan2(first.cross(last).norm(), first.dot(last)));
  return g;
}

namespace {

// One pass of one variant over an area whose geometry, variant errors and
// shared-rotation prior are already known (they do not change from pass to pass).
SimulatedPass SimulatePassWith(const TargetSimulationConfig& c, const AreaGeometry& geometry,
                               const VariantErrors& variant_errors, const Eigen::Matrix3d& shared_prior, int area,
                               int variant) {
  SimulatedPass pass;
  pass.geometry = geometry;
  std::mt19937_64 rng = Stream(c.seed, variant, 1 + area);
  const Eigen::Vector3d tracker_sigma = c.tracker_draw == ErrorDraw::kPerExposure
                                            ? Eigen::Vector3d(c.tracker_sigma_arcsec * kRadPerArcsec)
                                            : Eigen::Vector3d::Zero();
  const Eigen::Matrix3d tracker_cov = tracker_sigma.cwiseProduct(tracker_sigma).asDiagonal();
  const double q = QuantisationSigmaRad(c);
  const Eigen::Matrix3d quant_cov = Eigen::Vector3d(q * q, q * q, 0.0).asDiagonal();
  const Eigen::Matrix3d calibration = RotationFromVector(variant_errors.calibration_rad);
  const Eigen::Vector3d gps_sigma = Eigen::Vector3d::Constant(c.gps_sigma_m);
  pass.model.shared_rotation_cov_rad2 = shared_prior;

  for (const ExposureGeometry& e : pass.geometry.exposures) {
    const Eigen::Vector3d delta = Normal3(rng, tracker_sigma) + variant_errors.tracker_bias_rad;
    const Eigen::Vector3d gps = Normal3(rng, gps_sigma);
    const Eigen::Vector3d pointing_error =
        Normal3(rng, Eigen::Vector3d::Constant(c.pointing_sigma_arcsec * kRadPerArcsec));
    const Eigen::Matrix3d j_from_camera_true = e.j_from_camera * RotationFromVector(pointing_error);
    // C_JK as processed: C_JE (star tracker, with its error) C_EK (calibrated).
    const Eigen::Matrix3d j_from_camera_used = j_from_camera_true * RotationFromVector(delta) * calibration;
    for (int t = 0; t < 16; ++t) {
      const Eigen::Vector3d toward_target =
          j_from_camera_true.transpose() * (pass.geometry.targets_m[t] - e.camera_position_m);
      const Eigen::Vector3d image = ImageDirection(c, toward_target.normalized(), variant_errors.focal_scale);
      const Eigen::Vector3d e_camera = -image;  // paper's e: target -> camera
      TargetRay ray;
      ray.camera_position_m = e.camera_position_m + gps;
      ray.direction = (j_from_camera_used * e_camera).normalized();
      const Eigen::Matrix3d ex = CrossMatrix(e_camera);
      ray.direction_cov_rad2 =
          j_from_camera_used * (ex * tracker_cov * ex.transpose() + quant_cov) * j_from_camera_used.transpose();
      ray.position_cov_m2 = Eigen::Matrix3d::Identity() * c.gps_sigma_m * c.gps_sigma_m;
      ray.j_from_camera = j_from_camera_used;
      pass.rays[t].push_back(ray);
    }
  }
  return pass;
}

}  // namespace

SimulatedPass SimulatePass(const TargetSimulationConfig& c, int area, int variant) {
  return SimulatePassWith(c, BuildAreaGeometry(c, area), DrawVariant(c, variant), SharedRotationPrior(c), area,
                          variant);
}

TargetSimulationResult SimulateTargetTables(const TargetSimulationConfig& c,
                                            const std::function<void(int, int)>& progress) {
  c.Check();
  TargetSimulationResult result;
  result.config = c;
  result.calibration_predicted_arcsec = CalibrationModelCovariance(c).diagonal().cwiseSqrt() / kRadPerArcsec;
  const Eigen::Matrix3d shared_prior = SharedRotationPrior(c);

  struct Errors {
    std::array<std::vector<Eigen::Vector3d>, 16> collinearity, sines, optimal, optimal_sigma;
  };
  std::array<Errors, 2> errors;
  Eigen::Vector3d calibration_sum = Eigen::Vector3d::Zero();
  for (int area = 0; area < 2; ++area) {
    result.areas[area].geometry = BuildAreaGeometry(c, area);
    // The floor: Cramer-Rao for the modelled errors at the true geometry.
    const SimulatedPass nominal =
        SimulatePassWith(c, result.areas[area].geometry, DrawVariant(c, 0), shared_prior, area, 0);
    std::array<std::vector<Eigen::Vector3d>, 16> floor;
    for (int t = 0; t < 16; ++t)
      floor[t].push_back(TargetCramerRaoBound(nominal.rays[t], result.areas[area].geometry.targets_m[t], nominal.model)
                             .diagonal()
                             .cwiseSqrt());
    result.areas[area].cramer_rao = RmsTable(floor);
    result.areas[area].sines_pairs_per_target = static_cast<int>(SinesPairs(nominal.rays[0], c.sines).size());
  }
  for (int v = 0; v < c.variants; ++v) {
    const VariantErrors ve = DrawVariant(c, v);
    calibration_sum += ve.calibration_rad.cwiseProduct(ve.calibration_rad);
    for (int area = 0; area < 2; ++area) {
      AreaResult& ar = result.areas[area];
      const SimulatedPass pass = SimulatePassWith(c, ar.geometry, ve, shared_prior, area, v);
      for (int t = 0; t < 16; ++t) {
        const Eigen::Vector3d truth = pass.geometry.targets_m[t];
        errors[area].collinearity[t].push_back(EstimateByCollinearity(pass.rays[t]).position_m - truth);
        const SinesResult s = EstimateByLawOfSines(pass.rays[t], c.sines);
        ar.sines_degenerate_pairs += s.pairs_degenerate;
        errors[area].sines[t].push_back(s.position_m - truth);
        const OptimalResult o = EstimateOptimal(pass.rays[t], pass.model, c.optimal);
        ar.optimal_rejected_rays += static_cast<long>(o.rejected_rays.size());
        errors[area].optimal[t].push_back(o.position_m - truth);
        errors[area].optimal_sigma[t].push_back(o.covariance_m2.diagonal().cwiseSqrt());
      }
    }
    if (progress) progress(v + 1, c.variants);
  }
  for (int area = 0; area < 2; ++area) {
    result.areas[area].collinearity = RmsTable(errors[area].collinearity);
    result.areas[area].sines = RmsTable(errors[area].sines);
    result.areas[area].optimal = RmsTable(errors[area].optimal);
    result.areas[area].optimal_predicted = RmsTable(errors[area].optimal_sigma);
  }
  result.calibration_rms_arcsec = (calibration_sum / c.variants).cwiseSqrt() / kRadPerArcsec;
  const auto& ex = result.areas[0].geometry.exposures;
  result.interval_s = ex.size() > 1 ? (ex.back().time_s - ex.front().time_s) / (ex.size() - 1) : 0.0;
  const Eigen::Vector3d centre =
      BodyEllipsoid::Wgs84().EcefFromGeodetic({RadFromDeg(c.area_lon_deg), RadFromDeg(c.area_lat_deg), 0.0});
  result.inclination_deg = DegFromRad(CircularOrbit(c.altitude_m, centre).inclination);
  return result;
}

}  // namespace limbus
