#include "limbus/simulation/disk_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <unordered_set>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>  // the flags; the codecs are loaded when needed (io/image_codecs.h)
#include <opencv2/imgproc.hpp>

#include "io/image_codecs.h"
#include "io/json_reader.h"
#include "io/json_writer.h"
#include "io/metadata_json.h"
#include "limbus/conventions.h"
#include "limbus/geometry/sun.h"
#include "limbus/io/limits.h"
#include "simulation/earth_surface.h"

namespace limbus {
namespace {

using ScenarioReader = internal::JsonReader<ScenarioError>;
using namespace internal;

constexpr const char* kScenarioFormat = "limbus-disk-scenario";
constexpr const char* kTruthFormat = "limbus-disk-truth";
constexpr double kLimbBandPx = 2.0;  // pixels this close to the limb get analytic coverage
// With a texture or clouds, pixels this close to the limb get the N x N grid:
// the edge locator's windows and the limb profile (RefineAreaEdges) lie within.
constexpr double kTextureGridPx = 16.0;

// Deterministic random numbers: the engine is fully specified by the standard;
// the distributions are written here so the bytes do not depend on the library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::uint64_t Below(std::uint64_t n) { return engine_() % n; }
  double Gaussian() {  // Marsaglia's polar method, two values per draw
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0, v = 0.0, s = 0.0;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Share of the unit pixel square centred at 0 with n.u < tau (|n| = 1): the
// CDF of the sum of two uniforms, a trapezoid.
double HalfPlaneShare(double tau, const Eigen::Vector2d& n) {
  double a = std::abs(n.x()), b = std::abs(n.y());
  if (a < b) std::swap(a, b);
  const double half = 0.5 * (a + b);
  if (tau <= -half) return 0.0;
  if (tau >= half) return 1.0;
  const double t = tau + half;
  if (b < 1e-12) return t / a;
  if (t <= b) return t * t / (2 * a * b);
  if (t <= a) return (t - 0.5 * b) / a;
  const double r = a + b - t;
  return 1.0 - r * r / (2 * a * b);
}

std::shared_ptr<const SensorModel> CroppedSensor(const SensorModel& sensor, int column, int line) {
  if (const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(&sensor)) {
    CgmsParameters p = cgms->parameters();
    p.coff -= column;
    p.loff -= line;
    return std::make_shared<CgmsGeosSensor>(p);
  }
  if (const auto* frame = dynamic_cast<const FrameCamera*>(&sensor)) {
    FrameCameraParameters p = frame->parameters();
    p.principal_point_px -= Eigen::Vector2d(column, line);
    return std::make_shared<FrameCamera>(p);
  }
  throw ScenarioError("cannot crop an image of sensor model: " + sensor.Describe());
}

// The true view of the scene: everything the renderer needs, fixed per image.
class TrueView {
 public:
  TrueView(const DiskScenario& sc, const ImagingGeometry& truth, const Eigen::Vector3d& sun)
      : scene_(sc.scene),
        clouds_(sc.scene.clouds, sc.seed),
        sensor_(truth.sensor()),
        eps_(sc.truth.scale_epsilon),
        p0_(truth.satellite().position_in_ecef_m),
        ecef_from_sensor_(truth.ecef_from_sensor()),
        sun_(sun),
        visible_(sc.nominal.band == Band::kVisible) {
    const double h = sc.scene.atmosphere_height_m;
    a_ = truth.body().equatorial_radius_m() + h;
    b_ = truth.body().polar_radius_m() + h;
    inv_scale_ = Eigen::Vector3d(1 / a_, 1 / a_, 1 / b_);
    o_ = p0_.cwiseProduct(inv_scale_);
    oo_ = o_.squaredNorm();
    k_ = std::sqrt(oo_ - 1.0);
    // Angular size of a pixel near the optical centre (used only to express
    // the limb distance in approximate pixels; the exact step uses its gradient).
    const Eigen::Vector2d c(0.5 * sc.nominal.width_px, 0.5 * sc.nominal.height_px);
    const Eigen::Vector3d d0 = Ray(c), dx = Ray(c + Eigen::Vector2d(1, 0)), dy = Ray(c + Eigen::Vector2d(0, 1));
    pixel_angle_rad_ =
        std::min(std::acos(std::clamp(d0.dot(dx), -1.0, 1.0)), std::acos(std::clamp(d0.dot(dy), -1.0, 1.0)));
    halo_extent_px_ = scene_.halo_level > 0.0 ? 7.0 * scene_.halo_scale_height_m / a_ / k_ / pixel_angle_rad_ : 0.0;
    if (!scene_.texture_path.empty()) {
      cv::Mat t;
      std::string error;
      internal::ImageCodecs().read(scene_.texture_path.c_str(), cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH, &t, &error);
      if (t.empty())
        throw ScenarioError(sc.source + ": field 'scene.texture': cannot read image " + scene_.texture_path +
                            (error.empty() ? "" : ": " + error) +
                            (scene_.texture_map == TextureMap::kEarth
                                 ? " (the sample scenarios use Debian's xplanet-images: scripts/setup-deps)"
                                 : ""));
      texture_ = SurfaceBrightness(t, scene_.texture_map, visible_);
    }
    cloud_level_ = visible_ ? scene_.clouds.visible_level : scene_.clouds.infrared_level;
  }

  // Unit ECEF direction of a (true, uncropped) pixel position.
  Eigen::Vector3d Ray(const Eigen::Vector2d& pixel) const {
    Eigen::Vector3d r = sensor_.ViewDirectionFromPixel(pixel);
    r.y() *= eps_;
    return ecef_from_sensor_ * r.normalized();
  }

  // The same ray from precomputed sines and cosines of CGMS scan angles.
  Eigen::Vector3d RayFromScanTrig(Sweep sweep, double sx, double cx, double sy, double cy) const {
    Eigen::Vector3d r =
        sweep == Sweep::kY ? Eigen::Vector3d(sx * cy, sy, cx * cy) : Eigen::Vector3d(sx, cx * sy, cx * cy);
    r.y() *= eps_;
    return ecef_from_sensor_ * r.normalized();
  }

  // Approximate signed distance (pixels) from the apparent limb: > 0 in space.
  double LimbDistancePx(const Eigen::Vector3d& d) const {
    const Eigen::Vector3d ds = d.cwiseProduct(inv_scale_);
    const double od = o_.dot(ds);
    if (od >= 0.0) return 1e9;  // looking away from the body
    const double rho2 = oo_ - od * od / ds.squaredNorm();
    return (std::sqrt(std::max(rho2, 0.0)) - 1.0) / k_ / pixel_angle_rad_;
  }

  // Scene radiance along the ray; *hit tells whether it met the (apparent) body.
  double Radiance(const Eigen::Vector3d& d, bool* hit = nullptr, double* sun_cosine = nullptr) const {
    const Eigen::Vector3d ds = d.cwiseProduct(inv_scale_);
    const double od = o_.dot(ds), dd = ds.squaredNorm();
    const double disc = od * od - dd * (oo_ - 1.0);
    if (disc < 0.0 || od >= 0.0) {
      if (hit) *hit = false;
      double value = scene_.space_level;
      if (scene_.halo_level > 0.0 && od < 0.0) {
        const double tangent_height_m = (std::sqrt(oo_ - od * od / dd) - 1.0) * a_;
        value += scene_.halo_level * std::exp(-tangent_height_m / scene_.halo_scale_height_m);
      }
      return value;
    }
    if (hit) *hit = true;
    const double l = (-od - std::sqrt(disc)) / dd;
    const Eigen::Vector3d x = p0_ + l * d;
    const Eigen::Vector3d normal =
        Eigen::Vector3d(x.x() / (a_ * a_), x.y() / (a_ * a_), x.z() / (b_ * b_)).normalized();
    double value = 0.0;
    if (visible_) {
      const double c = normal.dot(sun_);
      if (sun_cosine) *sun_cosine = c;
      value = scene_.night_level + scene_.disk_level * TextureFactor(x) * std::max(0.0, c);
    } else {
      const double mu = std::clamp(-normal.dot(d), 0.0, 1.0);
      value = scene_.disk_level * (1.0 - scene_.limb_darkening * (1.0 - mu)) * TextureFactor(x);
    }
    return value;
  }

  // Surface texture under the clouds.
  double TextureFactor(const Eigen::Vector3d& x) const {
    const double surface = SurfaceFactor(x);
    if (clouds_.empty()) return surface;
    const double c = clouds_.Opacity(x);
    return surface * (1.0 - c) + cloud_level_ * c;
  }

  double SurfaceFactor(const Eigen::Vector3d& x) const {
    if (texture_.empty()) return 1.0;
    const double lon = std::atan2(x.y(), x.x());
    const double lat = std::atan2(x.z() * a_ * a_, b_ * b_ * std::hypot(x.x(), x.y()));
    // Bilinear, wrapping in longitude and clamping in latitude.
    const double u = (lon + kPi) / (2 * kPi) * texture_.cols - 0.5;
    const double v = std::clamp((kPi / 2 - lat) / kPi * texture_.rows - 0.5, 0.0, texture_.rows - 1.0);
    const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
    const double fu = u - u0, fv = v - v0;
    auto at = [&](int uu, int vv) {
      uu = ((uu % texture_.cols) + texture_.cols) % texture_.cols;
      vv = std::clamp(vv, 0, texture_.rows - 1);
      return static_cast<double>(texture_.at<float>(vv, uu));
    };
    const double t = (1 - fv) * ((1 - fu) * at(u0, v0) + fu * at(u0 + 1, v0)) +
                     fv * ((1 - fu) * at(u0, v0 + 1) + fu * at(u0 + 1, v0 + 1));
    return 1.0 - scene_.texture_strength + scene_.texture_strength * t;
  }

  bool has_texture() const { return !texture_.empty() || !clouds_.empty(); }
  double halo_extent_px() const { return halo_extent_px_; }

 private:
  const SceneOptions& scene_;
  internal::CloudField clouds_;
  double cloud_level_ = 1.0;
  const SensorModel& sensor_;
  double eps_;
  Eigen::Vector3d p0_;
  Eigen::Matrix3d ecef_from_sensor_;
  Eigen::Vector3d sun_;
  bool visible_;
  double a_ = 0, b_ = 0, oo_ = 0, k_ = 0, pixel_angle_rad_ = 0, halo_extent_px_ = 0;
  Eigen::Vector3d inv_scale_, o_;
  cv::Mat texture_;
};

// The rays of one image row: pixel centres and the N x N sample grid. For the
// CGMS model the scan angles are separable (x from the column, y from the
// line), so their sines and cosines are computed once per column and per
// row instead of once per sample; other models go through the sensor.
class RowRays {
 public:
  RowRays(const TrueView& view, const SensorModel& sensor, int n, int width, int first_column)
      : view_(view),
        cgms_(dynamic_cast<const CgmsGeosSensor*>(&sensor)),
        n_(n),
        width_(width),
        first_column_(first_column) {
    for (int k = 0; k < n_; ++k) offsets_.push_back((k + 0.5) / n_ - 0.5);
    offsets_.push_back(0.0);  // the centre, last
  }

  // Row of output pixels whose centres look at true line `line`, columns shifted by `column_shift`.
  void SetRow(double line, double column_shift) {
    line_ = line;
    if (!cgms_) {
      column_shift_ = column_shift;
      return;
    }
    if (!columns_ready_ || column_shift != column_shift_) {
      column_shift_ = column_shift;
      columns_ready_ = true;
      const size_t k = offsets_.size();
      col_sin_.resize(static_cast<size_t>(width_) * k);
      col_cos_.resize(col_sin_.size());
      for (int i = 0; i < width_; ++i) {
        for (size_t a = 0; a < k; ++a) {
          const double x = cgms_->ScanAnglesFromPixel({first_column_ + i + column_shift_ + offsets_[a], 0.0}).x();
          col_sin_[static_cast<size_t>(i) * k + a] = std::sin(x);
          col_cos_[static_cast<size_t>(i) * k + a] = std::cos(x);
        }
      }
    }
    row_sin_.clear();
    row_cos_.clear();
    for (const double b : offsets_) {
      const double y = cgms_->ScanAnglesFromPixel({0.0, line_ + b}).y();
      row_sin_.push_back(std::sin(y));
      row_cos_.push_back(std::cos(y));
    }
  }

  Eigen::Vector2d Centre(int i) const { return {first_column_ + i + column_shift_, line_}; }
  Eigen::Vector3d CentreRay(int i) const { return Sample(i, n_, n_); }
  // Sample (a, b) of pixel i; a, b in [0, n), or n for the centre.
  Eigen::Vector3d Sample(int i, int a, int b) const {
    if (!cgms_)
      return view_.Ray(Centre(i) + Eigen::Vector2d(offsets_[static_cast<size_t>(a)], offsets_[static_cast<size_t>(b)]));
    const size_t k = offsets_.size(), ia = static_cast<size_t>(i) * k + static_cast<size_t>(a);
    return view_.RayFromScanTrig(cgms_->parameters().sweep, col_sin_[ia], col_cos_[ia],
                                 row_sin_[static_cast<size_t>(b)], row_cos_[static_cast<size_t>(b)]);
  }

 private:
  const TrueView& view_;
  const CgmsGeosSensor* cgms_;
  int n_, width_, first_column_;
  std::vector<double> offsets_;
  double line_ = 0.0, column_shift_ = 0.0;
  bool columns_ready_ = false;
  std::vector<double> col_sin_, col_cos_, row_sin_, row_cos_;
};

// Integrates one pixel footprint (see the header): analytic limb coverage,
// N x N samples where the scene varies within the pixel.
class PixelIntegrator {
 public:
  PixelIntegrator(const TrueView& view, const RenderOptions& render)
      : view_(view),
        n_(render.supersampling),
        everywhere_(render.supersample_everywhere),
        analytic_(render.analytic_limb) {}

  struct Result {
    double value = 0.0;
    bool centre_hit = false;
    double sun_cosine = 0.0;
  };

  Result Integrate(const RowRays& rays, int i) const {
    Result r;
    const Eigen::Vector2d c = rays.Centre(i);
    const Eigen::Vector3d d = rays.CentreRay(i);
    const double f = view_.LimbDistancePx(d);
    const double centre_value = view_.Radiance(d, &r.centre_hit, &r.sun_cosine);
    if (std::abs(f) < kLimbBandPx) {
      r.value = analytic_ ? LimbPixel(rays, i, c, f) : GridMean(rays, i);
    } else if (n_ > 1 && (everywhere_ || (r.centre_hit && view_.has_texture() && std::abs(f) < kTextureGridPx) ||
                          (!r.centre_hit && f < view_.halo_extent_px() + kLimbBandPx))) {
      r.value = GridMean(rays, i);
    } else {
      r.value = centre_value;
    }
    return r;
  }

 private:
  double GridMean(const RowRays& rays, int i) const {
    double sum = 0.0;
    for (int a = 0; a < n_; ++a)
      for (int b = 0; b < n_; ++b) sum += view_.Radiance(rays.Sample(i, a, b));
    return sum / (n_ * n_);
  }

  double LimbPixel(const RowRays& rays, int pixel, const Eigen::Vector2d& c, double f) const {
    constexpr double h = 0.5;
    const double fx = (view_.LimbDistancePx(view_.Ray(c + Eigen::Vector2d(h, 0))) -
                       view_.LimbDistancePx(view_.Ray(c - Eigen::Vector2d(h, 0)))) /
                      (2 * h);
    const double fy = (view_.LimbDistancePx(view_.Ray(c + Eigen::Vector2d(0, h))) -
                       view_.LimbDistancePx(view_.Ray(c - Eigen::Vector2d(0, h)))) /
                      (2 * h);
    const Eigen::Vector2d grad(fx, fy);
    const double g = grad.norm();
    const Eigen::Vector2d normal = grad / g;  // toward space
    const double s = f / g;                   // signed distance of the centre, > 0 in space
    const double inside_share = HalfPlaneShare(-s, normal);
    double in_sum = 0.0, out_sum = 0.0;
    int in_count = 0, out_count = 0;
    for (int a = 0; a < n_; ++a) {
      for (int b = 0; b < n_; ++b) {
        bool hit = false;
        const double v = view_.Radiance(rays.Sample(pixel, a, b), &hit);
        (hit ? in_sum : out_sum) += v;
        ++(hit ? in_count : out_count);
      }
    }
    constexpr double kStep = 0.02;  // px beyond the edge, to sample a side no grid point fell on
    const double in_value = in_count > 0 ? in_sum / in_count : view_.Radiance(view_.Ray(c - normal * (s + kStep)));
    const double out_value = out_count > 0 ? out_sum / out_count : view_.Radiance(view_.Ray(c - normal * (s - kStep)));
    return inside_share * in_value + (1.0 - inside_share) * out_value;
  }

  const TrueView& view_;
  int n_;
  bool everywhere_;
  bool analytic_;
};

Ellipse ReferenceAsEllipse(const ReferenceEllipse& r) {
  return {Eigen::Vector2d::Zero(), r.semi_major_m, r.semi_minor_m, 0.0};
}

EllipseRecord FitRecord(const std::vector<Eigen::Vector2d>& points, const std::string& what) {
  const auto conic = FitConicAlgebraic(points);
  const auto ellipse = conic ? EllipseFromConic(*conic) : std::nullopt;
  if (!ellipse) throw ScenarioError("simulator: the true " + what + " is not an ellipse (is the disk in view?)");
  EllipseRecord r;
  r.ellipse = *ellipse;
  for (const auto& p : points) r.max_deviation = std::max(r.max_deviation, std::abs(SampsonDistance(*ellipse, p)));
  return r;
}

nlohmann::ordered_json EllipseJson(const EllipseRecord& r, const char* unit) {
  nlohmann::ordered_json j = internal::EllipseJson(r.ellipse, unit);
  j["max_deviation_" + std::string(unit)] = r.max_deviation;
  return j;
}

nlohmann::ordered_json AnglesJson(const RollPitchYaw& a) {
  return {{"roll_arcsec", ArcsecFromRad(a.roll_rad)},
          {"pitch_arcsec", ArcsecFromRad(a.pitch_rad)},
          {"yaw_arcsec", ArcsecFromRad(a.yaw_rad)}};
}

}  // namespace

void DiskScenario::Check() const {
  auto fail = [&](const std::string& field, const std::string& msg) {
    throw ScenarioError(source + ": field '" + field + "': " + msg);
  };
  if (render.bits != 8 && render.bits != 16) fail("render.bits", "expected 8 or 16");
  if (render.supersampling < 1 || render.supersampling > 16) fail("render.supersampling", "expected 1 to 16");
  if (!(truth.scale_epsilon > 0.5 && truth.scale_epsilon < 2.0)) fail("truth.scale_epsilon", "expected (0.5, 2)");
  if (crop) {
    const auto& c = *crop;
    if (c.column < 0 || c.line < 0 || c.width_px < 1 || c.height_px < 1 || c.column + c.width_px > nominal.width_px ||
        c.line + c.height_px > nominal.height_px)
      fail("crop", "the window must lie inside the " + std::to_string(nominal.width_px) + " x " +
                       std::to_string(nominal.height_px) + " image");
    if (nominal.scans.lines_per_scan > 0 && c.line % nominal.scans.lines_per_scan != 0)
      fail("crop.line", "must be a multiple of lines_per_scan (" + std::to_string(nominal.scans.lines_per_scan) +
                            ") so scans keep their boundaries");
  }
  const std::uint64_t rendered = crop ? std::uint64_t(crop->width_px) * std::uint64_t(crop->height_px)
                                      : std::uint64_t(nominal.width_px) * std::uint64_t(nominal.height_px);
  if (rendered > kMaxImagePixels)
    fail(crop ? "crop" : "metadata.image", "the image to render has " + std::to_string(rendered) +
                                               " pixels, more than the limit of " + std::to_string(kMaxImagePixels) +
                                               " (limbus/io/limits.h): crop it");

  const int scans = nominal.scans.lines_per_scan > 0
                        ? (nominal.height_px + nominal.scans.lines_per_scan - 1) / nominal.scans.lines_per_scan
                        : 1;
  if (static_cast<int>(truth.scan_offsets_px.size()) > scans)
    fail("truth.scan_offsets_px", "has " + std::to_string(truth.scan_offsets_px.size()) +
                                      " entries but the image has " + std::to_string(scans) + " scans");
  if (!truth.scan_offsets_px.empty() && truth.scan_offset_sigma_px > 0)
    fail("truth.scan_offset_sigma_px", "give either scan_offsets_px or scan_offset_sigma_px, not both");
}

namespace {

TrueState ReadTruth(const ScenarioReader& t) {
  TrueState truth;
  t.RejectUnknown({"roll_arcsec", "pitch_arcsec", "yaw_arcsec", "distance_error_m", "scale_epsilon", "scan_offsets_px",
                   "scan_offset_sigma_px"});
  const auto angle = InRange(-36000.0, 36000.0);  // +-10 deg
  truth.attitude_error.roll_rad = RadFromArcsec(t.NumberOr("roll_arcsec", 0, angle));
  truth.attitude_error.pitch_rad = RadFromArcsec(t.NumberOr("pitch_arcsec", 0, angle));
  truth.attitude_error.yaw_rad = RadFromArcsec(t.NumberOr("yaw_arcsec", 0, angle));
  truth.distance_error_m = t.NumberOr("distance_error_m", 0, InRange(-1e6, 1e6));
  truth.scale_epsilon = t.NumberOr("scale_epsilon", 1.0, InRange(0.9, 1.1));
  truth.scan_offset_sigma_px = t.NumberOr("scan_offset_sigma_px", 0, InRange(0, 10));
  if (t.Has("scan_offsets_px")) {
    for (const auto& e : t.Array("scan_offsets_px", 1 << 20))
      truth.scan_offsets_px.push_back(t.PairAt(e, InRange(-50, 50)));
  }
  return truth;
}

void ReadScene(const ScenarioReader& s, const std::filesystem::path& base_dir, SceneOptions* out) {
  auto& o = *out;
  s.RejectUnknown({"space_level", "disk_level", "limb_darkening", "night_level", "atmosphere_height_m", "halo_level",
                   "halo_scale_height_m", "texture", "texture_map", "texture_strength", "clouds", "stars",
                   "star_level"});
  o.space_level = s.NumberOr("space_level", o.space_level, InRange(0, 1));
  o.disk_level = s.NumberOr("disk_level", o.disk_level, InRange(0, 1));
  o.limb_darkening = s.NumberOr("limb_darkening", o.limb_darkening, InRange(0, 1));
  o.night_level = s.NumberOr("night_level", o.night_level, InRange(0, 1));
  o.atmosphere_height_m = s.NumberOr("atmosphere_height_m", o.atmosphere_height_m, InRange(0, 200e3));
  o.halo_level = s.NumberOr("halo_level", o.halo_level, InRange(0, 1));
  o.halo_scale_height_m = s.NumberOr("halo_scale_height_m", o.halo_scale_height_m, InRange(1, 200e3));
  if (s.Has("texture")) o.texture_path = (base_dir / s.String("texture")).string();
  if (s.Has("texture_map"))
    o.texture_map = s.String("texture_map", {"grey", "earth"}) == "earth" ? TextureMap::kEarth : TextureMap::kGrey;
  o.texture_strength = s.NumberOr("texture_strength", o.texture_strength, InRange(0, 1));
  if (const auto c = s.OptionalChild("clouds")) {
    c->RejectUnknown({"cover", "infrared_level", "visible_level", "smallest_km", "largest_km"});
    o.clouds.cover = c->NumberOr("cover", o.clouds.cover, InRange(0, 0.99));
    o.clouds.infrared_level = c->NumberOr("infrared_level", o.clouds.infrared_level, InRange(0, 1));
    o.clouds.visible_level = c->NumberOr("visible_level", o.clouds.visible_level, InRange(0, 1));
    o.clouds.smallest_km = c->NumberOr("smallest_km", o.clouds.smallest_km, InRange(0.5, 1000));
    o.clouds.largest_km = c->NumberOr("largest_km", o.clouds.largest_km, InRange(o.clouds.smallest_km, 20000));
  }
  o.stars = s.IntegerOr("stars", 0, 0, 100000);
  o.star_level = s.NumberOr("star_level", o.star_level, InRange(0, 1));
}

}  // namespace

DiskScenario ParseDiskScenario(std::string_view json_text, const std::string& source,
                               const std::filesystem::path& base_dir) {
  const nlohmann::json doc = ScenarioReader::ParseText(std::string(json_text), source);
  if (!doc.is_object()) throw ScenarioError(source + ": expected a JSON object at the top level");
  const ScenarioReader root(doc, source);
  root.RejectUnknown(
      {"format", "version", "comment", "metadata", "band", "utc", "seed", "truth", "scene", "noise", "render", "crop"});
  if (root.String("format") != kScenarioFormat)
    root.Fail("format", std::string("\"") + kScenarioFormat + "\"", doc["format"]);
  root.Integer("version", 1, 1);

  DiskScenario sc;
  sc.source = source;
  const nlohmann::json& meta = root.Raw("metadata");
  try {
    if (meta.is_string()) {
      const std::filesystem::path path = base_dir / meta.get<std::string>();
      sc.nominal = LoadImageMetadata(path);
    } else if (meta.is_object()) {
      sc.nominal = internal::ParseImageMetadataJson(meta, source + " (metadata)");
    } else {
      root.Fail("metadata", "a path to a metadata file or a metadata object", meta);
    }
  } catch (const MetadataError& e) {
    throw ScenarioError(source + ": field 'metadata': " + e.what());
  }
  if (root.Has("band"))
    sc.nominal.band = root.String("band", {"visible", "infrared"}) == "visible" ? Band::kVisible : Band::kInfrared;
  if (root.Has("utc")) {
    try {
      sc.nominal.utc = UtcTime::Parse(root.String("utc"));
    } catch (const std::invalid_argument& e) {
      root.FailMessage("utc", e.what());
    }
  }
  sc.seed = static_cast<std::uint64_t>(root.NumberOr("seed", 1, InRange(0, 9007199254740992.0)));

  if (const auto t = root.OptionalChild("truth")) sc.truth = ReadTruth(*t);
  if (const auto s = root.OptionalChild("scene")) ReadScene(*s, base_dir, &sc.scene);
  if (const auto n = root.OptionalChild("noise")) {
    n->RejectUnknown({"impulse_share", "additive_sigma", "multiplicative_sigma", "clutter"});
    sc.noise.impulse_share = n->NumberOr("impulse_share", 0, InRange(0, 0.5));
    sc.noise.additive_sigma = n->NumberOr("additive_sigma", 0, InRange(0, 1));
    sc.noise.multiplicative_sigma = n->NumberOr("multiplicative_sigma", 0, InRange(0, 1));
    if (n->Has("clutter")) {
      for (const auto& e : n->Array("clutter", 1000)) {
        const ScenarioReader c = n->Element(e);
        c.RejectUnknown({"position_angle_deg", "size_px", "level"});
        sc.noise.clutter.push_back({c.Number("position_angle_deg", InRange(-360, 360)),
                                    c.NumberOr("size_px", 3.0, InRange(0.5, 500)),
                                    c.NumberOr("level", 1.0, InRange(0, 1))});
      }
    }
  }
  if (const auto r = root.OptionalChild("render")) {
    r->RejectUnknown({"bits", "supersampling", "supersample_everywhere", "psf_sigma_px"});
    sc.render.bits = r->IntegerOr("bits", 16, 8, 16);
    if (sc.render.bits != 8 && sc.render.bits != 16) r->FailMessage("bits", "expected 8 or 16");
    sc.render.supersampling = r->IntegerOr("supersampling", 4, 1, 16);
    sc.render.supersample_everywhere = r->BoolOr("supersample_everywhere", false);
    sc.render.psf_sigma_px = r->NumberOr("psf_sigma_px", 0, InRange(0, 50));
  }
  if (const auto c = root.OptionalChild("crop")) {
    c->RejectUnknown({"column", "line", "width_px", "height_px"});
    CropWindow w;
    w.column = c->Integer("column", 0, sc.nominal.width_px - 1);
    w.line = c->Integer("line", 0, sc.nominal.height_px - 1);
    w.width_px = c->Integer("width_px", 1, sc.nominal.width_px - w.column);
    w.height_px = c->Integer("height_px", 1, sc.nominal.height_px - w.line);
    sc.crop = w;
  }
  sc.Check();
  return sc;
}

DiskScenario LoadDiskScenario(const std::filesystem::path& path) {
  return ParseDiskScenario(internal::ReadTextFile<ScenarioError>(path, "scenario file"), path.string(),
                           path.parent_path());
}

namespace {

// One simulation, step by step in the order the random draws are made: scan
// offsets, the render, stars, clutter, the sensor (PSF, noise, quantisation),
// impulses, then the truth ellipses (no draws).
class DiskSimulation {
 public:
  DiskSimulation(const DiskScenario& sc, const ProgressCallback& progress)
      : sc_(sc),
        progress_(progress),
        rng_(sc.seed),
        nominal_(sc.nominal),
        crop_(sc.crop.value_or(CropWindow{0, 0, sc.nominal.width_px, sc.nominal.height_px})) {}

