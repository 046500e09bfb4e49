// limbus/metadata.h -- the image metadata sidecar (JSON), its schema and its
// checks. The schema is documented field by field in docs/metadata.md; every
// sample in resources/meta/ follows it.
//
// A bad file raises MetadataError whose message names the file, the field (as
// a dotted path such as `sensor.cfac`) and the expected range, for example
//   meta.json: field 'sensor.cfac': expected a non-zero finite number, got 0
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "limbus/common/errors.h"
#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/imaging_geometry.h"
#include "limbus/geometry/satellite.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/geometry/utc_time.h"

namespace limbus {

class MetadataError : public InputError {
 public:
  using InputError::InputError;
};

enum class Band { kVisible, kInfrared };
std::string ToString(Band band);

// Which image lines belong to which scan (swath) of a scanning imager.
struct ScanStructure {
  int lines_per_scan = 0;  // 0: the whole image is one scan (frame camera)
  int overlap_lines = 0;   // lines shared on the ground by neighbouring scans, >= 0
  int ScanOfLine(int line) const { return lines_per_scan > 0 ? line / lines_per_scan : 0; }
};

struct ImageMetadata {
  std::string source = "<memory>";  // the file it came from, for messages
  int width_px = 0;
  int height_px = 0;
  Band band = Band::kInfrared;
  UtcTime utc;
  BodyEllipsoid body = BodyEllipsoid::Wgs84();
  SatelliteState satellite;
  std::shared_ptr<const SensorModel> sensor;
  ScanStructure scans;

  ImagingGeometry Geometry() const { return ImagingGeometry(body, satellite, sensor); }
  bool Contains(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width_px - 0.5 && pixel.y() < height_px - 0.5;
  }
};

ImageMetadata LoadImageMetadata(const std::filesystem::path& path);
ImageMetadata ParseImageMetadata(std::string_view json_text, const std::string& source);
// `comment`, when not empty, is written as the sidecar's "comment".
std::string ImageMetadataToJson(const ImageMetadata& metadata, const std::string& comment = "");
void SaveImageMetadata(const ImageMetadata& metadata, const std::filesystem::path& path);

}  // namespace limbus
