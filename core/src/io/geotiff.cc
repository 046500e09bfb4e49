#include "limbus/io/geotiff.h"

#include <memory>
#include <mutex>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_frmts.h>
#include <ogr_srs_api.h>

#include "limbus/common/errors.h"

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

}  // namespace

GeoTransformFit WriteGeoTiff(const cv::Mat& image, const ImageMetadata& nav, const std::filesystem::path& path,
                             const std::vector<std::string>& notes) {
  const GDALDataType type = GdalType(image.depth());
  if (image.channels() != 1 || type == GDT_Unknown)
    throw InputError(path.string() +
                     ": a GeoTIFF of one 8- or 16-bit unsigned or float channel is written; the "
                     "image has " +
                     std::to_string(image.channels()) + " channels of depth " + std::to_string(image.depth()));
  if (image.cols != nav.width_px || image.rows != nav.height_px)
    throw InputError(path.string() + ": the image is " + std::to_string(image.cols) + " x " +
                     std::to_string(image.rows) + ", its navigation " + std::to_string(nav.width_px) + " x " +
                     std::to_string(nav.height_px));
  const GeoTransformFit fit = FitGeoTransform(nav);
  CPLErrorReset();
  const std::string wkt = WktOf(fit.grid.Proj());
  static std::once_flag registered;
  std::call_once(registered, [] { GDALRegister_GTiff(); });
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
  bool ok = GDALSetGeoTransform(ds.get(), gt) == CE_None && GDALSetProjection(ds.get(), wkt.c_str()) == CE_None;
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
  return fit;
}

}  // namespace limbus
