#include "limbus/io/image_input.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "io/bzip2.h"
#include "io/goes_netcdf.h"
#include "io/himawari_hsd.h"
#include "io/hrit_image.h"
#include "io/seviri_native.h"
#include "limbus/common/errors.h"
#include "limbus/io/geotiff.h"
#include "limbus/io/hrit.h"
#include "limbus/io/image_file.h"
#include "limbus/io/limits.h"

namespace limbus {
namespace {

const char* kKnownFormats =
    "PNG or TIFF (with --meta), HRIT/LRIT segments of JMA or EUMETSAT (plain or bzip2), GOES-R ABI netCDF, "
    "SEVIRI native (.nat), Himawari Standard Data (plain or bzip2)";

bool StartsWith(const unsigned char* head, std::size_t n, const char* magic, std::size_t m) {
  return n >= m && std::memcmp(head, magic, m) == 0;
}

}  // namespace

cv::Mat ReadBuffers::ZeroImage16(int rows, int cols) {
  // Held by nobody else: only this object's header counts the memory (read
  // as OpenCV changes it, atomically).
  const bool reusable = !image_.empty() && image_.u != nullptr &&
                        std::atomic_ref<int>(image_.u->refcount).load() == 1 && image_.rows == rows &&
                        image_.cols == cols && image_.type() == CV_16UC1 && image_.isContinuous();
  if (!reusable) {
    image_ = cv::Mat(rows, cols, CV_16UC1, cv::Scalar(0));
  } else if (!written_ || written_->size() != static_cast<std::size_t>(rows)) {
    image_.setTo(0);
  } else {
    for (int r = 0; r < rows; ++r) {
      const LineSpans& line = (*written_)[static_cast<std::size_t>(r)];
      auto* row = image_.ptr<std::uint16_t>(r);
      for (int k = 0; k < std::min(line.count, 2); ++k) {
        const int begin = std::clamp(line.spans[static_cast<std::size_t>(k)].first, 0, cols);
        const int end = std::clamp(line.spans[static_cast<std::size_t>(k)].second, begin, cols);
        std::fill(row + begin, row + end, std::uint16_t{0});
      }
    }
  }
  written_.reset();  // until the reader says what it wrote
  return image_;
}

void ReadBuffers::MarkWritten(std::vector<LineSpans> spans) { written_ = std::move(spans); }

std::string ToString(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPngOrTiff:
      return "PNG/TIFF";
    case ImageFormat::kHrit:
      return "HRIT";
    case ImageFormat::kNetcdf:
      return "netCDF";
    case ImageFormat::kSeviriNative:
      return "SEVIRI native";
    case ImageFormat::kHimawariHsd:
      return "Himawari Standard Data";
    case ImageFormat::kUnknown:
      break;
  }
  return "unknown";
}

ImageFormat DetectImageFormat(const std::filesystem::path& path) {
  RequireRegularFile(path, "image file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file");
  unsigned char head[128] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const auto n = static_cast<std::size_t>(in.gcount());
  if (LooksLikePngOrTiff(head, n)) return ImageFormat::kPngOrTiff;
  if (internal::LooksLikeHimawariHsd(head, n)) return ImageFormat::kHimawariHsd;
  if (StartsWith(head, n, "BZh", 3)) {  // JMA's files: HRIT segments or Himawari Standard Data within
    // bzip2 gives nothing of a block before the whole block is in: up to 900 kB compressed.
    in.clear();
    in.seekg(0);
    std::vector<unsigned char> packed(1u << 20);
    in.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(packed.size()));
    packed.resize(static_cast<std::size_t>(in.gcount()));
    const std::vector<unsigned char> inner = internal::Bunzip2Head(packed, sizeof head);
    return internal::LooksLikeHimawariHsd(inner.data(), inner.size()) ? ImageFormat::kHimawariHsd : ImageFormat::kHrit;
  }
  if (LooksLikeHrit(head, n)) return ImageFormat::kHrit;
  if (StartsWith(head, n, "CDF\x01", 4) || StartsWith(head, n, "CDF\x02", 4) || StartsWith(head, n, "CDF\x05", 4) ||
      StartsWith(head, n, "\x89HDF\r\n\x1a\n", 8))
    return ImageFormat::kNetcdf;
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (internal::LooksLikeSeviriNative(head, n) || extension == ".nat") return ImageFormat::kSeviriNative;
  return ImageFormat::kUnknown;
}

