#include "limbus/io/image_file.h"

#include <cstring>
#include <fstream>
#include <utility>

#include <opencv2/imgcodecs.hpp>  // cv::IMREAD_UNCHANGED only: the codecs are loaded when needed (io/image_codecs.h)
#include <opencv2/imgproc.hpp>

#include "io/image_codecs.h"
#include "limbus/common/errors.h"
#include "limbus/io/limits.h"

namespace limbus {
namespace {

// A PNG's width and height from its IHDR chunk (bytes 16-23), before any pixel is decoded.
void CheckPngSize(const unsigned char* head, size_t size, const std::string& source) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size < 24 || std::memcmp(head, kSignature, 8) != 0 || std::memcmp(head + 12, "IHDR", 4) != 0) return;
  auto be32 = [&](int at) {
    return (std::uint32_t{head[at]} << 24) | (std::uint32_t{head[at + 1]} << 16) | (std::uint32_t{head[at + 2]} << 8) |
           std::uint32_t{head[at + 3]};
  };
  const std::uint64_t width = be32(16), height = be32(20);
  if (width * height > kMaxImagePixels)
    throw InputError(source + ": the PNG header says " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels, more than the limit of " + std::to_string(kMaxImagePixels) + " (limbus/io/limits.h)");
}

// Only PNG and TIFF reach a decoder: OpenCV would hand other bytes to whichever
// of its codecs claims them, and some abort on hostile input (the fuzzer found
// its DICOM reader asserting on a file with "DICM" at byte 128).
void CheckPngOrTiff(const unsigned char* head, size_t size, const std::string& source) {
  if (!LooksLikePngOrTiff(head, size))
    throw InputError(source +
                     ": not a PNG or TIFF file (by its first bytes); limbus reads 8- or 16-bit grey PNG or TIFF");
}

// Colour to grey; anything but 8 or 16 bits unsigned is refused.
cv::Mat ToGrey(cv::Mat im, const std::string& source) {
  if (im.empty()) throw InputError(source + ": cannot read the image (expected an 8- or 16-bit PNG or TIFF)");
  if (im.channels() == 3 || im.channels() == 4)
    cv::cvtColor(im, im, im.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  if (im.channels() != 1 || (im.depth() != CV_8U && im.depth() != CV_16U))
    throw InputError(source + ": unsupported pixel type (expected 8- or 16-bit unsigned grey)");
  return im;
}

}  // namespace

bool LooksLikePngOrTiff(const unsigned char* head, std::size_t size) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const bool png = size >= 8 && std::memcmp(head, kPng, 8) == 0;
  const bool tiff = size >= 4 && (std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0);
  return png || tiff;
}

cv::Mat ReadGreyImage(const std::filesystem::path& path) {
  const std::string source = path.string();
  if (!std::filesystem::exists(path)) throw InputError(source + ": no such image file");
  RequireRegularFile(path, "image file");
  {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[24] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    CheckPngOrTiff(head, static_cast<size_t>(in.gcount()), source);
    CheckPngSize(head, static_cast<size_t>(in.gcount()), source);
  }
  cv::Mat image;
  std::string error;
  if (!internal::ImageCodecs().read(source.c_str(), cv::IMREAD_UNCHANGED, &image, &error))
    throw InputError(source + ": cannot decode the image: " + error);
  return ToGrey(std::move(image), source);
}

cv::Mat DecodeGreyImage(const std::vector<unsigned char>& bytes, const std::string& source) {
  CheckPngOrTiff(bytes.data(), bytes.size(), source);
  CheckPngSize(bytes.data(), bytes.size(), source);
  cv::Mat image;
  std::string error;
  if (!internal::ImageCodecs().decode(bytes.data(), bytes.size(), cv::IMREAD_UNCHANGED, &image, &error))
    throw InputError(source + ": cannot decode the image: " + error);
  return ToGrey(std::move(image), source);
}

}  // namespace limbus
