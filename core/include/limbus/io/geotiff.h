// limbus/io/geotiff.h -- an image with its (corrected) navigation as a
// GeoTIFF, through GDAL: PROJ's geos CRS and the affine GeoTransform closest
// to the navigation (io/navigation_out.h), so that GDAL and QGIS place it.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "limbus/geometry/image_metadata.h"
#include "limbus/io/navigation_out.h"

namespace limbus {

// Writes one band (8- or 16-bit unsigned, or 32-bit float), DEFLATE, with the
// CRS and the GeoTransform closest to the navigation when it is within
// kExactGridPx of it (a file's own grid, a pitch); otherwise ground control
// points (FitGcps) with the polynomial order that reproduces the navigation
// (LIMBUS_GCP_POLYNOMIAL_ORDER, LIMBUS_GCP_RMS_PX, LIMBUS_GCP_MAX_PX: give
// the order to gdalwarp -order). Metadata items: the GeoTransform fit's
// residual (LIMBUS_GEOTRANSFORM_RMS_PX, LIMBUS_GEOTRANSFORM_MAX_PX) and each
// of `notes` (LIMBUS_NOTE_1, ...). Throws InputError when the image's type or
// size does not fit, the navigation is no CGMS grid, or GDAL cannot write the
// file (its message).
struct GeoTiffWritten {
  GeoTransformFit geo_transform;
  std::optional<GcpFit> gcps;  // when the GeoTransform is not within kExactGridPx
};
GeoTiffWritten WriteGeoTiff(const cv::Mat& image, const ImageMetadata& navigation, const std::filesystem::path& path,
                            const std::vector<std::string>& notes);

// The navigation of a GeoTIFF (any raster GDAL reads) drawn in PROJ's geos
// projection with a GeoTransform without rotation terms: the CGMS grid it
// is (satpy's and GDAL's GeoTIFFs of geostationary images, limbus's own).
// nullopt when the file has no CRS or GeoTransform (a plain TIFF), or one
// limbus cannot use (ground control points among them); `notes` then says
// which and why. The band is taken as
// infrared and the time from TIFFTAG_DATETIME (UTC) when the file has one;
// both are in `notes`, each value's origin in `sources` (field, value, from).
struct GeoTiffNavigation {
  std::optional<ImageMetadata> metadata;
  std::vector<std::array<std::string, 3>> sources;
  std::vector<std::string> notes;
};
GeoTiffNavigation ReadGeoTiffNavigation(const std::filesystem::path& path);

}  // namespace limbus
