// limbus/io/image_file.h -- reading a grey image file (PNG, TIFF: what OpenCV decodes).
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace limbus {

// An 8- or 16-bit grey image (colour is converted); InputError naming the file otherwise.
cv::Mat ReadGreyImage(const std::filesystem::path& path);

}  // namespace limbus
