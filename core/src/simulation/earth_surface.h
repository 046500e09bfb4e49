// earth_surface.h -- the textured Earth of the disk simulator (internal).
//
// A real limb's brightness changes within a few pixels along the limb: land,
// ocean, cloud. Two sources make such a scene:
// - a global surface image (equirectangular, longitude -180..180, latitude
//   90..-90), either grey (its value is the brightness factor) or a colour
//   picture of the Earth (Debian's xplanet-images ships NASA's Blue Marble,
//   2048 x 1024, /usr/share/xplanet/images/earth.jpg) from which each band's
//   brightness is derived: visible -- the picture's luminance, so the ocean
//   is dark (~0.1 of snow); infrared -- a brightness-temperature-like field:
//   ocean warm and uniform, land by its colour (bright deserts warmest), snow
//   and ice cold. A stand-in for real radiances, statistically similar in
//   what matters to the edge: contrast and its scale along the limb.
// - procedural clouds: fractal value noise on the unit sphere (octaves down
//   to `smallest_km`), thresholded to the asked cover; cold in infrared
//   (dark), bright in the visible. One field per seed.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/simulation/disk_simulator.h"

namespace limbus::internal {

// Per-band brightness factor in [0, 1] from a surface image (8 or 16 bit,
// grey or BGR): kGrey uses the grey value; kEarth the colour mapping above.
cv::Mat SurfaceBrightness(const cv::Mat& image, TextureMap map, bool visible);

class CloudField {
 public:
  CloudField() = default;
  CloudField(const CloudOptions& options, std::uint64_t seed);
  bool empty() const { return octaves_ == 0; }
  // Opacity in [0, 1] at a direction from the body's centre (need not be unit).
  double Opacity(const Eigen::Vector3d& direction) const;

 private:
  double Fractal(const Eigen::Vector3d& unit) const;
  std::uint64_t seed_ = 0;
  int octaves_ = 0;
  double base_frequency_ = 1.0;
  double threshold_ = 0.0, soft_width_ = 0.05;
};

}  // namespace limbus::internal
