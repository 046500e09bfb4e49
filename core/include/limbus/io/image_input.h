// limbus/io/image_input.h -- any image limbus reads, recognised by its content:
// PNG or TIFF (navigation from a sidecar), HRIT/LRIT segments of JMA or
// EUMETSAT (plain or bzip2), GOES-R ABI netCDF, SEVIRI native (VIS/IR). For the operational formats
// the navigation comes from the file and each value says where it came from.
//
// The pixels come out as an 8- or 16-bit grey image with the disk brighter
// than space: JMA infrared counts, which fall as the temperature rises, are
// turned round by the data function's direction (and the report says so).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/io/metadata.h"

namespace limbus {

enum class ImageFormat { kPngOrTiff, kHrit, kNetcdf, kSeviriNative, kUnknown };
std::string ToString(ImageFormat format);
// From the first bytes (bzip2 is looked into), or the name ".nat" for a SEVIRI
// native file without its ASCII archive header; kUnknown when nothing matches.
ImageFormat DetectImageFormat(const std::filesystem::path& path);

// One navigation value and where it came from, e.g.
// {"satellite.subsatellite_lon_deg", "0", "SEVIRI prologue ProjectionDescription.LongitudeOfSSP"}.
struct NavigationSource {
  std::string field, value, from;
};

// One image line's wanted pixels: up to two column spans [begin, end).
struct LineSpans {
  std::array<std::pair<int, int>, 2> spans{};
  int count = 0;
};

struct ImageInput {
  cv::Mat image;                                           // CV_8U or CV_16U, disk brighter than space
  std::optional<ImageMetadata> metadata;                   // derived from the file; nullopt for PNG/TIFF
  std::string format;                                      // e.g. "JMA HRIT", "EUMETSAT HRIT", "PNG/TIFF"
  std::string channel;                                     // the channel read from a multi-channel file, else empty
  std::vector<std::string> files;                          // the files read, in line order
  std::vector<NavigationSource> navigation;                // where each derived value came from
  std::vector<std::string> notes;                          // what was applied, assumed or left out
  std::optional<Eigen::Vector3d> actual_satellite_ecef_m;  // from an orbit record, when there is one
  // Only ReadOptions::wanted's pixels were read; every other pixel is 0.
  bool wanted_only = false;
};

struct ReadOptions {
  // A SEVIRI native file holds several channels: the VIS/IR one to read
  // ("IR_108" when empty). Other formats hold one: a channel given for them
  // is an InputError.
  std::string channel;
  // Optional: the pixels wanted, per image line, from the file's own
  // metadata (for the disk pipeline, its limb band: PipelineWantedPixels), or
  // nullopt for all. A reader that can skip the rest reads these and leaves
  // every other pixel 0 (ImageInput::wanted_only): the GOES-R netCDF reader
  // by rectangles of whole chunks, the SEVIRI native reader by unpacking
  // only those spans of each line. The others read everything.
  std::function<std::optional<std::vector<LineSpans>>(const ImageMetadata&)> wanted;
};

// Reads the image files of one image: one PNG/TIFF, one netCDF, one SEVIRI
// native file, or the HRIT segments of one image in any order (with a SEVIRI
// prologue and epilogue among them or beside them). InputError (exit 2)
// naming the file and the reason for anything else: mixed images, a missing
// segment between two given ones, a compressed segment, an unknown format.
ImageInput ReadImageInput(const std::vector<std::filesystem::path>& files, const ReadOptions& options = {});

// The pixels only (for the viewer), from the same files.
cv::Mat ReadImagePixels(const std::vector<std::filesystem::path>& files, const ReadOptions& options = {});

}  // namespace limbus
