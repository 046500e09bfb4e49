// limbus/disk/segmentation.h -- SPEC 1.4: segmentation of disk and space.
//
// The theoretical space share eta_k of the examined pixels comes from the
// nominal geometry (corrected by the lit share in visible bands, where the
// unlit disk looks like space); the threshold b_P = (b_min + b_max) / 2
// brackets it in their histogram by +-epsilon. O_d is the bright 8-connected
// region of the disk, O_k the dark 4-connected regions that reach space (the
// frame's border, or the band's outer edge); every other pixel is flagged. The
// levels of space and of the disk just inside the limb are the medians of the
// pixels 3 px either side of the O_d/O_k boundary.
//
// Examined pixels: by default only the limb band, the annulus where the limb
// can lie given the a-priori pointing and distance (criterion (16)) widened by
// the atmosphere and the edge locator's reach -- about a tenth of a SEVIRI
// full disk. Inside the band's inner edge lies disk, outside its outer edge
// space; O_d is every bright component that reaches the inner edge (they join
// through the disk), O_k every dark one that reaches the outer edge. When the
// band cannot be drawn (the model limb behind the sensor), holds no disk, or
// the limb found comes within a few pixels of its edge (pointing or distance
// off by more than their uncertainties), the full frame is segmented as the
// paper does (O_d the largest bright region) and the summary says why.
// In the band the limb may lie anywhere within (16)'s range, so epsilon must
// bracket the share that range sweeps -- most of the band; b_max then falls in
// the disk's bright part, and dark disk near the limb (cold cloud tops) would
// be space. There b_min and b_max come instead from the pixels that are
// surely space (beyond the range and the atmosphere margin) and surely disk
// (inside the range): see SegmentationSummary::threshold_source.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/common/errors.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/image_metadata.h"
#include "limbus/geometry/imaging_geometry.h"

namespace limbus {

// Pixel labels of Segmentation::Label.
enum PixelLabel : std::uint8_t { kFlaggedPixel = 0, kSpacePixel = 1, kDiskPixel = 2 };

// The pixels examined: per image line at most two column spans, stored
// compactly (one byte per pixel, span by span, line by line).
class PixelRegion {
 public:
  // Columns [lo, hi] (inclusive) inside the band's outer and inner curves on
  // one line; an empty range has hi < lo. Not clipped to the frame.
  struct Line {
    int outer_lo = 0, outer_hi = -1, inner_lo = 0, inner_hi = -1;
  };
  struct Span {
    int begin = 0, end = 0;  // columns [begin, end), inside the frame
    std::size_t offset = 0;  // storage index of column `begin`
  };

  PixelRegion() = default;
  static PixelRegion FullFrame(int width, int height);
  // `lines` has one entry per image line.
  static PixelRegion Band(int width, int height, std::vector<Line> lines);

  int width() const { return width_; }
  int height() const { return height_; }
  bool full_frame() const { return full_frame_; }
  std::size_t size() const { return size_; }
  int SpanCount(int n) const { return span_count_[static_cast<std::size_t>(n)]; }
  const Span& SpanAt(int n, int k) const { return spans_[static_cast<std::size_t>(n)][static_cast<std::size_t>(k)]; }
  const Line& LineAt(int n) const { return lines_[static_cast<std::size_t>(n)]; }
  // Storage index of (m, n); -1 outside the region or the frame.
  long long Index(int m, int n) const {
    if (m < 0 || n < 0 || m >= width_ || n >= height_) return -1;
    const auto& s = spans_[static_cast<std::size_t>(n)];
    for (int k = 0; k < span_count_[static_cast<std::size_t>(n)]; ++k) {
      const Span& sp = s[static_cast<std::size_t>(k)];
      if (m >= sp.begin && m < sp.end) return static_cast<long long>(sp.offset) + (m - sp.begin);
    }
    return -1;
  }
  // Outside the band's outer curve (space side) or inside its inner curve
  // (disk side); neither for a pixel in the region or off the frame.
  bool BeyondOuter(int m, int n) const;
  bool WithinInner(int m, int n) const;