  SimulatedDisk Run() {
    DrawScanOffsets();
    SetTrueState();
    const ImagingGeometry true_geometry = truth().true_metadata.Geometry();
    const TrueView view(sc_, true_geometry, truth().sun_direction_in_ecef);
    cv::Mat radiance = Render(view, true_geometry);
    Report("disturbances", 0.0);
    AddStars(view, radiance);
    AddClutter(view, true_geometry, radiance);
    cv::Mat image = SensorImage(radiance);
    AddImpulses(image);
    Report("disturbances", 1.0);
    Report("truth", 0.0);
    TruthEllipses(true_geometry);
    Report("truth", 1.0);
    // The nominal metadata of the output image.
    out_.metadata = nominal_;
    out_.metadata.width_px = crop_.width_px;
    out_.metadata.height_px = crop_.height_px;
    if (crop_.column != 0 || crop_.line != 0)
      out_.metadata.sensor = CroppedSensor(*nominal_.sensor, crop_.column, crop_.line);
    out_.image = image;
    return out_;
  }

 private:
  DiskTruth& truth() { return out_.truth; }
  void Report(const std::string& stage, double fraction) const {
    if (progress_) progress_(stage, fraction);
  }
  Eigen::Vector2d OffsetOfLine(int line) const {
    return offsets_[static_cast<size_t>(nominal_.scans.ScanOfLine(line))];
  }
  // Limb distance at an output pixel, through its scan offset.
  double LimbDistanceAt(const TrueView& view, const Eigen::Vector2d& p) const {
    const int line = std::clamp(static_cast<int>(std::lround(p.y())) + crop_.line, 0, nominal_.height_px - 1);
    return view.LimbDistancePx(view.Ray(p + Eigen::Vector2d(crop_.column, crop_.line) + OffsetOfLine(line)));
  }

