// The CF-1.8 netCDF of a navigation (io/cf_netcdf.h) read back by GDAL's
// netCDF driver, an implementation independent of limbus: its CRS and
// GeoTransform from the geostationary grid mapping and the x/y radians,
// through PROJ to longitude/latitude, against limbus's own geolocation of the
// same navigation on a grid of pixels of the shared Meteosat and Himawari
// files; and where no grid is within 1e-3 px, the file's own lat/lon.
#include "limbus/io/cf_netcdf.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include <gdal.h>
#include <gtest/gtest.h>
#include <netcdf.h>
#include <ogr_srs_api.h>
#include <unistd.h>

#include "limbus/conventions.h"
#include "limbus/io/geotiff.h"
#include "limbus/io/image_input.h"
#include "test_util.h"

namespace limbus {
namespace {

struct CfComparison {
  int pixels = 0;
  double gdal_max_px = 0.0;    // GDAL's GeoTransform and CRS against limbus
  double latlon_max_px = 0.0;  // the file's lat/lon against limbus
  bool lat_lon = false, values_equal = true;
  double stated_max_px = 0.0;  // the grid mapping's limbus_grid_max_residual_px
};

// GDAL's pixel (column, row) to longitude/latitude through the file's GeoTransform and CRS.
class GdalLonLat {
 public:
  explicit GdalLonLat(GDALDatasetH ds) {
    EXPECT_EQ(GDALGetGeoTransform(ds, gt_), CE_None);
    file_ = OSRNewSpatialReference(GDALGetProjectionRef(ds));
    wgs84_ = OSRNewSpatialReference(nullptr);
    OSRImportFromEPSG(wgs84_, 4326);
    OSRSetAxisMappingStrategy(wgs84_, OAMS_TRADITIONAL_GIS_ORDER);
    OSRSetAxisMappingStrategy(file_, OAMS_TRADITIONAL_GIS_ORDER);
    to_lonlat_ = OCTNewCoordinateTransformation(file_, wgs84_);
    EXPECT_NE(to_lonlat_, nullptr);
  }
  ~GdalLonLat() {
    OCTDestroyCoordinateTransformation(to_lonlat_);
    OSRDestroySpatialReference(file_);
    OSRDestroySpatialReference(wgs84_);
  }
  GdalLonLat(const GdalLonLat&) = delete;
  GdalLonLat& operator=(const GdalLonLat&) = delete;
  std::optional<Geodetic> At(int column, int row) const {
    double x = gt_[0] + (column + 0.5) * gt_[1] + (row + 0.5) * gt_[2];
    double y = gt_[3] + (column + 0.5) * gt_[4] + (row + 0.5) * gt_[5];
    if (!OCTTransform(to_lonlat_, 1, &x, &y, nullptr)) return std::nullopt;
    return Geodetic{RadFromDeg(x), RadFromDeg(y), 0.0};
  }

