// The GeoTIFF of a navigation (io/geotiff.h) read back by GDAL, an
// implementation independent of limbus: GDAL's GeoTransform and CRS, through
// PROJ to longitude/latitude, against limbus's own geolocation of the same
// navigation, on a grid of pixels of the shared Meteosat and Himawari files.
#include "limbus/io/geotiff.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include <cpl_conv.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gtest/gtest.h>
#include <ogr_srs_api.h>
#include <unistd.h>

#include "limbus/conventions.h"
#include "limbus/io/image_input.h"
#include "test_util.h"

namespace limbus {
namespace {

struct Comparison {
  int pixels = 0;
  double max_px = 0.0;
  double stated_max_px = 0.0;
  bool values_equal = true;
  bool read_back = false;  // limbus read a CGMS grid back from the file
  double read_back_max_px = 0.0;
  int gcps = 0, gcp_order = 0;  // ground control points instead of a GeoTransform, and their stated order
};

// Pixel (GDAL's corner origin) to the file's projection metres: its
// GeoTransform, or GDAL's own polynomial through its ground control points
// at the order the file states.
class FileTransform {
 public:
  explicit FileTransform(GDALDatasetH ds) {
    if (GDALGetGCPCount(ds) > 0) {
      const char* order = GDALGetMetadataItem(ds, "LIMBUS_GCP_POLYNOMIAL_ORDER", nullptr);
      order_ = order ? std::atoi(order) : 0;
      gcp_ = GDALCreateGCPTransformer(GDALGetGCPCount(ds), GDALGetGCPs(ds), order_, FALSE);
      EXPECT_NE(gcp_, nullptr);
    } else {
      EXPECT_EQ(GDALGetGeoTransform(ds, gt_), CE_None);
    }
  }
  ~FileTransform() {
    if (gcp_) GDALDestroyGCPTransformer(gcp_);
  }
  FileTransform(const FileTransform&) = delete;
  FileTransform& operator=(const FileTransform&) = delete;
  bool Apply(double pixel, double line, double* x, double* y) const {
    if (!gcp_) {
      *x = gt_[0] + pixel * gt_[1] + line * gt_[2], *y = gt_[3] + pixel * gt_[4] + line * gt_[5];
      return true;
    }
    double z = 0.0;
    int ok = 0;
    *x = pixel, *y = line;
    return GDALGCPTransform(gcp_, FALSE, 1, x, y, &z, &ok) && ok;
  }
  int order() const { return order_; }

