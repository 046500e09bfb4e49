// limbus/geometry/image_metadata.h -- what an image is, as the methods see it:
// its size, band, time, body, satellite, sensor model and scan structure.
// The methods (disk/, targets/) take it; io/ reads and writes it (the JSON
// sidecar in io/metadata.h, documented in docs/metadata.md; the format
// readers in io/image_input.h).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "limbus/geometry/ellipsoid.h"
#include "limbus/geometry/imaging_geometry.h"
#include "limbus/geometry/satellite.h"
#include "limbus/geometry/sensor_model.h"
#include "limbus/geometry/utc_time.h"

namespace limbus {

enum class Band { kVisible, kInfrared };
inline std::string ToString(Band band) { return band == Band::kVisible ? "visible" : "infrared"; }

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

// Which way north and east point in the stored image, at the sub-satellite
// point: SEVIRI's Level 1.5 grid starts in the south-east (north down, east
// left: negative CFAC and LFAC), JMA's and GOES-R's in the north-west. The QA
// view turns a north-down, east-left image half a turn.
struct ImageOrientation {
  bool north_up = true, east_right = true;
};
ImageOrientation OrientationOf(const ImageMetadata& metadata);

// One image line's wanted pixels: up to two column spans [begin, end).
struct LineSpans {
  std::array<std::pair<int, int>, 2> spans{};
  int count = 0;
};

}  // namespace limbus