  void DrawScanOffsets() {
    truth().state = sc_.truth;
    const int lines_per_scan = nominal_.scans.lines_per_scan;
    const int scan_count = lines_per_scan > 0 ? (nominal_.height_px + lines_per_scan - 1) / lines_per_scan : 1;
    offsets_.assign(static_cast<size_t>(scan_count), Eigen::Vector2d::Zero());
    for (size_t i = 0; i < sc_.truth.scan_offsets_px.size(); ++i) offsets_[i] = sc_.truth.scan_offsets_px[i];
    if (sc_.truth.scan_offset_sigma_px > 0) {
      for (auto& o : offsets_) o = sc_.truth.scan_offset_sigma_px * Eigen::Vector2d(rng_.Gaussian(), rng_.Gaussian());
      truth().state.scan_offsets_px = offsets_;
    }
  }

  void SetTrueState() {
    ImageMetadata true_meta = nominal_;
    SatelliteState& s = true_meta.satellite;
    s.position_in_ecef_m *=
        (nominal_.satellite.distance_m() + sc_.truth.distance_error_m) / nominal_.satellite.distance_m();
    s.attitude.roll_rad += sc_.truth.attitude_error.roll_rad;
    s.attitude.pitch_rad += sc_.truth.attitude_error.pitch_rad;
    s.attitude.yaw_rad += sc_.truth.attitude_error.yaw_rad;
    truth().true_metadata = true_meta;
    truth().true_distance_m = s.distance_m();
    truth().sun_direction_in_ecef = SunDirectionInEcef(nominal_.utc);
    truth().sun_satellite_angle_rad = SunSatelliteAngle(s.position_in_ecef_m, truth().sun_direction_in_ecef);
  }

