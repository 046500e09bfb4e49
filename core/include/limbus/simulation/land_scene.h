// limbus/simulation/land_scene.h -- an image of land and sea with a known
// navigation, for the landmark tests (issue 41): the GSHHG land mask
// (io/shorelines.h: grdlandmask, independent of the coast polylines the chips
// follow) seen through `truth`'s geometry, each pixel the mean of
// supersample^2 points, then a Gaussian blur, real clouds and white noise.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "limbus/geometry/image_metadata.h"
#include "limbus/io/shorelines.h"

namespace limbus {

struct LandSceneOptions {
  double land = 600.0, sea = 300.0;  // image units
  double blur_sigma_px = 0.7;        // Gaussian point-spread function, (0, 10] px
  double noise_sigma = 6.0;          // white, after the blur, >= 0
  int supersample = 32;              // [1, 64] per axis, in pixels that are partly land (4 elsewhere)
  std::uint64_t seed = 1;
  // Clouds: where `clouds` (same size, any depth; empty: none) is non-zero and
  // below its `cloud_share` quantile of non-zero pixels (the coldest part of a
  // real infrared scene), the pixel is cloud_value before the blur.
  cv::Mat clouds;
  double cloud_share = 0.1;
  double cloud_value = 150.0;
};

// CV_32F, the metadata's size; 0 where the pixel sees no Earth.
cv::Mat RenderLandScene(const ImageMetadata& truth, const LandMask& mask, const LandSceneOptions& options);

}  // namespace limbus
