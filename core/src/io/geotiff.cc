#include "limbus/io/geotiff.h"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <mutex>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include "io/raster_out.h"
#include "limbus/common/errors.h"
#include "limbus/conventions.h"

namespace limbus {

namespace {

GDALDataType GdalType(int depth) {
  switch (depth) {
    case CV_8U:
      return GDT_Byte;
    case CV_16U:
      return GDT_UInt16;
    case CV_32F:
      return GDT_Float32;
    default:
      return GDT_Unknown;
  }
}

// GDAL's last error as text, for the message.
std::string GdalError() {
  const char* m = CPLGetLastErrorMsg();
  return m && *m ? m : "no reason given";
}

std::string WktOf(const std::string& proj) {
  std::unique_ptr<void, void (*)(OGRSpatialReferenceH)> srs(OSRNewSpatialReference(nullptr),
                                                            OSRDestroySpatialReference);
  if (OSRImportFromProj4(srs.get(), proj.c_str()) != OGRERR_NONE)
    throw InputError("GDAL cannot read the projection " + proj + ": " + GdalError());
  char* wkt = nullptr;
  OSRExportToWkt(srs.get(), &wkt);
  std::string out = wkt ? wkt : "";
  CPLFree(wkt);
  return out;
}

// "+key=value" of a PROJ string; empty when absent.
std::string ProjValue(const std::string& proj, const std::string& key) {
  const std::string token = "+" + key + "=";
  const size_t at = proj.find(token);
  if (at == std::string::npos) return "";
  const size_t end = proj.find(' ', at);
  return proj.substr(at + token.size(), end == std::string::npos ? std::string::npos : end - at - token.size());
}

using Dataset = std::unique_ptr<void, void (*)(GDALDatasetH)>;

// The CGMS grid a geos GeoTransform draws (pixel centre c at GDAL's c + 0.5):
// x metres = h x_scan, y metres = -h y_scan (the scan's y runs south).
CgmsParameters GridOf(const double gt[6], double h, bool sweep_y) {
  constexpr double k = 65536.0 * kPi / 180.0;  // 2^16 per degree, as per radian
  CgmsParameters p;
  p.cfac = k * h / gt[1];
  p.coff = -gt[0] / gt[1] - 0.5;
  p.lfac = -k * h / gt[5];
  p.loff = -gt[3] / gt[5] - 0.5;
  p.sweep = sweep_y ? Sweep::kY : Sweep::kX;
  return p;
}

// The file's time from TIFFTAG_DATETIME ("YYYY:MM:DD HH:MM:SS", taken as UTC).
std::optional<UtcTime> TiffTime(GDALDatasetH ds) {
  const char* t = GDALGetMetadataItem(ds, "TIFFTAG_DATETIME", nullptr);
  if (!t || std::string(t).size() != 19) return std::nullopt;
  std::string iso(t);
  iso[4] = iso[7] = '-', iso[10] = 'T';
  try {
    return UtcTime::Parse(iso + "Z");
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

}  // namespace

GeoTiffNavigation ReadGeoTiffNavigation(const std::filesystem::path& path) {
  GeoTiffNavigation out;
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  CPLPushErrorHandler(CPLQuietErrorHandler);  // a plain TIFF is no error
  Dataset ds(GDALOpen(path.string().c_str(), GA_ReadOnly), [](GDALDatasetH d) { GDALClose(d); });
  CPLPopErrorHandler();
  double gt[6];
  const char* wkt = ds ? GDALGetProjectionRef(ds.get()) : nullptr;
  if (ds && GDALGetGCPCount(ds.get()) > 0) {
    out.notes.push_back("its georeferencing is " + std::to_string(GDALGetGCPCount(ds.get())) +
                        " ground control points, not a CGMS grid: it is not used");
    return out;
  }
  if (!ds || !wkt || !*wkt || GDALGetGeoTransform(ds.get(), gt) != CE_None) return out;  // no georeferencing
  std::unique_ptr<void, void (*)(OGRSpatialReferenceH)> srs(OSRNewSpatialReference(wkt), OSRDestroySpatialReference);
  char* proj_c = nullptr;
  if (!srs || OSRExportToProj4(srs.get(), &proj_c) != OGRERR_NONE) {
    CPLFree(proj_c);
    out.notes.push_back("its CRS cannot be read (" + GdalError() + "): its georeferencing is not used");
    return out;
  }
  const std::string proj = proj_c ? proj_c : "";
  CPLFree(proj_c);
  if (ProjValue(proj, "proj") != "geos") {
    out.notes.push_back("its CRS is not PROJ's geos (" + proj + "): its georeferencing is not used");
    return out;
  }
  // Rotation terms under 1e-8 of a pixel's size move no pixel by 1e-4 px across 10^4 of them.
  const bool rotated = !(std::abs(gt[2]) <= 1e-8 * std::abs(gt[5]) && std::abs(gt[4]) <= 1e-8 * std::abs(gt[1]));
  const bool offset =
      std::atof(ProjValue(proj, "x_0").c_str()) != 0.0 || std::atof(ProjValue(proj, "y_0").c_str()) != 0.0;
  if (rotated || offset || gt[1] == 0.0 || gt[5] == 0.0) {
    out.notes.push_back("its GeoTransform is rotated or offset (" + proj +
                        "): not a CGMS grid, its georeferencing is not used");
    return out;
  }
  OGRErr err = OGRERR_NONE;
  const double a = OSRGetSemiMajor(srs.get(), &err), b = OSRGetSemiMinor(srs.get(), &err);
  const double h = std::atof(ProjValue(proj, "h").c_str()), lon0 = std::atof(ProjValue(proj, "lon_0").c_str());
  if (!(a > 6.0e6 && a < 7.0e6 && b > 6.0e6 && b <= a && h > 1.0e7 && h < 1.0e8 && std::fabs(lon0) <= 360.0))
    throw InputError(path.string() + ": its geos CRS (" + proj +
                     ") has semi axes, a height or a longitude out of range (expected an Earth ellipsoid and a "
                     "geostationary height)");
  ImageMetadata m;
  m.source = path.string();
  m.width_px = GDALGetRasterXSize(ds.get());
  m.height_px = GDALGetRasterYSize(ds.get());
  m.body = BodyEllipsoid(a, b, "GeoTIFF geos ellipsoid");
  m.satellite = SatelliteState::FromSubsatellitePoint(RadFromDeg(lon0), a + h);
  const CgmsParameters p = GridOf(gt, h, ProjValue(proj, "sweep") != "x");
  m.sensor = std::make_shared<CgmsGeosSensor>(p);
  m.band = Band::kInfrared;
  const std::optional<UtcTime> utc = TiffTime(ds.get());
  if (utc) m.utc = *utc;
  out.sources = {{"satellite, body", proj, "the GeoTIFF's CRS"},
                 {"sensor",
                  "cfac " + std::to_string(p.cfac) + ", lfac " + std::to_string(p.lfac) + ", coff " +
                      std::to_string(p.coff) + ", loff " + std::to_string(p.loff),
                  "the GeoTIFF's GeoTransform"}};
  out.notes.push_back("the navigation is the GeoTIFF's geos CRS and GeoTransform; the band is taken as infrared" +
                      std::string(utc ? ", the time from TIFFTAG_DATETIME" : "; the file gives no time") +
                      " (a sidecar, --meta, says otherwise)");
  out.metadata = m;
  return out;
}

namespace {

// The fit's ground control points in the dataset, with the order to use them at.
bool SetGcps(GDALDatasetH ds, const GcpFit& fit, const std::string& wkt) {
  std::vector<GDAL_GCP> gcps(fit.points.size());
  std::vector<std::string> ids(fit.points.size());
  for (size_t i = 0; i < gcps.size(); ++i) {
    ids[i] = std::to_string(i + 1);
    gcps[i] = GDAL_GCP{const_cast<char*>(ids[i].c_str()),
                       const_cast<char*>(""),
                       fit.points[i].pixel,
                       fit.points[i].line,
                       fit.points[i].x_m,
                       fit.points[i].y_m,
                       0.0};
  }
  return GDALSetGCPs(ds, static_cast<int>(gcps.size()), gcps.data(), wkt.c_str()) == CE_None &&
         GDALSetMetadataItem(ds, "LIMBUS_GCP_POLYNOMIAL_ORDER", std::to_string(fit.polynomial_order).c_str(),
                             nullptr) == CE_None &&
         GDALSetMetadataItem(ds, "LIMBUS_GCP_RMS_PX", std::to_string(fit.rms_residual_px).c_str(), nullptr) ==
             CE_None &&
         GDALSetMetadataItem(ds, "LIMBUS_GCP_MAX_PX", std::to_string(fit.max_residual_px).c_str(), nullptr) == CE_None;
}

}  // namespace

GeoTiffWritten WriteGeoTiff(const cv::Mat& image, const ImageMetadata& nav, const std::filesystem::path& path,
                            const std::vector<std::string>& notes) {
  internal::CheckRasterForNavigation(image, nav, path, "a GeoTIFF");
  const GDALDataType type = GdalType(image.depth());
  GeoTiffWritten out;
  out.geo_transform = FitGeoTransform(nav);
  const GeoTransformFit& fit = out.geo_transform;
  if (fit.max_residual_px > kExactGridPx) out.gcps = FitGcps(nav);
  CPLErrorReset();
  const std::string wkt = WktOf(fit.grid.Proj());
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  GDALDriverH driver = GDALGetDriverByName("GTiff");
  if (!driver) throw InputError(path.string() + ": GDAL has no GTiff driver");
  char** options = CSLSetNameValue(nullptr, "COMPRESS", "DEFLATE");
  std::unique_ptr<void, void (*)(GDALDatasetH)> ds(
      GDALCreate(driver, path.string().c_str(), image.cols, image.rows, 1, type, options),
      [](GDALDatasetH d) { GDALClose(d); });
  CSLDestroy(options);
  if (!ds) throw InputError(path.string() + ": GDAL cannot create the GeoTIFF: " + GdalError());
  double gt[6];
  std::copy(fit.geo_transform.begin(), fit.geo_transform.end(), gt);
  bool ok = out.gcps
                ? SetGcps(ds.get(), *out.gcps, wkt)
                : GDALSetGeoTransform(ds.get(), gt) == CE_None && GDALSetProjection(ds.get(), wkt.c_str()) == CE_None;
  ok = ok && GDALSetMetadataItem(ds.get(), "LIMBUS_GEOTRANSFORM_RMS_PX", std::to_string(fit.rms_residual_px).c_str(),
                                 nullptr) == CE_None;
  ok = ok && GDALSetMetadataItem(ds.get(), "LIMBUS_GEOTRANSFORM_MAX_PX", std::to_string(fit.max_residual_px).c_str(),
                                 nullptr) == CE_None;
  for (size_t k = 0; ok && k < notes.size(); ++k)
    ok = GDALSetMetadataItem(ds.get(), ("LIMBUS_NOTE_" + std::to_string(k + 1)).c_str(), notes[k].c_str(), nullptr) ==
         CE_None;
  const cv::Mat dense = image.isContinuous() ? image : image.clone();
  ok = ok && GDALRasterIO(GDALGetRasterBand(ds.get(), 1), GF_Write, 0, 0, dense.cols, dense.rows,
                          const_cast<uchar*>(dense.data), dense.cols, dense.rows, type, 0, 0) == CE_None;
  if (!ok) throw InputError(path.string() + ": GDAL cannot write the GeoTIFF: " + GdalError());
  ds.reset();  // GDALClose writes the file out
  if (CPLGetLastErrorType() == CE_Failure) throw InputError(path.string() + ": GDAL failed closing it: " + GdalError());
  return out;
}

}  // namespace limbus
