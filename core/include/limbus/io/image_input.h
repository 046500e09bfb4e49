// limbus/io/image_input.h -- any image limbus reads, recognised by its content:
// PNG or TIFF (navigation from a sidecar), HRIT/LRIT segments of JMA or
// EUMETSAT (plain or bzip2), GOES-R ABI netCDF, SEVIRI native (VIS/IR),
// Himawari Standard Data segments (plain or bzip2). For the operational formats
// the navigation comes from the file and each value says where it came from.
//
// The pixels come out as an 8- or 16-bit grey image with the disk brighter
// than space: JMA infrared counts, which fall as the temperature rises, are
// turned round by the data function's direction (and the report says so).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/io/metadata.h"

namespace limbus {

enum class ImageFormat { kPngOrTiff, kHrit, kNetcdf, kSeviriNative, kHimawariHsd, kUnknown };
std::string ToString(ImageFormat format);
// From the first bytes (bzip2 is looked into), or the name ".nat" for a SEVIRI
// native file without its ASCII archive header; kUnknown when nothing matches.
ImageFormat DetectImageFormat(const std::filesystem::path& path);

// One navigation value and where it came from, e.g.
// {"satellite.subsatellite_lon_deg", "0", "SEVIRI prologue ProjectionDescription.LongitudeOfSSP"}.
struct NavigationSource {
  std::string field, value, from;
};

// Memory a reader may reuse from one image to the next, so that a batch does
// not allocate, page-fault and zero a full frame for every image (`limbus
// batch` keeps one for each worker thread; one thread at a time may use it).
// The SEVIRI native reader takes it.
class ReadBuffers {
 public:
  // A rows x cols CV_16UC1 image, every pixel 0. The memory of the last one
  // when nothing else holds that image any longer, with only the pixels
  // written into it zeroed again (MarkWritten); new memory otherwise.
  cv::Mat ZeroImage16(int rows, int cols);
  // Into the image ZeroImage16 last gave only these spans of each line were
  // written (without this call: any pixel may have been).
  void MarkWritten(std::vector<LineSpans> spans);
  // A byte buffer to read into, its contents unspecified, and back when done
  // with it (its capacity is kept for the next image).
  std::vector<unsigned char> TakeBytes() { return std::move(bytes_); }
  void GiveBackBytes(std::vector<unsigned char> bytes) { bytes_ = std::move(bytes); }

 private:
  cv::Mat image_;
  std::optional<std::vector<LineSpans>> written_;  // nullopt: any pixel of image_ may be non-zero
  std::vector<unsigned char> bytes_;
};

struct ImageInput {
  cv::Mat image;                                  // CV_8U or CV_16U, disk brighter than space
  std::optional<ImageMetadata> metadata;          // derived from the file; nullopt for PNG/TIFF
  ImageFormat container = ImageFormat::kUnknown;  // the kind of file read
  std::string format;                             // in detail: "JMA HRIT", "EUMETSAT HRIT", "PNG/TIFF"
  std::string channel;                            // the channel read from a multi-channel file, else empty
  // The satellite as the file names it: "Meteosat-9 (MSG2)" (EUMETSAT's
  // spacecraft id), "GOES-16" (platform_ID); for JMA HRIT, which names none,
  // "JMA (Himawari/MTSAT) at 140.70E". Empty for PNG/TIFF and GeoTIFF.
  std::string platform;
  // The imager the file implies: "SEVIRI" (an MSG spacecraft), "ABI" (GOES-R
  // L1b), "AHI" (JMA's bands B01-B16); empty when the file does not tell.
  std::string instrument;
  // The nominal time the file is filed under (a fleet's slot): SEVIRI's
  // repeat cycle start (HRIT name; native TrueRepeatCycleStart to the
  // minute), JMA's observation slot (HRIT name), GOES-R's
  // time_coverage_start; nullopt when the file has none.
  std::optional<UtcTime> slot_utc;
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
  // Optional: memory to reuse from the last image read with it (ReadBuffers).
  ReadBuffers* buffers = nullptr;
};

// Reads the image files of one image: one PNG/TIFF, one netCDF, one SEVIRI
// native file, the Himawari Standard Data segments of one band and time, or
// the HRIT segments of one image in any order (with a SEVIRI
// prologue and epilogue among them or beside them). InputError (exit 2)
// naming the file and the reason for anything else: mixed images, a missing
// segment between two given ones, a compressed segment, an unknown format.
ImageInput ReadImageInput(const std::vector<std::filesystem::path>& files, const ReadOptions& options = {});

// The pixels only (for the viewer), from the same files.
cv::Mat ReadImagePixels(const std::vector<std::filesystem::path>& files, const ReadOptions& options = {});

}  // namespace limbus
