// limbus/io/cf_netcdf.h -- an image with its (corrected) navigation as a
// CF-1.8 netCDF-4 file, through libnetcdf: the `geostationary` grid mapping
// (PROJ's geos as CF names it), x and y in radians of the fixed grid closest
// to the navigation (as GOES-R ABI L1b files carry them), and the corrections
// as scalar variables with units, so that xarray, GDAL and satpy's CF tools
// place it.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "limbus/disk/correction_estimate.h"
#include "limbus/geometry/image_metadata.h"
#include "limbus/io/navigation_out.h"

namespace limbus {

// A scalar double variable: a correction, a shift.
struct CfScalar {
  std::string name, units, long_name;
  double value = 0.0;
  std::vector<std::pair<std::string, double>> numbers;     // attributes: "sigma", ...
  std::vector<std::pair<std::string, std::string>> texts;  // attributes: "status", ...
};

// The estimate's corrections (pitch, roll, yaw in arc_second, the altitude
// and the limb height in m, epsilon in 1), each with its 1-sigma, status and
// whether the navigation written applies it; and the INR shift east and
// north in microradian, km and pixels at the sub-satellite point.
std::vector<CfScalar> CorrectionScalars(const CorrectionEstimate& estimate, const InrShift& inr,
                                        const CorrectedNavigation& corrected);

struct CfContent {
  std::string title, history;  // global attributes
  std::string image_long_name;
  std::vector<CfScalar> scalars;
  std::vector<std::string> notes;  // global attributes limbus_note_1, ...
};

// Writes `image` (8- or 16-bit unsigned or float, one channel; deflated) on
// the dimensions (y, x) with the coordinates x, y (rad, the fixed grid
// closest to `navigation`, FitFixedGrid), the `geostationary` grid mapping
// (with its crs_wkt and the fit's residual), the time t, and `content`'s
// scalars and notes. Where the fixed grid is further than kExactGridPx from
// the navigation (a roll on a sweep-y imager, a yaw), float lat and lon
// (degrees, the navigation's own, NaN off the Earth) are written as the
// image's auxiliary coordinates too: CF's way to place each pixel where
// no grid does. Returns the grid and whether lat/lon were written. Throws
// InputError as WriteGeoTiff does, with libnetcdf's message.
struct CfNetcdfWritten {
  FixedGrid grid;
  bool lat_lon = false;
};
CfNetcdfWritten WriteCfNetcdf(const cv::Mat& image, const ImageMetadata& navigation, const std::filesystem::path& path,
                              const CfContent& content);

}  // namespace limbus
