// Private: what the GeoTIFF and CF netCDF writers take.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "limbus/common/errors.h"
#include "limbus/geometry/image_metadata.h"

namespace limbus::internal {

// One channel of 8- or 16-bit unsigned or float pixels, of the navigation's
// size; InputError naming `path` and `what` ("a GeoTIFF") otherwise.
inline void CheckRasterForNavigation(const cv::Mat& image, const ImageMetadata& nav, const std::filesystem::path& path,
                                     const std::string& what) {
  const int depth = image.depth();
  if (image.channels() != 1 || !(depth == CV_8U || depth == CV_16U || depth == CV_32F))
    throw InputError(path.string() + ": " + what + " of one 8- or 16-bit unsigned or float channel is written; the " +
                     "image has " + std::to_string(image.channels()) + " channels of depth " + std::to_string(depth));
  if (image.cols != nav.width_px || image.rows != nav.height_px)
    throw InputError(path.string() + ": the image is " + std::to_string(image.cols) + " x " +
                     std::to_string(image.rows) + ", its navigation " + std::to_string(nav.width_px) + " x " +
                     std::to_string(nav.height_px));
}

}  // namespace limbus::internal
