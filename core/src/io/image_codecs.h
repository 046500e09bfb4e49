// The image file codecs limbus takes from OpenCV's imgcodecs (PNG, TIFF,
// JPEG for textures), in a module of their own loaded on first use.
//
// Debian's libopencv_imgcodecs links GDAL and with it 140 shared libraries
// (poppler, gdcm, spatialite, PostgreSQL's client, ...); loaded with every
// `limbus` run they were two thirds of its 211 and half of its start-up
// (0.25 s of CPU on this machine, symbol lookups in the dynamic loader), paid
// by every image of a batch of HRIT, SEVIRI native or netCDF files that never
// decodes a PNG. Here only a run that reads or writes a PNG, TIFF or JPEG
// loads them.
#pragma once

#include <cstddef>
#include <string>

#include <opencv2/core.hpp>

namespace limbus::internal {

// What the module (liblimbus_codecs.so, core/src/io/image_codecs_module.cc)
// hands out. The functions never throw: false with `error` set.
struct ImageCodecsV1 {
  const char* limbus_version;  // LIMBUS_VERSION_STRING of the build that made the module
  // cv::imread, cv::imdecode and cv::imwrite; `flags` are cv::ImreadModes.
  bool (*read)(const char* path, int flags, cv::Mat* out, std::string* error);
  bool (*decode)(const unsigned char* data, std::size_t size, int flags, cv::Mat* out, std::string* error);
  bool (*write)(const char* path, const cv::Mat* image, std::string* error);
};

// The module's one symbol, a function returning its table.
inline constexpr const char* kImageCodecsEntry = "limbus_image_codecs_v1";
inline constexpr const char* kImageCodecsFile = "liblimbus_codecs.so";

// The codecs, loaded once (thread-safe) from kImageCodecsFile in the folder of
// liblimbus_core itself (the build tree's core/ or the installed libdir);
// std::runtime_error saying which file and why when it cannot be loaded or is
// another version's.
const ImageCodecsV1& ImageCodecs();

}  // namespace limbus::internal
