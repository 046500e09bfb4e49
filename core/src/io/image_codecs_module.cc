// liblimbus_codecs.so: OpenCV's imgcodecs behind the table of image_codecs.h,
// loaded by liblimbus_core on first use (image_codecs.cc).
#include <limits>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "io/image_codecs.h"
#include "limbus_config.h"

namespace {

using limbus::internal::ImageCodecsV1;

// Runs `f`, turning an exception into false and its message. (An image OpenCV
// cannot decode is an empty Mat and true: the caller says what it expected.)
template <typename F>
bool Guarded(std::string* error, F&& f) {
  try {
    return f();
  } catch (const cv::Exception& e) {
    *error = e.err + " (OpenCV)";
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

bool Read(const char* path, int flags, cv::Mat* out, std::string* error) {
  return Guarded(error, [&] {
    *out = cv::imread(path, flags);
    return true;
  });
}

bool Decode(const unsigned char* data, std::size_t size, int flags, cv::Mat* out, std::string* error) {
  if (size > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    *error = std::to_string(size) + " bytes, more than OpenCV decodes from memory";
    return false;
  }
  return Guarded(error, [&] {
    const cv::Mat bytes(1, static_cast<int>(size), CV_8U, const_cast<unsigned char*>(data));
    *out = cv::imdecode(bytes, flags);
    return true;
  });
}

bool Write(const char* path, const cv::Mat* image, std::string* error) {
  return Guarded(error, [&] {
    if (cv::imwrite(path, *image)) return true;
    *error = "OpenCV's imwrite failed";
    return false;
  });
}

const ImageCodecsV1 kCodecs{LIMBUS_VERSION_STRING, Read, Decode, Write};

}  // namespace

// const void*, the type every module entry has (limbus/common/modules.h).
extern "C" __attribute__((visibility("default"))) const void* limbus_image_codecs_v1() { return &kCodecs; }
