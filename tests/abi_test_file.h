// A GOES-R ABI L1b netCDF-4 file with the PUG's variable names and attributes
// (Rad, DQF, x, y, goes_imager_projection, band_wavelength, t), written with
// libnetcdf for the reader's tests and benchmark: no real ABI file fits in the
// repository.
#pragma once

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <netcdf.h>
#include <opencv2/core.hpp>

namespace limbus::test {

inline void Check(int status) {
  if (status != NC_NOERR) throw std::runtime_error(std::string("libnetcdf: ") + nc_strerror(status));
}

struct Grid {
  int columns = 512, rows = 512;
  // A 512 x 512 crop of the 2 km full-disk grid (x_offset -0.151844, y_offset 0.151844,
  // scale +-5.6e-5 rad) from column 2048 and row 768: the PUG's point is column 234, row 241.
  double x_offset = -0.151844 + 2048 * 5.6e-5, y_offset = 0.151844 - 768 * 5.6e-5;
  bool with_projection = true;
  nc_type attribute_type = NC_DOUBLE;  // real files store float; the PUG example is exact in double
  int mode = NC_NETCDF4;               // real files are netCDF-4; NC_64BIT_DATA (CDF-5) for the fuzz seeds
  // Rad at row 1, column 1 (the rest 500, the corner the fill value 1023), as a
  // short's bits: above 32767 it is a negative short that _Unsigned turns back.
  unsigned short value_1_1 = 500;
  signed char dqf_1_1 = 0;    // DQF there (0 elsewhere)
  bool gradient = false;      // Rad 100 + (row + 2 column) % 800 instead of 500 (where each pixel came from shows)
  int chunk = 0;              // > 0: Rad stored in chunk x chunk blocks (real files: 226 x 226), deflated
  double scale_rad = 5.6e-5;  // the scan angle step (x; y is its negative); 5.6e-5 rad is the 2 km grid's
  const cv::Mat* pixels = nullptr;  // CV_16UC1 rows x columns: Rad instead of 500 (the corner still the fill value)
  std::string time_coverage_start;  // the global attribute, when not empty (real files: "2017-09-28T11:55:21.7Z")
  double t_j2000 = 559872000.5;     // the variable t: 2017-09-28T12:00:00.5Z
};

inline std::filesystem::path WriteAbiFile(const std::string& name, const Grid& g,
                                          std::filesystem::path folder = std::filesystem::temp_directory_path()) {
  const auto path = folder / ("limbus_goes_test_" + name + ".nc");
  int nc = 0, dim_y = 0, dim_x = 0, rad = 0, dqf = 0, vx = 0, vy = 0, proj = 0, wl = 0, t = 0;
  Check(nc_create(path.c_str(), g.mode | NC_CLOBBER, &nc));
  nc_def_dim(nc, "y", static_cast<size_t>(g.rows), &dim_y);
  nc_def_dim(nc, "x", static_cast<size_t>(g.columns), &dim_x);
  const int dims[2] = {dim_y, dim_x};
  nc_def_var(nc, "Rad", NC_SHORT, 2, dims, &rad);
  const short fill = 1023;
  nc_put_att_short(nc, rad, "_FillValue", NC_SHORT, 1, &fill);
  nc_put_att_text(nc, rad, "_Unsigned", 4, "true");
  if (g.chunk > 0) {
    const size_t chunks[2] = {static_cast<size_t>(g.chunk), static_cast<size_t>(g.chunk)};
    Check(nc_def_var_chunking(nc, rad, NC_CHUNKED, chunks));
    Check(nc_def_var_deflate(nc, rad, 0, 1, 1));
  }
  const float rad_scale = 0.1f, rad_offset = -1.0f;
  nc_put_att_float(nc, rad, "scale_factor", NC_FLOAT, 1, &rad_scale);
  nc_put_att_float(nc, rad, "add_offset", NC_FLOAT, 1, &rad_offset);
  nc_def_var(nc, "DQF", NC_BYTE, 2, dims, &dqf);
  nc_def_var(nc, "x", NC_SHORT, 1, &dim_x, &vx);
  nc_def_var(nc, "y", NC_SHORT, 1, &dim_y, &vy);
  const double xs = g.scale_rad, ys = -g.scale_rad;
  if (g.attribute_type == NC_DOUBLE) {
    nc_put_att_double(nc, vx, "scale_factor", NC_DOUBLE, 1, &xs);
    nc_put_att_double(nc, vx, "add_offset", NC_DOUBLE, 1, &g.x_offset);
    nc_put_att_double(nc, vy, "scale_factor", NC_DOUBLE, 1, &ys);
    nc_put_att_double(nc, vy, "add_offset", NC_DOUBLE, 1, &g.y_offset);
  } else {
    const float fxs = static_cast<float>(xs), fys = static_cast<float>(ys);
    const float fxo = static_cast<float>(g.x_offset), fyo = static_cast<float>(g.y_offset);
    nc_put_att_float(nc, vx, "scale_factor", NC_FLOAT, 1, &fxs);
    nc_put_att_float(nc, vx, "add_offset", NC_FLOAT, 1, &fxo);
    nc_put_att_float(nc, vy, "scale_factor", NC_FLOAT, 1, &fys);
    nc_put_att_float(nc, vy, "add_offset", NC_FLOAT, 1, &fyo);
  }
  if (g.with_projection) {
    nc_def_var(nc, "goes_imager_projection", NC_INT, 0, nullptr, &proj);
    const double h = 35786023.0, a = 6378137.0, b = 6356752.31414, lon = -75.0, lat = 0.0;
    nc_put_att_text(nc, proj, "grid_mapping_name", 13, "geostationary");
    nc_put_att_double(nc, proj, "perspective_point_height", NC_DOUBLE, 1, &h);
    nc_put_att_double(nc, proj, "semi_major_axis", NC_DOUBLE, 1, &a);
    nc_put_att_double(nc, proj, "semi_minor_axis", NC_DOUBLE, 1, &b);
    nc_put_att_double(nc, proj, "latitude_of_projection_origin", NC_DOUBLE, 1, &lat);
    nc_put_att_double(nc, proj, "longitude_of_projection_origin", NC_DOUBLE, 1, &lon);
    nc_put_att_text(nc, proj, "sweep_angle_axis", 1, "x");
  }
  if (!g.time_coverage_start.empty())
    nc_put_att_text(nc, NC_GLOBAL, "time_coverage_start", g.time_coverage_start.size(), g.time_coverage_start.c_str());
  nc_def_var(nc, "band_wavelength", NC_FLOAT, 0, nullptr, &wl);
  nc_def_var(nc, "t", NC_DOUBLE, 0, nullptr, &t);
  Check(nc_enddef(nc));
  std::vector<unsigned short> values(static_cast<size_t>(g.columns * g.rows), 500);
  if (g.pixels)
    for (int row = 0; row < g.rows; ++row)
      for (int c = 0; c < g.columns; ++c)
        values[static_cast<size_t>(row * g.columns + c)] = g.pixels->at<std::uint16_t>(row, c);
  if (g.gradient)
    for (int row = 0; row < g.rows; ++row)
      for (int c = 0; c < g.columns; ++c)
        values[static_cast<size_t>(row * g.columns + c)] = static_cast<unsigned short>(100 + (row + 2 * c) % 800);
  values[0] = 1023;  // one fill value in the corner
  values[static_cast<size_t>(g.columns + 1)] = g.value_1_1;
  std::vector<short> stored(values.size());
  std::memcpy(stored.data(), values.data(), values.size() * sizeof(short));  // the bits, as ABI files store them
  std::vector<signed char> flags(values.size(), 0);
  flags[static_cast<size_t>(g.columns + 1)] = g.dqf_1_1;
  std::vector<short> index(static_cast<size_t>(std::max(g.columns, g.rows)));
  for (size_t i = 0; i < index.size(); ++i) index[i] = static_cast<short>(i);
  Check(nc_put_var_short(nc, rad, stored.data()));
  Check(nc_put_var_schar(nc, dqf, flags.data()));
  Check(nc_put_var_short(nc, vx, index.data()));
  Check(nc_put_var_short(nc, vy, index.data()));
  const float wavelength_um = 10.33f;
  nc_put_var_float(nc, wl, &wavelength_um);
  nc_put_var_double(nc, t, &g.t_j2000);
  Check(nc_close(nc));
  return path;
}

}  // namespace limbus::test