 private:
  double gt_[6] = {};
  OGRSpatialReferenceH file_ = nullptr, wgs84_ = nullptr;
  OGRCoordinateTransformationH to_lonlat_ = nullptr;
};

double ErrorPx(const ImagingGeometry& g, const Geodetic& ground, int c, int l) {
  return (g.PixelFromGeodetic(ground).pixel - Eigen::Vector2d(c, l)).norm();
}

CfComparison WriteAndReadBack(const cv::Mat& image, const ImageMetadata& nav, const CfContent& content,
                              const std::filesystem::path& path) {
  CfComparison out;
  out.lat_lon = WriteCfNetcdf(image, nav, path, content).lat_lon;
  GDALAllRegister();
  const std::string name = "NETCDF:\"" + path.string() + "\":image";
  std::unique_ptr<void, void (*)(GDALDatasetH)> ds(GDALOpen(name.c_str(), GA_ReadOnly),
                                                   [](GDALDatasetH d) { GDALClose(d); });
  EXPECT_NE(ds, nullptr);
  if (!ds) return out;
  const GdalLonLat gdal(ds.get());
  // GDAL's netCDF driver turns a south-up grid (y rising with the row: SEVIRI) north up: its row r is the file's H-1-r.
  int nc = 0, var = 0;
  EXPECT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  std::vector<double> y(static_cast<size_t>(image.rows));
  nc_inq_varid(nc, "y", &var);
  nc_get_var_double(nc, var, y.data());
  const bool flipped = y.front() < y.back();
  nc_inq_varid(nc, "geostationary", &var);
  nc_get_att_double(nc, var, "limbus_grid_max_residual_px", &out.stated_max_px);
  int lat_var = -1, lon_var = -1;
  if (out.lat_lon) {
    EXPECT_EQ(nc_inq_varid(nc, "lat", &lat_var), NC_NOERR);
    EXPECT_EQ(nc_inq_varid(nc, "lon", &lon_var), NC_NOERR);
  }
  const ImagingGeometry geometry = nav.Geometry();
  std::vector<std::uint16_t> row(static_cast<size_t>(image.cols));
  for (int l = 0; l < image.rows; l += 37) {
    const int gdal_row = flipped ? image.rows - 1 - l : l;
    EXPECT_EQ(GDALRasterIO(GDALGetRasterBand(ds.get(), 1), GF_Read, 0, gdal_row, image.cols, 1, row.data(), image.cols,
                           1, GDT_UInt16, 0, 0),
              CE_None);
    for (int c = 0; c < image.cols; c += 37) {
      out.values_equal = out.values_equal && row[static_cast<size_t>(c)] == image.at<std::uint16_t>(l, c);
      if (!geometry.GeodeticFromPixel(Eigen::Vector2d(c, l))) continue;
      if (const std::optional<Geodetic> g = gdal.At(c, gdal_row))
        out.gdal_max_px = std::max(out.gdal_max_px, ErrorPx(geometry, *g, c, l));
      ++out.pixels;
      if (!out.lat_lon) continue;
      const size_t at[2] = {static_cast<size_t>(l), static_cast<size_t>(c)};
      double lat = 0.0, lon = 0.0;  // netCDF converts the stored float
      nc_get_var1_double(nc, lat_var, at, &lat);
      nc_get_var1_double(nc, lon_var, at, &lon);
      out.latlon_max_px = std::max(out.latlon_max_px, ErrorPx(geometry, {RadFromDeg(lon), RadFromDeg(lat), 0.0}, c, l));
    }
  }
  nc_close(nc);
  return out;
}

std::string TextAttribute(int nc, int var, const char* name) {
  size_t n = 0;
  if (nc_inq_attlen(nc, var, name, &n) != NC_NOERR) return "";
  std::string s(n, '\0');
  nc_get_att_text(nc, var, name, s.data());
  return s;
}

TEST(CfNetcdf, GdalPlacesEveryPixelWhereLimbusDoes) {
  const ImageInput msg =
      ReadImageInput({test::RealFile(test::kMsg4), test::RealFile(test::kMsg5), test::RealFile(test::kMsgPro)});
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("limbus_cf_" + std::to_string(::getpid()) + ".nc");
  for (const ImageInput* in : {&msg, &b11}) {
    for (const char* axis : {"own navigation", "pitch", "roll", "yaw"}) {
      ImageMetadata nav = *in->metadata;
      RollPitchYaw& a = nav.satellite.attitude;
      if (std::string(axis) == "pitch") a.pitch_rad += RadFromArcsec(30.0);
      if (std::string(axis) == "roll") a.roll_rad += RadFromArcsec(30.0);
      if (std::string(axis) == "yaw") a.yaw_rad += RadFromArcsec(30.0);
      const CfComparison r = WriteAndReadBack(in->image, nav, {"a test", "", "counts", {}, {"a note"}}, path);
      std::printf("%s, %s: %d pixels, GDAL vs limbus %.2e px at most (the grid's stated %.5f)%s %.2e px\n",
                  in->format.c_str(), axis, r.pixels, r.gdal_max_px, r.stated_max_px,
                  r.lat_lon ? "; the file's lat/lon" : "", r.latlon_max_px);
      EXPECT_GT(r.pixels, 100);
      EXPECT_TRUE(r.values_equal) << axis;
      // A grid where one is within 1e-3 px (the file's own, a pitch: the criterion), and GDAL finds it.
      EXPECT_EQ(r.lat_lon, r.stated_max_px > kExactGridPx) << axis;
      if (!r.lat_lon) EXPECT_LT(r.gdal_max_px, kExactGridPx) << axis;
      if (std::string(axis) == "own navigation" || std::string(axis) == "pitch") EXPECT_FALSE(r.lat_lon) << axis;
      // Otherwise GDAL's grid is as far as stated (the fit's maximum over its 48 x 48 pixels: between them a
      // smooth residual grows by a few percent), and the file's lat/lon (float: 1e-7 of 90 deg, 0.003 px) place it.
      if (r.lat_lon) {
        EXPECT_LT(r.gdal_max_px, 1.05 * r.stated_max_px) << axis;
        EXPECT_LT(r.latlon_max_px, kExactGridPx) << axis;
      }
    }
  }
  std::filesystem::remove(path);
}

TEST(CfNetcdf, TheCorrectionsAreVariablesWithUnitsSigmaAndStatus) {
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  CorrectionEstimate est;
  est.value = {1.5, -2.0, 0.0, 120.0, 1.0, 0.0};
  est.sigma = {0.3, 0.4, 8.0, 50.0, 1e-4, 0.0};
  est.status = {ParameterStatus::kEstimated, ParameterStatus::kEstimated, ParameterStatus::kPrior,
                ParameterStatus::kEstimated, ParameterStatus::kPrior,     ParameterStatus::kFixed};
  const CorrectedNavigation corrected = CorrectNavigation(*b11.metadata, est);
  const InrShift inr = InrShiftOf(est, *b11.metadata);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("limbus_cf_scalars_" + std::to_string(::getpid()) + ".nc");
  WriteCfNetcdf(b11.image, corrected.metadata, path,
                {"a test", "", "counts", CorrectionScalars(est, inr, corrected), {}});
  int nc = 0, var = 0;
  ASSERT_EQ(nc_open(path.c_str(), NC_NOWRITE, &nc), NC_NOERR);
  EXPECT_EQ(TextAttribute(nc, NC_GLOBAL, "Conventions"), "CF-1.8");
  ASSERT_EQ(nc_inq_varid(nc, "geostationary", &var), NC_NOERR);
  EXPECT_EQ(TextAttribute(nc, var, "grid_mapping_name"), "geostationary");
  ASSERT_EQ(nc_inq_varid(nc, "image", &var), NC_NOERR);
  EXPECT_EQ(TextAttribute(nc, var, "grid_mapping"), "geostationary");
  for (const char* axis : {"x", "y"}) {
    ASSERT_EQ(nc_inq_varid(nc, axis, &var), NC_NOERR);
    EXPECT_EQ(TextAttribute(nc, var, "units"), "rad");
  }
  struct Want {
    const char* name;
    const char* units;
    double value, sigma;
    const char* status;
  };
  // The INR's east is minus the pitch; micro-radians of arcseconds: 1" = 4.8481 urad.
  for (const Want& w : {Want{"pitch_correction", "arc_second", 1.5, 0.3, "estimated"},
                        Want{"roll_correction", "arc_second", -2.0, 0.4, "estimated"},
                        Want{"yaw_correction", "arc_second", 0.0, 8.0, "prior"},
                        Want{"altitude_correction", "m", 120.0, 50.0, "estimated"},
                        Want{"inr_east_angle", "microradian", -1.5 * 4.84813681, 0.3 * 4.84813681, "estimated"},
                        Want{"inr_north_angle", "microradian", 2.0 * 4.84813681, 0.4 * 4.84813681, "estimated"}}) {
    ASSERT_EQ(nc_inq_varid(nc, w.name, &var), NC_NOERR) << w.name;
    double value = 0.0, sigma = 0.0;
    nc_get_var_double(nc, var, &value);
    nc_get_att_double(nc, var, "sigma", &sigma);
    EXPECT_NEAR(value, w.value, 1e-6) << w.name;
    EXPECT_NEAR(sigma, w.sigma, 1e-6) << w.name;
    EXPECT_EQ(TextAttribute(nc, var, "units"), w.units) << w.name;
    EXPECT_EQ(TextAttribute(nc, var, "status"), w.status) << w.name;
  }
  ASSERT_EQ(nc_inq_varid(nc, "pitch_correction", &var), NC_NOERR);
  EXPECT_EQ(TextAttribute(nc, var, "applied_to_the_grid"), "yes");
  ASSERT_EQ(nc_inq_varid(nc, "yaw_correction", &var), NC_NOERR);
  EXPECT_EQ(TextAttribute(nc, var, "applied_to_the_grid"), "no");
  nc_close(nc);
  std::filesystem::remove(path);
}

// Both writers take one channel of the navigation's size, and say so naming the file.
TEST(CfNetcdf, AnImageEitherWriterCannotTakeIsAnInputErrorNamingTheFile) {
  const ImageInput b11 = ReadImageInput({test::RealFile(test::kB11)});
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "limbus_raster_out_refused";
  const cv::Mat colour(b11.image.rows, b11.image.cols, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat small = b11.image(cv::Rect(0, 0, 10, 10)).clone();
  for (const auto& [image, says] : {std::pair{&colour, std::string("of one 8- or 16-bit unsigned or float channel")},
                                    std::pair{&small, std::string("the image is 10 x 10, its navigation")}}) {
    EXPECT_THROW(
        try { WriteCfNetcdf(*image, *b11.metadata, path, {}); } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find(path.string() + ": "), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
          throw;
        },
        InputError);
    EXPECT_THROW(WriteGeoTiff(*image, *b11.metadata, path, {}), InputError);
  }
  EXPECT_FALSE(std::filesystem::exists(path));  // refused before anything is written
}

}  // namespace
}  // namespace limbus