  cv::Mat Render(const TrueView& view, const ImagingGeometry& true_geometry) {
    const PixelIntegrator integrator(view, sc_.render);
    RowRays rays(view, true_geometry.sensor(), sc_.render.supersampling, crop_.width_px, crop_.column);
    cv::Mat radiance(crop_.height_px, crop_.width_px, CV_32F);
    long long disk = 0, lit = 0;
    Report("render", 0.0);
    const int step = std::max(1, crop_.height_px / 20);
    for (int j = 0; j < crop_.height_px; ++j) {
      const int line = j + crop_.line;
      const Eigen::Vector2d off = OffsetOfLine(line);
      float* row = radiance.ptr<float>(j);
      rays.SetRow(line + off.y(), off.x());
      for (int i = 0; i < crop_.width_px; ++i) {
        const auto r = integrator.Integrate(rays, i);
        row[i] = static_cast<float>(r.value);
        if (r.centre_hit) {
          ++disk;
          if (nominal_.band != Band::kVisible || r.sun_cosine > 0.0) ++lit;
        }
      }
      if ((j + 1) % step == 0) Report("render", static_cast<double>(j + 1) / crop_.height_px);
    }
    Report("render", 1.0);
    truth().disk_pixels = disk;
    truth().lit_share = disk > 0 ? static_cast<double>(lit) / static_cast<double>(disk) : 0.0;
    return radiance;
  }