 private:
  void* gcp_ = nullptr;
  double gt_[6] = {};
  int order_ = 0;
};

// Writes the GeoTIFF, opens it with GDAL and compares every 37th pixel.
Comparison WriteAndReadBack(const cv::Mat& image, const ImageMetadata& nav, const std::string& name) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / (name + ".tif");
  WriteGeoTiff(image, nav, path, {"a test"});
  GDALAllRegister();
  std::unique_ptr<void, void (*)(GDALDatasetH)> ds(GDALOpen(path.string().c_str(), GA_ReadOnly),
                                                   [](GDALDatasetH d) { GDALClose(d); });
  EXPECT_NE(ds, nullptr);
  Comparison out;
  if (!ds) return out;
  out.gcps = GDALGetGCPCount(ds.get());
  const FileTransform to_metres(ds.get());
  out.gcp_order = to_metres.order();
  OGRSpatialReferenceH file_srs =
      OSRNewSpatialReference(out.gcps > 0 ? GDALGetGCPProjection(ds.get()) : GDALGetProjectionRef(ds.get()));
  OGRSpatialReferenceH wgs84 = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(wgs84, 4326);
  OSRSetAxisMappingStrategy(wgs84, OAMS_TRADITIONAL_GIS_ORDER);
  OSRSetAxisMappingStrategy(file_srs, OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformationH to_lonlat = OCTNewCoordinateTransformation(file_srs, wgs84);
  EXPECT_NE(to_lonlat, nullptr);
  out.stated_max_px = std::atof(GDALGetMetadataItem(ds.get(), "LIMBUS_GEOTRANSFORM_MAX_PX", nullptr));
  const ImagingGeometry geometry = nav.Geometry();
  std::vector<std::uint16_t> row(static_cast<size_t>(image.cols));
  for (int l = 0; l < image.rows; l += 37) {
    EXPECT_EQ(GDALRasterIO(GDALGetRasterBand(ds.get(), 1), GF_Read, 0, l, image.cols, 1, row.data(), image.cols, 1,
                           GDT_UInt16, 0, 0),
              CE_None);
    for (int c = 0; c < image.cols; c += 37) {
      out.values_equal = out.values_equal && row[static_cast<size_t>(c)] == image.at<std::uint16_t>(l, c);
      if (!geometry.GeodeticFromPixel(Eigen::Vector2d(c, l))) continue;
      double x = 0.0, y = 0.0;
      if (!to_metres.Apply(c + 0.5, l + 0.5, &x, &y) || !OCTTransform(to_lonlat, 1, &x, &y, nullptr)) continue;
      const PixelLookup back = geometry.PixelFromGeodetic({RadFromDeg(x), RadFromDeg(y), 0.0});
      out.max_px = std::max(out.max_px, (back.pixel - Eigen::Vector2d(c, l)).norm());
      ++out.pixels;
    }
  }
  // limbus reads the file's navigation back (ReadGeoTiffNavigation): a grid when the GeoTransform has no rotation.
  const GeoTiffNavigation back = ReadGeoTiffNavigation(path);
  out.read_back = back.metadata.has_value();
  if (back.metadata) {
    const ImagingGeometry read = back.metadata->Geometry();
    for (int l = 0; l < image.rows; l += 37)
      for (int c = 0; c < image.cols; c += 37)
        if (const auto g = geometry.GeodeticFromPixel(Eigen::Vector2d(c, l)))
          out.read_back_max_px =
              std::max(out.read_back_max_px, (read.PixelFromGeodetic(*g).pixel - Eigen::Vector2d(c, l)).norm());
  }
  OCTDestroyCoordinateTransformation(to_lonlat);
  OSRDestroySpatialReference(file_srs);
  OSRDestroySpatialReference(wgs84);
  ds.reset();
  std::filesystem::remove(path);
  return out;
}

TEST(GeoTiff, GdalPlacesEveryPixelWhereLimbusDoes) {
  const ImageInput msg =
      ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)});
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  for (const ImageInput* in : {&msg, &b11}) {
    // A 30" error of each axis, and a yaw ten times larger (a GeoTransform's rotation no longer within 1e-3 px).
    for (const char* axis : {"own navigation", "pitch", "roll", "yaw", "yaw 300\""}) {
      ImageMetadata nav = *in->metadata;
      RollPitchYaw& a = nav.satellite.attitude;
      const double turn = RadFromArcsec(30.0);
      if (std::string(axis) == "pitch") a.pitch_rad += turn;
      if (std::string(axis) == "roll") a.roll_rad += turn;
      if (std::string(axis) == "yaw") a.yaw_rad += turn;
      if (std::string(axis) == "yaw 300\"") a.yaw_rad += 10.0 * turn;
      const Comparison r = WriteAndReadBack(in->image, nav, "limbus_geotiff_" + std::to_string(::getpid()));
      std::printf(
          "%s, %s%s: %d pixels, GDAL vs limbus %.2e px at most; the GeoTransform's stated %.5f px%s\n",
          in->format.c_str(), axis, std::string(axis) == "own navigation" || axis[3] ? "" : " 30\"", r.pixels, r.max_px,
          r.stated_max_px,
          r.gcps > 0 ? (", " + std::to_string(r.gcps) + " GCPs, order " + std::to_string(r.gcp_order)).c_str() : "");
      EXPECT_GT(r.pixels, 100);
      EXPECT_TRUE(r.values_equal);
      // Whatever the correction, GDAL places every pixel where limbus does: the 1e-3 px.
      EXPECT_LT(r.max_px, kExactGridPx) << axis;
      // A GeoTransform where one is within 1e-3 px (the file's own grid, a pitch), ground control points otherwise.
      EXPECT_EQ(r.gcps > 0, r.stated_max_px > kExactGridPx) << axis;
      if (std::string(axis) == "own navigation" || std::string(axis) == "pitch") EXPECT_EQ(r.gcps, 0) << axis;
      // Read back by limbus: the grid of a file's own navigation or a pitch; GCPs are no grid.
      if (r.gcps == 0 && std::string(axis) != "yaw") {
        EXPECT_TRUE(r.read_back) << axis;
        EXPECT_LT(r.read_back_max_px, kExactGridPx) << axis;
      }
      if (r.gcps > 0 || std::string(axis).rfind("yaw", 0) == 0) EXPECT_FALSE(r.read_back) << axis;
      if (std::string(axis) == "yaw 300\"") EXPECT_GT(r.gcps, 0);
      // The GeoTransform's rotation takes up most of a yaw (a fixed grid alone leaves 0.26 px over the Meteosat pair).
      if (std::string(axis) == "yaw") EXPECT_LT(r.stated_max_px, 0.05);
    }
  }
}

}  // namespace
}  // namespace limbus