ImageInput ReadImageInput(const std::vector<std::filesystem::path>& files, const ReadOptions& options) {
  if (files.empty()) throw InputError("no image file given");
  std::vector<ImageFormat> formats;
  for (const auto& f : files) {
    if (!std::filesystem::exists(f)) throw InputError(f.string() + ": no such image file");
    if (std::filesystem::is_directory(f)) throw InputError(f.string() + ": is a folder, not an image file");
    formats.push_back(DetectImageFormat(f));
    if (formats.back() == ImageFormat::kUnknown)
      throw InputError(f.string() + ": not a format limbus reads (by its first bytes); limbus reads " + kKnownFormats);
    if (formats.back() != formats.front())
      throw InputError("mixed formats in one call: " + files.front().string() + " is " + ToString(formats.front()) +
                       ", " + f.string() + " is " + ToString(formats.back()));
  }
  // Only a native file holds several channels: a channel asked of any other
  // would be silently some other one.
  if (!options.channel.empty() && formats.front() != ImageFormat::kSeviriNative &&
      formats.front() != ImageFormat::kHrit && formats.front() != ImageFormat::kHimawariHsd)
    throw InputError("--channel " + options.channel + ": " + files.front().string() + " is " +
                     ToString(formats.front()) +
                     ", which holds one channel (--channel selects one of a SEVIRI native "
                     "file's, or the segments of one channel among HRIT files); give that channel's file instead");
  if (formats.front() != ImageFormat::kHrit && formats.front() != ImageFormat::kHimawariHsd && files.size() != 1)
    throw InputError(files[1].string() + ": one " + ToString(formats.front()) +
                     " file is one image; only HRIT and Himawari Standard Data segments are given several at a time");
  ImageInput in;
  switch (formats.front()) {
    case ImageFormat::kHrit:
      in = internal::ReadHritImage(files, options.channel);
      break;
    case ImageFormat::kNetcdf:
      in = internal::ReadGoesNetcdf(files.front(), options);
      break;
    case ImageFormat::kSeviriNative:
      in = internal::ReadSeviriNative(files.front(), options);
      break;
    case ImageFormat::kHimawariHsd:
      in = internal::ReadHimawariHsd(files, options);
      break;
    default: {
      in.image = ReadGreyImage(files.front());
      in.format = "PNG/TIFF";
      in.files = {files.front().string()};
      GeoTiffNavigation nav = ReadGeoTiffNavigation(files.front());  // a geos GeoTIFF navigates itself
      in.notes = nav.notes;
      for (const auto& [field, value, from] : nav.sources) in.navigation.push_back({field, value, from});
      if (nav.metadata && (nav.metadata->width_px != in.image.cols || nav.metadata->height_px != in.image.rows))
        throw InputError(files.front().string() + ": GDAL reads it as " + std::to_string(nav.metadata->width_px) +
                         " x " + std::to_string(nav.metadata->height_px) + " px, the image is " +
                         std::to_string(in.image.cols) + " x " + std::to_string(in.image.rows));
      if (nav.metadata) in.metadata = std::move(nav.metadata), in.format = "GeoTIFF (geos)";
    }
  }
  in.container = formats.front();
  return in;
}

cv::Mat ReadImagePixels(const std::vector<std::filesystem::path>& files, const ReadOptions& options) {
  return ReadImageInput(files, options).image;
}

}  // namespace limbus
