#include "limbus/disk/segmentation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/geometry/sun.h"

namespace limbus {
namespace {

// eta_k, the lit share and epsilon from the nominal geometry, sampled on a grid.
void ModelSpaceShare(const ImageMetadata& meta, const ImagingGeometry& geometry, const BodyEllipsoid& apparent,
                     const SegmentationOptions& o, SegmentationSummary* s) {
  const int w = meta.width_px, h = meta.height_px;
  const int step = std::max(1, std::min(w, h) / 512);
  const Eigen::Vector3d p0 = geometry.satellite().position_in_ecef_m;
  const Eigen::Vector3d sun = SunDirectionInEcef(meta.utc);
  long long samples = 0, hits = 0, lit = 0;
  for (int n = step / 2; n < h; n += step) {
    for (int m = step / 2; m < w; m += step) {
      ++samples;
      const Eigen::Vector3d d = geometry.ViewDirectionInEcef(Eigen::Vector2d(m, n));
      const auto l = apparent.IntersectRay(p0, d);
      if (!l) continue;
      ++hits;
      if (meta.band == Band::kVisible && apparent.Normal(p0 + *l * d).dot(sun) > 0.0) ++lit;
    }
  }
  if (hits == 0)
    throw DiskPipelineError(meta.source + ": the model puts no part of the disk in this image (disk out of frame)");
  s->eta_model = 1.0 - static_cast<double>(hits) / static_cast<double>(samples);
  s->lit_share_model = meta.band == Band::kVisible ? static_cast<double>(lit) / static_cast<double>(hits) : 1.0;
  if (meta.band == Band::kVisible && s->lit_share_model < o.min_lit_share) {
    std::ostringstream msg;
    msg << meta.source << ": night image: only " << std::setprecision(3) << 100 * s->lit_share_model
        << " % of the visible disk is lit at " << meta.utc.ToIso8601() << " (need " << 100 * o.min_lit_share << " %)";
    throw DiskPipelineError(msg.str());
  }
  s->eta_used = 1.0 - (1.0 - s->eta_model) * s->lit_share_model;
  const double disk_px = (1.0 - s->eta_model) * w * h;
  const double radius_px = std::sqrt(disk_px / kPi);
  s->epsilon = o.epsilon > 0 ? o.epsilon : 2.0 * 2 * kPi * radius_px / (static_cast<double>(w) * h);
}

// The histogram and b_P: b_min is the largest value below which fewer than
// eta - epsilon of the pixels lie, b_max the first above which more than
// eta + epsilon do.
void HistogramThreshold(const cv::Mat& image, SegmentationSummary* s) {
  const int w = image.cols, h = image.rows;
  const int bins = image.depth() == CV_16U ? 65536 : 256;
  std::vector<long long> hist(static_cast<size_t>(bins), 0);
  if (image.depth() == CV_16U) {
    for (int n = 0; n < h; ++n) {
      const auto* row = image.ptr<std::uint16_t>(n);
      for (int m = 0; m < w; ++m) ++hist[row[m]];
    }
  } else {
    for (int n = 0; n < h; ++n) {
      const auto* row = image.ptr<std::uint8_t>(n);
      for (int m = 0; m < w; ++m) ++hist[row[m]];
    }
  }
  const double total = static_cast<double>(w) * h;
  const double eta_min = s->eta_used - s->epsilon, eta_max = s->eta_used + s->epsilon;
  long long cum = 0;
  int b_min = 0, b_max = bins - 1;
  bool found_max = false;
  for (int b = 0; b < bins; ++b) {
    // cum = sum over b' < b here.
    if (!found_max && static_cast<double>(cum) / total > eta_max) {
      b_max = b;
      found_max = true;
    }
    cum += hist[static_cast<size_t>(b)];
    if (static_cast<double>(cum) / total < eta_min) b_min = b;  // largest b with sum_{b' <= b} < eta_min
  }
  s->b_min = b_min;
  s->b_max = b_max;
  s->threshold = 0.5 * (b_min + b_max);
}

constexpr std::uint8_t kForeground = 255;

// A full-size seed well inside the largest bright region of a 4x subsampled
// copy: a 4 x 4 block that is all foreground (an isolated noisy pixel would
// not do), else the first foreground pixel of that region; (-1, -1) for none.
cv::Point DiskSeed(const cv::Mat& binary) {
  const int w = binary.cols, h = binary.rows;
  cv::Mat small, small_labels, small_stats, small_centroids;
  cv::resize(binary, small, cv::Size(), 0.25, 0.25, cv::INTER_NEAREST);
  const int small_count =
      cv::connectedComponentsWithStats(small, small_labels, small_stats, small_centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int k = 1; k < small_count; ++k) {
    const int area = small_stats.at<int>(k, cv::CC_STAT_AREA);
    if (area > best_area) best_area = area, best = k;
  }
  cv::Point seed(-1, -1), fallback(-1, -1);
  if (best <= 0) return seed;
  for (int y = 0; y < small.rows && seed.x < 0; ++y) {
    for (int x = 0; x < small.cols && seed.x < 0; ++x) {
      if (small_labels.at<int>(y, x) != best) continue;
      bool full = true;
      for (int dy = 0; dy < 4 && full; ++dy)
        for (int dx = 0; dx < 4 && full; ++dx) {
          const int fx = std::min(w - 1, 4 * x + dx), fy = std::min(h - 1, 4 * y + dy);
          full = binary.at<std::uint8_t>(fy, fx) == kForeground;
        }
      if (full) seed = {4 * x, 4 * y};
      if (fallback.x < 0 && binary.at<std::uint8_t>(std::min(h - 1, 4 * y), std::min(w - 1, 4 * x)) == kForeground)
        fallback = {std::min(w - 1, 4 * x), std::min(h - 1, 4 * y)};
    }
  }
  return seed.x < 0 ? fallback : seed;
}

// Binary image and connected components: O_d = the largest foreground
// component (8-connected), O_k = the background components touching the
// border (4-connected); the rest is flagged. Done with flood fills on one
// 8-bit image instead of full-size 32-bit label images.
void LabelDiskAndSpace(const cv::Mat& image, const ImageMetadata& meta, Segmentation* seg) {
  SegmentationSummary& s = seg->summary;
  const int w = image.cols, h = image.rows;
  cv::Mat lab;
  cv::compare(image, cv::Scalar(s.threshold), lab, cv::CMP_GT);  // 255 where V > b_P
  int disk_area = 0;
  const cv::Point seed = DiskSeed(lab);
  if (seed.x >= 0) disk_area = cv::floodFill(lab, seed, cv::Scalar(kDiskPixel), nullptr, cv::Scalar(), cv::Scalar(), 8);
  const double expected_lit_px = (1.0 - s.eta_model) * w * h * s.lit_share_model;
  if (disk_area < 0.1 * expected_lit_px) {
    std::ostringstream msg;
    msg << meta.source << ": no disk found: the largest bright region has " << disk_area
        << " px where the model expects about " << static_cast<long long>(expected_lit_px) << " (threshold "
        << s.threshold << ")";
    throw DiskPipelineError(msg.str());
  }
  auto fill_space = [&](int m, int n) {
    if (lab.at<std::uint8_t>(n, m) == 0)
      cv::floodFill(lab, cv::Point(m, n), cv::Scalar(kSpacePixel), nullptr, cv::Scalar(), cv::Scalar(), 4);
  };
  for (int m = 0; m < w; ++m) fill_space(m, 0), fill_space(m, h - 1);
  for (int n = 0; n < h; ++n) fill_space(0, n), fill_space(w - 1, n);
  // Anything not filled is flagged (unfilled background is already 0 == kFlaggedPixel).
  long long flagged = 0, centroid_n = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int n = 0; n < h; ++n) {
    std::uint8_t* row = lab.ptr<std::uint8_t>(n);
    for (int m = 0; m < w; ++m) {
      if (row[m] == kForeground) row[m] = kFlaggedPixel;
      if (row[m] == kFlaggedPixel) ++flagged;
      if (row[m] == kDiskPixel && (m % 8 == 0) && (n % 8 == 0)) centroid += Eigen::Vector2d(m, n), ++centroid_n;
    }
  }
  seg->labels = lab;
  s.disk_pixels = disk_area;
  s.flagged_pixels = flagged;
  seg->disk_centroid_px =
      centroid_n > 0 ? Eigen::Vector2d(centroid / static_cast<double>(centroid_n)) : Eigen::Vector2d::Zero();
}

// Levels: space (O_k pixels 3 px outside the disk) and the disk at the limb
// (O_d pixels 2 px inside), sampled along rows and columns at the boundary;
// 0 where there is no such pixel.
void BoundaryLevels(const cv::Mat& image, Segmentation* seg) {
  const int w = image.cols, h = image.rows;
  const cv::Mat& labels = seg->labels;
  std::vector<double> space_values, limb_values;
  auto sample_boundary = [&](int m, int n, int dm, int dn) {
    // (m, n) in O_d next to (m + dm, n + dn) in O_k.
    const int mi = m - 2 * dm, ni = n - 2 * dn, mo = m + 3 * dm, no = n + 3 * dn;
    if (mi < 0 || ni < 0 || mi >= w || ni >= h || mo < 0 || no < 0 || mo >= w || no >= h) return;
    if (labels.at<std::uint8_t>(ni, mi) == kDiskPixel) limb_values.push_back(PixelValue(image, mi, ni));
    if (labels.at<std::uint8_t>(no, mo) == kSpacePixel) space_values.push_back(PixelValue(image, mo, no));
  };
  for (int n = 0; n < h; ++n) {
    const std::uint8_t* row = labels.ptr<std::uint8_t>(n);
    for (int m = 0; m + 1 < w; ++m) {
      if (row[m] == kDiskPixel && row[m + 1] == kSpacePixel) sample_boundary(m, n, 1, 0);
      if (row[m] == kSpacePixel && row[m + 1] == kDiskPixel) sample_boundary(m + 1, n, -1, 0);
      if (n + 1 < h) {
        const std::uint8_t below = labels.at<std::uint8_t>(n + 1, m);
        if (row[m] == kDiskPixel && below == kSpacePixel) sample_boundary(m, n, 0, 1);
        if (row[m] == kSpacePixel && below == kDiskPixel) sample_boundary(m, n + 1, 0, -1);
      }
    }
  }
  seg->summary.space_level = space_values.empty() ? 0.0 : Median(std::move(space_values));
  seg->summary.limb_level = limb_values.empty() ? 0.0 : Median(std::move(limb_values));
}

// Pixels within 2 px (chessboard) of a disk-space boundary: a 5 x 5 square
// painted around each boundary pixel (cheaper than two full-image dilations).
cv::Mat NearBoundaryBand(const cv::Mat& labels) {
  const int w = labels.cols, h = labels.rows;
  cv::Mat band = cv::Mat::zeros(h, w, CV_8U);
  auto paint = [&](int m, int n) {
    for (int y = std::max(0, n - 2); y <= std::min(h - 1, n + 2); ++y) {
      std::uint8_t* row = band.ptr<std::uint8_t>(y);
      for (int x = std::max(0, m - 2); x <= std::min(w - 1, m + 2); ++x) row[x] = 255;
    }
  };
  for (int n = 0; n < h; ++n) {
    const std::uint8_t* row = labels.ptr<std::uint8_t>(n);
    const std::uint8_t* below = n + 1 < h ? labels.ptr<std::uint8_t>(n + 1) : nullptr;
    for (int m = 0; m < w; ++m) {
      const std::uint8_t v = row[m];
      if (v == kFlaggedPixel) continue;
      if (m + 1 < w && row[m + 1] != kFlaggedPixel && row[m + 1] != v) paint(m, n), paint(m + 1, n);
      if (below && below[m] != kFlaggedPixel && below[m] != v) paint(m, n), paint(m, n + 1);
    }
  }
  return band;
}

}  // namespace

Segmentation SegmentDiskAndSpace(const cv::Mat& image, const ImageMetadata& meta, const ImagingGeometry& geometry,
                                 const BodyEllipsoid& apparent, const SegmentationOptions& options) {
  Segmentation seg;
  ModelSpaceShare(meta, geometry, apparent, options, &seg.summary);
  HistogramThreshold(image, &seg.summary);
  LabelDiskAndSpace(image, meta, &seg);
  BoundaryLevels(image, &seg);
  seg.near_boundary = NearBoundaryBand(seg.labels);
  return seg;
}

}  // namespace limbus