  // Stars: scene content, before the PSF, away from the limb and its halo.
  void AddStars(const TrueView& view, cv::Mat& radiance) {
    for (int attempt = 0; truth().stars_placed < sc_.scene.stars && attempt < 100 * sc_.scene.stars; ++attempt) {
      const int i = static_cast<int>(rng_.Below(static_cast<std::uint64_t>(crop_.width_px)));
      const int j = static_cast<int>(rng_.Below(static_cast<std::uint64_t>(crop_.height_px)));
      if (LimbDistanceAt(view, Eigen::Vector2d(i, j)) < 4.0 + view.halo_extent_px()) continue;
      radiance.at<float>(j, i) = std::max(radiance.at<float>(j, i), static_cast<float>(sc_.scene.star_level));
      ++truth().stars_placed;
    }
  }

  // Limb clutter: squares centred on the limb at the given position angles.
  void AddClutter(const TrueView& view, const ImagingGeometry& true_geometry, cv::Mat& radiance) {
    if (sc_.noise.clutter.empty()) return;
    // Disk centre in output pixels: the ray to the body centre.
    const Eigen::Vector3d to_centre =
        true_geometry.ecef_from_sensor().transpose() * (-truth().true_metadata.satellite.position_in_ecef_m);
    Eigen::Vector3d nominal_dir = to_centre;
    nominal_dir.y() /= sc_.truth.scale_epsilon;
    const auto centre_px = true_geometry.sensor().PixelFromViewDirection(nominal_dir);
    if (!centre_px) throw ScenarioError(sc_.source + ": field 'noise.clutter': the disk centre is not in view");
    const Eigen::Vector2d c0 = *centre_px - Eigen::Vector2d(crop_.column, crop_.line);
    for (const auto& clutter : sc_.noise.clutter) {
      const Eigen::Vector2d u(std::cos(RadFromDeg(clutter.position_angle_deg)),
                              std::sin(RadFromDeg(clutter.position_angle_deg)));
      double lo = 0.0, hi = 2.0 * std::max(nominal_.width_px, nominal_.height_px);
      for (int k = 0; k < 80; ++k) {
        const double mid = 0.5 * (lo + hi);
        (LimbDistanceAt(view, c0 + mid * u) < 0.0 ? lo : hi) = mid;
      }
      const Eigen::Vector2d at = c0 + lo * u;
      truth().clutter_centres_px.push_back(at);
      const double half = 0.5 * clutter.size_px;
      for (int j = static_cast<int>(std::floor(at.y() - half)); j <= static_cast<int>(std::ceil(at.y() + half)); ++j) {
        for (int i = static_cast<int>(std::floor(at.x() - half)); i <= static_cast<int>(std::ceil(at.x() + half));
             ++i) {
          if (i < 0 || j < 0 || i >= crop_.width_px || j >= crop_.height_px) continue;
          if (std::abs(i - at.x()) > half || std::abs(j - at.y()) > half) continue;
          radiance.at<float>(j, i) = std::max(radiance.at<float>(j, i), static_cast<float>(clutter.level));
        }
      }
    }
  }

