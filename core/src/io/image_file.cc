#include "limbus/io/image_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/common/errors.h"

namespace limbus {

cv::Mat ReadGreyImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such image file");
  cv::Mat im = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (im.empty()) throw InputError(path.string() + ": cannot read the image (expected an 8- or 16-bit PNG or TIFF)");
  if (im.channels() == 3 || im.channels() == 4)
    cv::cvtColor(im, im, im.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  if (im.depth() != CV_8U && im.depth() != CV_16U)
    throw InputError(path.string() + ": unsupported pixel type (expected 8- or 16-bit unsigned grey)");
  return im;
}

}  // namespace limbus