 private:
  void BuildSpans();
  int width_ = 0, height_ = 0;
  bool full_frame_ = true;
  std::vector<Line> lines_;
  std::vector<std::array<Span, 2>> spans_;
  std::vector<std::uint8_t> span_count_;
  std::size_t size_ = 0;
};

struct SegmentationOptions {
  // Share of pixels either side of eta_k; <= 0: a 2-pixel band along the model limb.
  double epsilon = 0.0;
  // Visible images with less of the disk lit than this are "night" (DiskPipelineError).
  double min_lit_share = 0.03;
  // Half-width of the limb band on the auxiliary plane, m, about the nominal
  // limb; <= 0: segment the full frame.
  double band_half_width_m = 0.0;
  // How far (16) lets the limb move from the nominal one, m on the auxiliary
  // plane (the centre offset R_c plus the radius range). In the band the share
  // of space is uncertain by the pixels that movement sweeps, and epsilon
  // brackets that (in the full frame the paper's 2-pixel band does: a shift
  // there changes little of the frame's share).
  double limb_position_range_m = 0.0;
  // Beyond that range, how far the atmosphere may still show (m on the
  // auxiliary plane): band pixels further out than range + margin are surely
  // space, those further in than the range surely disk.
  double atmosphere_margin_m = 0.0;
};

struct SegmentationSummary {
  double eta_model = 0.0;  // theoretical space share eta_k
  double eta_used = 0.0;   // after the lit-share correction (visible)
  double lit_share_model = 1.0;
  double epsilon = 0.0;
  double b_min = 0.0, b_max = 0.0, threshold = 0.0;  // b_P
  // How they were found: "share bracket" (the paper's: b_min, b_max the values
  // at eta -+ epsilon of the examined pixels, b_P halfway), or in the band
  // "sure pixels" (b_min the 99th percentile of the surely-space pixels, b_max
  // the 2nd of the surely-disk ones, b_P a quarter of the way, used when the
  // share bracket's b_P lies above that b_max: a disk with dark clouds or a
  // cold polar limb puts the bracket's b_max in its bright part).
  std::string threshold_source = "share bracket";
  double space_level = 0.0, limb_level = 0.0;  // medians: space, disk pixels at the limb
  double edge_level = 0.0;                     // b_n used for the edge points
  long long disk_pixels = 0;                   // area of O_d among the examined pixels
  long long flagged_pixels = 0;                // neither O_k nor O_d
  std::string region = "full frame";           // "limb band" or "full frame"
  std::string region_note;                     // why the full frame, when a band was asked for
  double band_half_width_px = 0.0;             // at the first polygon vertex; 0 for the full frame
  long long region_pixels = 0;                 // pixels examined
};

struct Segmentation {
  SegmentationSummary summary;
  PixelRegion region;
  std::vector<std::uint8_t> labels;  // per region pixel: PixelLabel, | kNearBoundaryBit
  Eigen::Vector2d disk_centroid_px = Eigen::Vector2d::Zero();

  static constexpr std::uint8_t kNearBoundaryBit = 0x80;
  // kFlaggedPixel outside the region.
  std::uint8_t Label(int m, int n) const {
    const long long i = region.Index(m, n);
    return i < 0 ? static_cast<std::uint8_t>(kFlaggedPixel)
                 : static_cast<std::uint8_t>(labels[static_cast<std::size_t>(i)] & ~kNearBoundaryBit);
  }
  // Within 2 px (chessboard) of both O_k and O_d.
  bool NearBoundary(int m, int n) const {
    const long long i = region.Index(m, n);
    return i >= 0 && (labels[static_cast<std::size_t>(i)] & kNearBoundaryBit) != 0;
  }
};

// The limb band SegmentDiskAndSpace segments with these options, from the
// metadata alone; nullopt when it would take the full frame whatever the
// pixels (options.band_half_width_m <= 0, or no band in this geometry). It can
// still take the full frame when the pixels show no disk in the band.
std::optional<PixelRegion> LimbBandRegion(const ImageMetadata& metadata, const ImagingGeometry& geometry,
                                          const BodyEllipsoid& apparent, const SegmentationOptions& options);

// `apparent` is the body the limb belongs to (raised by the limb height).
// DiskPipelineError when the model puts no disk in the frame, the image is a
// night image, or no bright region of about the expected size exists.
Segmentation SegmentDiskAndSpace(const cv::Mat& image, const ImageMetadata& metadata, const ImagingGeometry& geometry,
                                 const BodyEllipsoid& apparent, const SegmentationOptions& options);

// The index of the pixel whose centre is nearest to x (a half away from zero,
// as std::lround) for x > -0.5; -1 for any smaller, huge or NaN x, an index
// outside every frame. Without lround's library call: the edge stage makes
// 220 000 of them on a SEVIRI disk.
inline int NearestPixelIndex(double x) { return x > -0.5 && x < 2.0e9 ? static_cast<int>(x + 0.5) : -1; }

// An 8- or 16-bit image's value at column m, line n.
inline double PixelValue(const cv::Mat& image, int m, int n) {
  return image.depth() == CV_16U ? static_cast<double>(image.at<std::uint16_t>(n, m))
                                 : static_cast<double>(image.at<std::uint8_t>(n, m));
}

}  // namespace limbus