  // The sensor: PSF, additive and multiplicative noise, quantisation.
  cv::Mat SensorImage(cv::Mat& radiance) {
    if (sc_.render.psf_sigma_px > 0.0) cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), sc_.render.psf_sigma_px);
    const double max_dn = sc_.render.bits == 16 ? 65535.0 : 255.0;
    cv::Mat image(crop_.height_px, crop_.width_px, sc_.render.bits == 16 ? CV_16U : CV_8U);
    const bool noisy = sc_.noise.additive_sigma > 0.0 || sc_.noise.multiplicative_sigma > 0.0;
    for (int j = 0; j < crop_.height_px; ++j) {
      const float* in = radiance.ptr<float>(j);
      for (int i = 0; i < crop_.width_px; ++i) {
        double v = static_cast<double>(in[i]);
        if (noisy)
          v = v * (1.0 + sc_.noise.multiplicative_sigma * rng_.Gaussian()) + sc_.noise.additive_sigma * rng_.Gaussian();
        const double dn = std::clamp(std::round(v * max_dn), 0.0, max_dn);
        if (sc_.render.bits == 16)
          image.at<std::uint16_t>(j, i) = static_cast<std::uint16_t>(dn);
        else
          image.at<std::uint8_t>(j, i) = static_cast<std::uint8_t>(dn);
      }
    }
    return image;
  }

