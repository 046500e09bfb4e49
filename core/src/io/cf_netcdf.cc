#include "limbus/io/cf_netcdf.h"

#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

#include <netcdf.h>

#include "io/netcdf_thread.h"
#include "io/raster_out.h"
#include "limbus/common/errors.h"
#include "limbus/constants.h"
#include "limbus/conventions.h"

namespace limbus {

namespace {

// libnetcdf's status as an InputError naming the file and what was being written.
class Writer {
 public:
  explicit Writer(std::filesystem::path path) : path_(std::move(path)) {
    Check(nc_create(path_.c_str(), NC_NETCDF4 | NC_CLOBBER, &id_), "cannot create it");
  }
  ~Writer() {
    if (id_ >= 0) nc_close(id_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  void Check(int status, const std::string& what) const {
    if (status != NC_NOERR) throw InputError(path_.string() + ": libnetcdf " + what + ": " + nc_strerror(status));
  }
  int id() const { return id_; }
  int Variable(const std::string& name, nc_type type, std::vector<int> dims) {
    int var = 0;
    Check(nc_def_var(id_, name.c_str(), type, static_cast<int>(dims.size()), dims.data(), &var), "variable " + name);
    return var;
  }
  void Text(int var, const std::string& name, const std::string& value) {
    Check(nc_put_att_text(id_, var, name.c_str(), value.size(), value.c_str()), "attribute " + name);
  }
  void Number(int var, const std::string& name, double value) {
    Check(nc_put_att_double(id_, var, name.c_str(), NC_DOUBLE, 1, &value), "attribute " + name);
  }
  void Close() {
    const int id = id_;
    id_ = -1;
    Check(nc_close(id), "closing it");
  }

 private:
  std::filesystem::path path_;
  int id_ = -1;
};

nc_type NetcdfType(int depth) {
  switch (depth) {
    case CV_8U:
      return NC_UBYTE;
    case CV_16U:
      return NC_USHORT;
    case CV_32F:
      return NC_FLOAT;
    default:
      return NC_NAT;
  }
}

// CF's geostationary grid mapping (CF-1.8 appendix F) for the fixed grid.
int DefineGridMapping(Writer& w, const FixedGrid& g) {
  const int var = w.Variable("geostationary", NC_INT, {});
  w.Text(var, "grid_mapping_name", "geostationary");
  w.Number(var, "perspective_point_height", g.height_m);
  w.Number(var, "semi_major_axis", g.a_m);
  w.Number(var, "semi_minor_axis", g.b_m);
  w.Number(var, "longitude_of_projection_origin", g.lon0_deg);
  w.Number(var, "latitude_of_projection_origin", 0.0);
  w.Text(var, "sweep_angle_axis", g.sweep_y ? "y" : "x");
  w.Number(var, "false_easting", 0.0);
  w.Number(var, "false_northing", 0.0);
  // No crs_wkt: GDAL 3.6 takes the WKT's metres for the axes' units and misplaces x/y given in radians.
  w.Text(var, "proj4_string", g.Proj());
  w.Number(var, "limbus_grid_rms_residual_px", g.rms_residual_px);
  w.Number(var, "limbus_grid_max_residual_px", g.max_residual_px);
  w.Text(var, "comment",
         "the CGMS fixed grid closest to the navigation written; limbus_grid_*_residual_px is how far it is from "
         "it (lat and lon place each pixel exactly when that exceeds 0.001 px)");
  return var;
}

// The scan angles of the fixed grid's pixel centres, rad; y runs north (CF's and PROJ's).
std::vector<double> Axis(const FixedGrid& g, int n, bool x) {
  std::vector<double> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    v[static_cast<size_t>(i)] =
        x ? RadFromDeg((i - g.coff) * kCgmsTwoPow16 / g.cfac) : -RadFromDeg((i - g.loff) * kCgmsTwoPow16 / g.lfac);
  return v;
}

void WriteLatLon(Writer& w, int lat, int lon, const ImageMetadata& nav) {
  const ImagingGeometry geometry = nav.Geometry();
  std::vector<float> lat_deg(static_cast<size_t>(nav.width_px)), lon_deg(lat_deg.size());
  for (int l = 0; l < nav.height_px; ++l) {
    for (int c = 0; c < nav.width_px; ++c) {
      const std::optional<Geodetic> g = geometry.GeodeticFromPixel(Eigen::Vector2d(c, l));
      lat_deg[static_cast<size_t>(c)] = g ? static_cast<float>(DegFromRad(g->lat_rad)) : NAN;
      lon_deg[static_cast<size_t>(c)] = g ? static_cast<float>(DegFromRad(g->lon_rad)) : NAN;
    }
    const size_t start[2] = {static_cast<size_t>(l), 0}, count[2] = {1, static_cast<size_t>(nav.width_px)};
    w.Check(nc_put_vara_float(w.id(), lat, start, count, lat_deg.data()), "writing lat");
    w.Check(nc_put_vara_float(w.id(), lon, start, count, lon_deg.data()), "writing lon");
  }
}

int DefineCoordinate(Writer& w, const std::string& name, int dim, const std::string& standard_name, int axis) {
  const int var = w.Variable(name, NC_DOUBLE, {dim});
  w.Text(var, "standard_name", standard_name);
  w.Text(var, "units", "rad");
  w.Text(var, "axis", axis == 0 ? "X" : "Y");
  w.Text(var, "long_name",
         std::string("the fixed grid's ") +
             (axis == 0 ? "E/W scanning angle, east positive" : "N/S elevation angle, north positive"));
  return var;
}

void DefineScalars(Writer& w, const std::vector<CfScalar>& scalars, std::vector<int>* vars) {
  for (const CfScalar& s : scalars) {
    const int var = w.Variable(s.name, NC_DOUBLE, {});
    w.Text(var, "long_name", s.long_name);
    w.Text(var, "units", s.units);
    for (const auto& [k, v] : s.numbers) w.Number(var, k, v);
    for (const auto& [k, v] : s.texts) w.Text(var, k, v);
    vars->push_back(var);
  }
}

}  // namespace

std::vector<CfScalar> CorrectionScalars(const CorrectionEstimate& est, const InrShift& inr,
                                        const CorrectedNavigation& corrected) {
  static const char* kNames[6] = {"pitch", "roll", "yaw", "altitude", "scale_epsilon", "limb_height"};
  static const char* kUnits[6] = {"arc_second", "arc_second", "arc_second", "m", "1", "m"};
  std::vector<CfScalar> out;
  for (size_t k = 0; k < 6; ++k) {
    const std::string status = ToString(est.status[k]);
    bool applied = false;
    for (const std::string& a : corrected.applied) applied = applied || a.rfind(kCorrectionNames[k], 0) == 0;
    out.push_back({std::string(kNames[k]) + "_correction",
                   kUnits[k],
                   std::string(kNames[k]) + " correction, true minus nominal (limbus conventions.h)",
                   est.value[k],
                   {{"sigma", est.sigma[k]}, {"prior_mean", est.prior_mean[k]}, {"prior_sigma", est.prior_sigma[k]}},
                   {{"status", status}, {"applied_to_the_grid", applied ? "yes" : "no"}}});
  }
  const auto shift = [&](const std::string& axis, const std::string& status, double urad, double su, double km,
                         double skm, double px, double spx) {
    const std::string what = "the Earth's apparent shift " + axis +
                             ", true minus nominal navigation, at the "
                             "sub-satellite point";
    out.push_back({"inr_" + axis + "_angle", "microradian", what, urad, {{"sigma", su}}, {{"status", status}}});
    out.push_back({"inr_" + axis + "_ground", "km", what, km, {{"sigma", skm}}, {{"status", status}}});
    out.push_back({"inr_" + axis + "_pixels", "1", what + ", in pixels", px, {{"sigma", spx}}, {{"status", status}}});
  };
  shift("east", inr.east_status, inr.east_urad, inr.east_sigma_urad, inr.east_km, inr.east_sigma_km, inr.east_px,
        inr.east_sigma_px);
  shift("north", inr.north_status, inr.north_urad, inr.north_sigma_urad, inr.north_km, inr.north_sigma_km, inr.north_px,
        inr.north_sigma_px);
  return out;
}

namespace {

CfNetcdfWritten WriteOnThisThread(const cv::Mat& image, const ImageMetadata& nav, const std::filesystem::path& path,
                                  const CfContent& content) {
  internal::CheckRasterForNavigation(image, nav, path, "a netCDF");
  const nc_type type = NetcdfType(image.depth());
  CfNetcdfWritten out;
  out.grid = FitFixedGrid(nav);
  out.lat_lon = out.grid.max_residual_px > kExactGridPx;
  Writer w(path);
  int dim_y = 0, dim_x = 0;
  w.Check(nc_def_dim(w.id(), "y", static_cast<size_t>(nav.height_px), &dim_y), "dimension y");
  w.Check(nc_def_dim(w.id(), "x", static_cast<size_t>(nav.width_px), &dim_x), "dimension x");
  const int vx = DefineCoordinate(w, "x", dim_x, "projection_x_coordinate", 0);
  const int vy = DefineCoordinate(w, "y", dim_y, "projection_y_coordinate", 1);
  DefineGridMapping(w, out.grid);
  const int vt = w.Variable("t", NC_DOUBLE, {});
  w.Text(vt, "standard_name", "time");
  w.Text(vt, "units", "seconds since 1970-01-01 00:00:00");
  w.Text(vt, "long_name", "the image's time (its metadata's utc)");
  const int img = w.Variable("image", type, {dim_y, dim_x});
  const size_t chunk[2] = {static_cast<size_t>(std::min(nav.height_px, 256)),
                           static_cast<size_t>(std::min(nav.width_px, 256))};
  w.Check(nc_def_var_chunking(w.id(), img, NC_CHUNKED, chunk), "chunking image");
  w.Check(nc_def_var_deflate(w.id(), img, 1, 1, 4), "deflating image");
  w.Text(img, "long_name", content.image_long_name);
  w.Text(img, "grid_mapping", "geostationary");
  int lat = -1, lon = -1;
  if (out.lat_lon) {
    w.Text(img, "coordinates", "lat lon");
    lat = w.Variable("lat", NC_FLOAT, {dim_y, dim_x});
    lon = w.Variable("lon", NC_FLOAT, {dim_y, dim_x});
    for (const auto& [var, name, units] :
         {std::tuple{lat, "latitude", "degrees_north"}, std::tuple{lon, "longitude", "degrees_east"}}) {
      w.Check(nc_def_var_chunking(w.id(), var, NC_CHUNKED, chunk), "chunking lat/lon");
      w.Check(nc_def_var_deflate(w.id(), var, 1, 1, 4), "deflating lat/lon");
      const float fill = std::numeric_limits<float>::quiet_NaN();
      w.Check(nc_put_att_float(w.id(), var, "_FillValue", NC_FLOAT, 1, &fill), "lat/lon _FillValue");
      w.Text(var, "standard_name", name);
      w.Text(var, "units", units);
      w.Text(var, "comment", "the navigation's own geodetic position of each pixel's centre (the grid is not it)");
    }
  }
  std::vector<int> scalars;
  DefineScalars(w, content.scalars, &scalars);
  w.Text(NC_GLOBAL, "Conventions", "CF-1.8");
  w.Text(NC_GLOBAL, "title", content.title);
  w.Text(NC_GLOBAL, "history", content.history);
  w.Text(NC_GLOBAL, "source", nav.source);
  for (size_t k = 0; k < content.notes.size(); ++k)
    w.Text(NC_GLOBAL, "limbus_note_" + std::to_string(k + 1), content.notes[k]);
  w.Check(nc_enddef(w.id()), "ending the definitions");
  w.Check(nc_put_var_double(w.id(), vx, Axis(out.grid, nav.width_px, true).data()), "writing x");
  w.Check(nc_put_var_double(w.id(), vy, Axis(out.grid, nav.height_px, false).data()), "writing y");
  const double t_s = nav.utc.UnixSeconds();
  w.Check(nc_put_var_double(w.id(), vt, &t_s), "writing t");
  const cv::Mat dense = image.isContinuous() ? image : image.clone();
  w.Check(nc_put_var(w.id(), img, dense.data), "writing image");
  if (out.lat_lon) WriteLatLon(w, lat, lon, nav);
  for (size_t k = 0; k < scalars.size(); ++k)
    w.Check(nc_put_var_double(w.id(), scalars[k], &content.scalars[k].value), "writing " + content.scalars[k].name);
  w.Close();
  return out;
}

}  // namespace

CfNetcdfWritten WriteCfNetcdf(const cv::Mat& image, const ImageMetadata& nav, const std::filesystem::path& path,
                              const CfContent& content) {
  return internal::OnNetcdfThread([&] { return WriteOnThisThread(image, nav, path, content); });
}

}  // namespace limbus
