// limbus/disk_simulator.h -- synthetic full-disk images with known truth.
//
// Renders the body seen from the satellite through limbus's own sensor models
// with a TRUE state (attitude errors, distance error, line-scale error eps,
// per-scan offsets) while writing the NOMINAL metadata the pipeline is given,
// plus a truth record whose `corrections` are exactly what the disk pipeline
// should report (SPEC 1.8; sign: correction = true - nominal).
//
// Pixel integration. A pixel is the mean of the scene over its square
// footprint. The limb, the one discontinuity, is integrated analytically:
// the signed distance s of the pixel centre to the apparent limb and the
// limb's normal n give the covered share of the square exactly for a straight
// edge (the limb's curvature radius is > 1000 px, so the error is < 1e-4 px);
// the radiance on either side is the mean of an N x N grid of samples of that
// side. Smooth regions take one sample at the centre unless
// `supersample_everywhere` asks for the N x N grid there too; a texture or
// clouds ask for it within 16 px of the limb (where the edge is measured).
// tests/simulation/disk_simulator_test.cc measures the 50 % edge crossing of a flat disk
// against the true limb all around.
//
// Scene: the body ellipsoid raised by the atmosphere's limb height (the
// apparent limb); infrared: a warm disk with linear limb darkening
// L = L0 (1 - u (1 - mu)); visible: Lambertian under the Sun of the image's
// UTC time plus a night level; a soft exponential halo above the limb;
// optional equirectangular texture (grey, or a colour Earth mapped per band)
// and procedural clouds (earth_surface.h), supersampled within 16 px of the
// limb; stars in space.
// Disturbances: limb clutter, PSF (Gaussian), multiplicative and additive
// Gaussian noise, impulse (salt-and-pepper) pixels, cropping by the frame.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/geometry/conic.h"
#include "limbus/io/metadata.h"

namespace limbus {

class ScenarioError : public InputError {
 public:
  using InputError::InputError;
};

// How a surface image becomes brightness: its grey value, or (kEarth) the
// band's brightness derived from a colour picture of the Earth
// (core/src/simulation/earth_surface.h).
enum class TextureMap { kGrey, kEarth };

// Procedural clouds (fractal noise on the sphere), cold in infrared, bright in
// the visible; none when cover is 0.
struct CloudOptions {
  double cover = 0.0;            // share of the sphere under cloud, [0, 1)
  double infrared_level = 0.45;  // brightness factor of an opaque cloud top in infrared
  double visible_level = 0.9;    // ... in visible bands
  double smallest_km = 4.0;      // finest scale of the field
  double largest_km = 4000.0;    // coarsest
};

struct SceneOptions {
  double space_level = 0.02;         // radiance of empty space, share of full scale [0, 1]
  double disk_level = 0.75;          // IR: radiance at mu = 1; visible: albedo under an overhead Sun
  double limb_darkening = 0.3;       // IR: linear coefficient u in [0, 1]
  double night_level = 0.03;         // visible: radiance of the unlit side
  double atmosphere_height_m = 0.0;  // apparent limb height above the body, >= 0
  double halo_level = 0.0;           // halo radiance just above the apparent limb
  double halo_scale_height_m = 6000.0;
  std::string texture_path;  // equirectangular grey image, lon -180..180, lat 90..-90
  TextureMap texture_map = TextureMap::kGrey;
  double texture_strength = 0.5;  // radiance *= 1 - strength + strength * texture
  CloudOptions clouds;            // over the surface: factor = texture (1 - opacity) + level opacity
  int stars = 0;                  // stars in space, none touching the disk
  double star_level = 0.9;
};

struct LimbClutter {
  double position_angle_deg = 0.0;  // at the disk centre, from +column toward +line
  double size_px = 3.0;             // side of the bright square centred on the limb
  double level = 1.0;
};

struct NoiseOptions {
  double impulse_share = 0.0;         // share of pixels set to 0 or full scale, [0, 0.5]
  double additive_sigma = 0.0;        // share of full scale
  double multiplicative_sigma = 0.0;  // relative
  std::vector<LimbClutter> clutter;
};

struct RenderOptions {
  int bits = 16;          // 8 or 16
  int supersampling = 4;  // N of the N x N sample grid, 1..16
  bool supersample_everywhere = false;
  // Integrate the limb analytically (true) or with the N x N grid only, for
  // comparison: a 4 x 4 grid alone leaves up to 0.11 px of edge error.
  bool analytic_limb = true;
  double psf_sigma_px = 0.0;  // Gaussian point-spread function, 0 = none
};

struct CropWindow {
  int column = 0, line = 0, width_px = 0, height_px = 0;
};

struct TrueState {
  RollPitchYaw attitude_error;                   // true = nominal + error, angle by angle
  double distance_error_m = 0.0;                 // true distance = nominal + error
  double scale_epsilon = 1.0;                    // true scan function: r_y times eps (SPEC 1.8)
  std::vector<Eigen::Vector2d> scan_offsets_px;  // per scan: (column, line) where it really looks
  double scan_offset_sigma_px = 0.0;             // or drawn per scan with this sigma
};

struct DiskScenario {
  std::string source = "<memory>";
  ImageMetadata nominal;  // before cropping
  TrueState truth;
  SceneOptions scene;
  NoiseOptions noise;
  RenderOptions render;
  std::optional<CropWindow> crop;
  std::uint64_t seed = 1;

