#include "limbus/simulation/land_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "limbus/common/errors.h"

namespace limbus {

namespace {

// The image's pixels below the share's quantile of its non-zero pixels.
cv::Mat ColdestPixels(const cv::Mat& source, double share) {
  cv::Mat values;
  source.convertTo(values, CV_32F);
  std::vector<float> nonzero;
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (values.at<float>(y, x) != 0.0f) nonzero.push_back(values.at<float>(y, x));
  cv::Mat mask(values.size(), CV_8U, cv::Scalar(0));
  if (nonzero.empty()) return mask;
  const size_t k = std::min(nonzero.size() - 1, static_cast<size_t>(share * static_cast<double>(nonzero.size())));
  std::nth_element(nonzero.begin(), nonzero.begin() + static_cast<long>(k), nonzero.end());
  const float limit = nonzero[k];
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x) {
      const float v = values.at<float>(y, x);
      mask.at<unsigned char>(y, x) = v != 0.0f && v < limit ? 1 : 0;
    }
  return mask;
}

}  // namespace

cv::Mat RenderLandScene(const ImageMetadata& truth, const LandMask& mask, const LandSceneOptions& o) {
  if (!(o.blur_sigma_px > 0.0 && o.blur_sigma_px <= 10.0) || !(o.noise_sigma >= 0.0) || o.supersample < 1 ||
      o.supersample > 64)
    throw InputError("land scene: blur_sigma_px must be in (0, 10], noise_sigma >= 0, supersample in [1, 64]");
  const int w = truth.width_px, h = truth.height_px, ss = o.supersample;
  const ImagingGeometry geometry = truth.Geometry();
  // Longitude and latitude at the pixel corners; inside a pixel, bilinear.
  const int cw = w + 1;
  std::vector<Eigen::Vector2d> corner(static_cast<size_t>(cw) * (h + 1),
                                      Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (int y = 0; y <= h; ++y)
    for (int x = 0; x <= w; ++x) {
      const std::optional<Geodetic> g = geometry.GeodeticFromPixel(Eigen::Vector2d(x - 0.5, y - 0.5));
      if (g) corner[static_cast<size_t>(y) * cw + x] = Eigen::Vector2d(DegFromRad(g->lon_rad), DegFromRad(g->lat_rad));
    }
  cv::Mat image(h, w, CV_32F, cv::Scalar(0));
  cv::Mat earth(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d& c00 = corner[static_cast<size_t>(y) * cw + x];
      const Eigen::Vector2d& c10 = corner[static_cast<size_t>(y) * cw + x + 1];
      const Eigen::Vector2d& c01 = corner[static_cast<size_t>(y + 1) * cw + x];
      const Eigen::Vector2d& c11 = corner[static_cast<size_t>(y + 1) * cw + x + 1];
      if (!c00.allFinite() || !c10.allFinite() || !c01.allFinite() || !c11.allFinite()) continue;
      // The antimeridian: the corners' longitudes on one side of it.
      Eigen::Vector2d d10 = c10 - c00, d01 = c01 - c00, d11 = c11 - c00;
      for (Eigen::Vector2d* d : {&d10, &d01, &d11}) d->x() = std::remainder(d->x(), 360.0);
      const auto land_share = [&](int n) {
        int land = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const double u = (i + 0.5) / n, v = (j + 0.5) / n;
            const Eigen::Vector2d p = c00 + u * (1 - v) * d10 + (1 - u) * v * d01 + u * v * d11;
            land += mask.IsLand(p.x(), p.y()) ? 1 : 0;
          }
        return static_cast<double>(land) / (n * n);
      };
      // A coast pixel again with the fine grid: 4 x 4 points alone put a
      // straight coast's edge on quarter pixels (a bias of up to 0.1 px,
      // periodic in the coast's sub-pixel phase, in the hand-made test).
      // The corners too: a coast near the pixel's border misses all 16 points.
      const int corners = mask.IsLand(c00.x(), c00.y()) + mask.IsLand(c00.x() + d10.x(), c00.y() + d10.y()) +
                          mask.IsLand(c00.x() + d01.x(), c00.y() + d01.y()) +
                          mask.IsLand(c00.x() + d11.x(), c00.y() + d11.y());
      double share = land_share(4);
      const bool pure = (share == 0.0 && corners == 0) || (share == 1.0 && corners == 4);
      if (!pure && ss > 4) share = land_share(ss);
      image.at<float>(y, x) = static_cast<float>(o.sea + share * (o.land - o.sea));
      earth.at<unsigned char>(y, x) = 1;
    }
  if (!o.clouds.empty()) {
    if (o.clouds.size() != image.size()) throw InputError("land scene: the cloud image is not the image's size");
    image.setTo(cv::Scalar(o.cloud_value), ColdestPixels(o.clouds, o.cloud_share));
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), o.blur_sigma_px, o.blur_sigma_px, cv::BORDER_REPLICATE);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_sigma);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float& v = image.at<float>(y, x);
      v = earth.at<unsigned char>(y, x) ? std::max(1.0f, static_cast<float>(static_cast<double>(v) + noise(rng)))
                                        : 0.0f;
    }
  return image;
}

}  // namespace limbus
