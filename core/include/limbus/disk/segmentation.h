// limbus/disk/segmentation.h -- SPEC 1.4: segmentation of disk and space.
//
// The theoretical space share eta_k of the frame comes from the nominal
// geometry (corrected by the lit share in visible bands, where the unlit disk
// looks like space); the threshold b_P = (b_min + b_max) / 2 brackets it in
// the image histogram by +-epsilon. O_d is the largest bright 8-connected
// region, O_k the dark 4-connected regions touching the frame; every other
// pixel is flagged. The levels of space and of the disk just inside the limb
// are the medians of the pixels 3 px either side of the O_d/O_k boundary.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/common/errors.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/imaging_geometry.h"
#include "limbus/io/metadata.h"

namespace limbus {

// Pixel labels of Segmentation::labels.
enum PixelLabel : std::uint8_t { kFlaggedPixel = 0, kSpacePixel = 1, kDiskPixel = 2 };

struct SegmentationOptions {
  // Share of pixels either side of eta_k; <= 0: a 2-pixel band along the model limb.
  double epsilon = 0.0;
  // Visible images with less of the disk lit than this are "night" (DiskPipelineError).
  double min_lit_share = 0.03;
};

struct SegmentationSummary {
  double eta_model = 0.0;  // theoretical space share eta_k
  double eta_used = 0.0;   // after the lit-share correction (visible)
  double lit_share_model = 1.0;
  double epsilon = 0.0;
  double b_min = 0.0, b_max = 0.0, threshold = 0.0;  // b_P = (b_min + b_max) / 2
  double space_level = 0.0, limb_level = 0.0;        // medians: space, disk pixels at the limb
  double edge_level = 0.0;                           // b_n used for the edge points
  long long disk_pixels = 0;                         // area of O_d
  long long flagged_pixels = 0;                      // neither O_k nor O_d
};

struct Segmentation {
  SegmentationSummary summary;
  cv::Mat labels;         // CV_8U PixelLabel
  cv::Mat near_boundary;  // CV_8U: 255 within 2 px of both O_k and O_d
  Eigen::Vector2d disk_centroid_px = Eigen::Vector2d::Zero();
};

// `apparent` is the body the limb belongs to (raised by the limb height).
// DiskPipelineError when the model puts no disk in the frame, the image is a
// night image, or no bright region of about the expected size exists.
Segmentation SegmentDiskAndSpace(const cv::Mat& image, const ImageMetadata& metadata, const ImagingGeometry& geometry,
                                 const BodyEllipsoid& apparent, const SegmentationOptions& options);

// An 8- or 16-bit image's value at column m, line n.
inline double PixelValue(const cv::Mat& image, int m, int n) {
  return image.depth() == CV_16U ? static_cast<double>(image.at<std::uint16_t>(n, m))
                                 : static_cast<double>(image.at<std::uint8_t>(n, m));
}

}  // namespace limbus
