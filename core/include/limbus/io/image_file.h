// limbus/io/image_file.h -- reading a grey image file (PNG, TIFF: what OpenCV decodes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace limbus {

// True when the first bytes are a PNG's or a TIFF's signature.
bool LooksLikePngOrTiff(const unsigned char* head, std::size_t size);
// An 8- or 16-bit grey image (colour is converted); InputError naming the file otherwise.
cv::Mat ReadGreyImage(const std::filesystem::path& path);
// The same from the bytes of an image file; `source` names it in messages.
cv::Mat DecodeGreyImage(const std::vector<unsigned char>& bytes, const std::string& source);

}  // namespace limbus