  void Check() const;  // throws ScenarioError naming the field
};

DiskScenario LoadDiskScenario(const std::filesystem::path& path);
DiskScenario ParseDiskScenario(std::string_view json_text, const std::string& source,
                               const std::filesystem::path& base_dir = ".");

struct EllipseRecord {
  Ellipse ellipse;
  double max_deviation = 0.0;  // largest distance of the true limb from the fitted ellipse
};

struct DiskTruth {
  TrueState state;              // with the per-scan offsets actually used
  ImageMetadata true_metadata;  // nominal with the true attitude and position (uncropped)
  double true_distance_m = 0.0;
  EllipseRecord reference_aux_m;      // nominal reference ellipse (9)
  EllipseRecord body_limb_aux_m;      // the body's limb, through the nominal geometry
  EllipseRecord apparent_limb_aux_m;  // the apparent limb (with the atmosphere): what the image shows
  EllipseRecord apparent_limb_px;     // the same in output image pixels (not exactly an ellipse)
  Eigen::Vector3d sun_direction_in_ecef = Eigen::Vector3d::Zero();
  double sun_satellite_angle_rad = 0.0;
  double lit_share = 1.0;  // share of disk pixels (centre ray on the body) that are lit
  long long disk_pixels = 0;
  long long impulse_pixels = 0;
  int stars_placed = 0;
  std::vector<Eigen::Vector2d> clutter_centres_px;
  // The values the disk pipeline's report should give.
  double pitch_arcsec = 0.0, roll_arcsec = 0.0, yaw_arcsec = 0.0, altitude_m = 0.0, scale_epsilon = 1.0;

  std::string ToJson() const;
};

struct SimulatedDisk {
  cv::Mat image;           // CV_16UC1 or CV_8UC1
  ImageMetadata metadata;  // nominal, after cropping: what the pipeline is given
  DiskTruth truth;
};

// stage name and share done in [0, 1]; called a few times per stage.
using ProgressCallback = std::function<void(const std::string& stage, double fraction)>;

SimulatedDisk SimulateDisk(const DiskScenario& scenario, const ProgressCallback& progress = {});

// Writes PNG or TIFF by the file's extension; throws InputError on failure.
void WriteImage(const cv::Mat& image, const std::filesystem::path& path);
// InputError unless the path ends .png, .tif or .tiff (what WriteImage writes).
void CheckImageFileExtension(const std::filesystem::path& path);

}  // namespace limbus
