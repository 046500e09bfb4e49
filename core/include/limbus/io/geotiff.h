// limbus/io/geotiff.h -- an image with its (corrected) navigation as a
// GeoTIFF, through GDAL: PROJ's geos CRS and the affine GeoTransform closest
// to the navigation (io/navigation_out.h), so that GDAL and QGIS place it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "limbus/geometry/image_metadata.h"
#include "limbus/io/navigation_out.h"

namespace limbus {

// Writes one band (8- or 16-bit unsigned, or 32-bit float), DEFLATE, with the
// CRS, the GeoTransform, and as metadata items the fit's residual
// (LIMBUS_GEOTRANSFORM_RMS_PX, LIMBUS_GEOTRANSFORM_MAX_PX) and each of
// `notes` (LIMBUS_NOTE_1, ...). Returns the fit. Throws InputError when the
// image's type or size does not fit, the navigation is no CGMS grid, or
// GDAL cannot write the file (its message).
GeoTransformFit WriteGeoTiff(const cv::Mat& image, const ImageMetadata& navigation, const std::filesystem::path& path,
                             const std::vector<std::string>& notes);

}  // namespace limbus