  // Salt-and-pepper impulses on exactly impulse_share of the pixels (Robert Floyd's sampling).
  void AddImpulses(cv::Mat& image) {
    const auto total = static_cast<std::uint64_t>(crop_.width_px) * static_cast<std::uint64_t>(crop_.height_px);
    const auto impulses =
        static_cast<std::uint64_t>(std::llround(sc_.noise.impulse_share * static_cast<double>(total)));
    truth().impulse_pixels = static_cast<long long>(impulses);
    if (impulses == 0) return;
    std::unordered_set<std::uint64_t> chosen;
    chosen.reserve(impulses * 2);
    std::vector<std::uint64_t> order;
    order.reserve(impulses);
    for (std::uint64_t k = total - impulses; k < total; ++k) {
      const std::uint64_t t = rng_.Below(k + 1);
      const std::uint64_t pick = chosen.insert(t).second ? t : (chosen.insert(k), k);
      order.push_back(pick);
    }
    for (const std::uint64_t idx : order) {
      const int j = static_cast<int>(idx / static_cast<std::uint64_t>(crop_.width_px));
      const int i = static_cast<int>(idx % static_cast<std::uint64_t>(crop_.width_px));
      const bool salt = rng_.Uniform() < 0.5;
      if (sc_.render.bits == 16)
        image.at<std::uint16_t>(j, i) = salt ? 65535 : 0;
      else
        image.at<std::uint8_t>(j, i) = salt ? 255 : 0;
    }
  }

  // The image pixel whose scan looks at the ECEF point x (through the scan offsets).
  std::optional<Eigen::Vector2d> ImagePixel(const ImagingGeometry& true_geometry, const Eigen::Vector3d& x) const {
    const Eigen::Vector3d& p0 = out_.truth.true_metadata.satellite.position_in_ecef_m;
    Eigen::Vector3d d = true_geometry.ecef_from_sensor().transpose() * (x - p0);
    d.y() /= sc_.truth.scale_epsilon;
    const auto p = true_geometry.sensor().PixelFromViewDirection(d);
    if (!p) return std::nullopt;
    Eigen::Vector2d q = *p;
    for (int k = 0; k < 4; ++k) {
      const int line = std::clamp(static_cast<int>(std::lround(q.y())), 0, nominal_.height_px - 1);
      q = *p - OffsetOfLine(line);
    }
    return q;
  }

  void TruthEllipses(const ImagingGeometry& true_geometry) {
    const ImagingGeometry nominal_geometry = nominal_.Geometry();
    const Eigen::Vector3d p0 = truth().true_metadata.satellite.position_in_ecef_m;
    const BodyEllipsoid apparent_body(nominal_.body.equatorial_radius_m() + sc_.scene.atmosphere_height_m,
                                      nominal_.body.polar_radius_m() + sc_.scene.atmosphere_height_m, "apparent");
    std::vector<Eigen::Vector2d> body_aux, apparent_aux, apparent_px;
    for (const auto& x : LimbTangencyPoints(nominal_.body, p0, 3600)) {
      const auto q = ImagePixel(true_geometry, x);
      if (q) body_aux.push_back(*nominal_geometry.AuxFromPixel(*q));
    }
    for (const auto& x : LimbTangencyPoints(apparent_body, p0, 3600)) {
      const auto q = ImagePixel(true_geometry, x);
      if (!q) continue;
      apparent_aux.push_back(*nominal_geometry.AuxFromPixel(*q));
      apparent_px.push_back(*q - Eigen::Vector2d(crop_.column, crop_.line));
    }
    DiskTruth& t = truth();
    t.reference_aux_m = {ReferenceAsEllipse(nominal_geometry.reference()), 0.0};
    t.body_limb_aux_m = FitRecord(body_aux, "body limb");
    t.apparent_limb_aux_m = FitRecord(apparent_aux, "apparent limb");
    t.apparent_limb_px = FitRecord(apparent_px, "apparent limb in pixels");
    t.roll_arcsec = ArcsecFromRad(sc_.truth.attitude_error.roll_rad);
    t.pitch_arcsec = ArcsecFromRad(sc_.truth.attitude_error.pitch_rad);
    t.yaw_arcsec = ArcsecFromRad(sc_.truth.attitude_error.yaw_rad);
    t.altitude_m = sc_.truth.distance_error_m;
    t.scale_epsilon = sc_.truth.scale_epsilon;
  }

  const DiskScenario& sc_;
  const ProgressCallback& progress_;
  Rng rng_;
  const ImageMetadata& nominal_;
  const CropWindow crop_;
  std::vector<Eigen::Vector2d> offsets_;
  SimulatedDisk out_;
};

}  // namespace

SimulatedDisk SimulateDisk(const DiskScenario& sc, const ProgressCallback& progress) {
  sc.Check();
  return DiskSimulation(sc, progress).Run();
}

std::string DiskTruth::ToJson() const {
  nlohmann::ordered_json j;
  j["format"] = kTruthFormat;
  j["version"] = 1;
  nlohmann::ordered_json st;
  st["attitude_error"] = AnglesJson(state.attitude_error);
  st["true_attitude"] = AnglesJson(true_metadata.satellite.attitude);
  st["distance_error_m"] = state.distance_error_m;
  st["true_distance_m"] = true_distance_m;
  st["scale_epsilon"] = state.scale_epsilon;
  nlohmann::ordered_json offsets = nlohmann::ordered_json::array();
  for (const auto& o : state.scan_offsets_px) offsets.push_back({o.x(), o.y()});
  st["scan_offsets_px"] = offsets;
  j["true_state"] = st;
  j["corrections"] = {{"pitch_arcsec", pitch_arcsec},
                      {"roll_arcsec", roll_arcsec},
                      {"yaw_arcsec", yaw_arcsec},
                      {"altitude_m", altitude_m},
                      {"scale_epsilon", scale_epsilon}};
  j["reference_ellipse_aux"] = EllipseJson(reference_aux_m, "m");
  j["body_limb_ellipse_aux"] = EllipseJson(body_limb_aux_m, "m");
  j["apparent_limb_ellipse_aux"] = EllipseJson(apparent_limb_aux_m, "m");
  j["apparent_limb_ellipse_image"] = EllipseJson(apparent_limb_px, "px");
  j["sun"] = {{"direction_ecef", {sun_direction_in_ecef.x(), sun_direction_in_ecef.y(), sun_direction_in_ecef.z()}},
              {"sun_satellite_angle_deg", DegFromRad(sun_satellite_angle_rad)}};
  j["lit_share"] = lit_share;
  j["disk_pixels"] = disk_pixels;
  j["impulse_pixels"] = impulse_pixels;
  j["stars_placed"] = stars_placed;
  nlohmann::ordered_json clutter = nlohmann::ordered_json::array();
  for (const auto& c : clutter_centres_px) clutter.push_back({c.x(), c.y()});
  j["clutter_centres_px"] = clutter;
  return j.dump(2) + "\n";
}

void CheckImageFileExtension(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".png" && ext != ".tif" && ext != ".tiff")
    throw InputError(path.string() + ": unsupported image type '" + ext + "' (use .png, .tif or .tiff)");
}

void WriteImage(const cv::Mat& image, const std::filesystem::path& path) {
  CheckImageFileExtension(path);
  std::string error;
  if (!internal::ImageCodecs().write(path.string().c_str(), &image, &error))
    throw InputError(path.string() + ": cannot write the image: " + error);
}

}  // namespace limbus
