// GOES-R ABI netCDF: no real ABI file fits in the repository, so each test
// writes one with libnetcdf, with the variable names and attributes of the
// GOES-R Product User Guide (PUG, vol. 3, L1b Rad; fixed grid section 5.1.2),
// and checks the navigation against the PUG's worked example:
// x = -0.024052 rad, y = 0.095340 rad from 75.0 W is 33.846162 N, 84.690932 W.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <netcdf.h>

#include "limbus/common/errors.h"
#include "limbus/conventions.h"
#include "limbus/io/image_input.h"

namespace limbus {
namespace {

struct Grid {
  int columns = 512, rows = 512;
  // A 512 x 512 crop of the 2 km full-disk grid (x_offset -0.151844, y_offset 0.151844,
  // scale +-5.6e-5 rad) from column 2048 and row 768: the PUG's point is column 234, row 241.
  double x_offset = -0.151844 + 2048 * 5.6e-5, y_offset = 0.151844 - 768 * 5.6e-5;
  bool with_projection = true;
  nc_type attribute_type = NC_DOUBLE;  // real files store float; the PUG example is exact in double
};

std::filesystem::path WriteAbiFile(const std::string& name, const Grid& g) {
  const auto path = std::filesystem::temp_directory_path() / ("limbus_goes_test_" + name + ".nc");
  int nc = 0, dim_y = 0, dim_x = 0, rad = 0, dqf = 0, vx = 0, vy = 0, proj = 0, wl = 0, t = 0;
  EXPECT_EQ(nc_create(path.c_str(), NC_NETCDF4 | NC_CLOBBER, &nc), NC_NOERR);
  nc_def_dim(nc, "y", static_cast<size_t>(g.rows), &dim_y);
  nc_def_dim(nc, "x", static_cast<size_t>(g.columns), &dim_x);
  const int dims[2] = {dim_y, dim_x};
  nc_def_var(nc, "Rad", NC_SHORT, 2, dims, &rad);
  const short fill = 1023;
  nc_put_att_short(nc, rad, "_FillValue", NC_SHORT, 1, &fill);
  nc_put_att_text(nc, rad, "_Unsigned", 4, "true");
  const float rad_scale = 0.1f, rad_offset = -1.0f;
  nc_put_att_float(nc, rad, "scale_factor", NC_FLOAT, 1, &rad_scale);
  nc_put_att_float(nc, rad, "add_offset", NC_FLOAT, 1, &rad_offset);
  nc_def_var(nc, "DQF", NC_BYTE, 2, dims, &dqf);
  nc_def_var(nc, "x", NC_SHORT, 1, &dim_x, &vx);
  nc_def_var(nc, "y", NC_SHORT, 1, &dim_y, &vy);
  const double xs = 5.6e-5, ys = -5.6e-5;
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
  nc_def_var(nc, "band_wavelength", NC_FLOAT, 0, nullptr, &wl);
  nc_def_var(nc, "t", NC_DOUBLE, 0, nullptr, &t);
  EXPECT_EQ(nc_enddef(nc), NC_NOERR);
  std::vector<unsigned short> values(static_cast<size_t>(g.columns * g.rows), 500);
  values[0] = 1023;  // one fill value in the corner
  std::vector<signed char> flags(values.size(), 0);
  std::vector<short> index(static_cast<size_t>(std::max(g.columns, g.rows)));
  for (size_t i = 0; i < index.size(); ++i) index[i] = static_cast<short>(i);
  EXPECT_EQ(nc_put_var_ushort(nc, rad, values.data()), NC_NOERR);
  EXPECT_EQ(nc_put_var_schar(nc, dqf, flags.data()), NC_NOERR);
  EXPECT_EQ(nc_put_var_short(nc, vx, index.data()), NC_NOERR);
  EXPECT_EQ(nc_put_var_short(nc, vy, index.data()), NC_NOERR);
  const float wavelength_um = 10.33f;
  const double t_j2000 = 559872000.5;  // 2017-09-28T12:00:00.5Z
  nc_put_var_float(nc, wl, &wavelength_um);
  nc_put_var_double(nc, t, &t_j2000);
  EXPECT_EQ(nc_close(nc), NC_NOERR);
  return path;
}

TEST(GoesNetcdf, NavigationReproducesThePugWorkedExample) {
  const ImageInput in = ReadImageInput({WriteAbiFile("pug", Grid{})});
  EXPECT_EQ(in.format, "GOES-R ABI netCDF");
  ASSERT_TRUE(in.metadata);
  const ImageMetadata& m = *in.metadata;
  EXPECT_EQ(m.width_px, 512);
  EXPECT_EQ(m.band, Band::kInfrared);  // 10.33 um
  EXPECT_EQ(m.utc.ToIso8601(), "2017-09-28T12:00:00.500Z");
  const auto g = m.Geometry().GeodeticFromPixel({234.0, 241.0});
  ASSERT_TRUE(g.has_value());
  // The PUG gives 6 decimals: +-5e-7 deg of rounding.
  EXPECT_NEAR(DegFromRad(g->lat_rad), 33.846162, 1e-6);
  EXPECT_NEAR(DegFromRad(g->lon_rad), -84.690932, 1e-6);
  const PixelLookup back = m.Geometry().PixelFromGeodetic({RadFromDeg(-84.690932), RadFromDeg(33.846162), 0.0});
  ASSERT_EQ(back.visibility, Visibility::kVisible);
  // 1e-6 deg on the ground at this range is under 1e-3 of a 2 km pixel.
  EXPECT_NEAR(back.pixel.x(), 234.0, 1e-3);
  EXPECT_NEAR(back.pixel.y(), 241.0, 1e-3);
  EXPECT_NEAR(m.satellite.distance_m(), 35786023.0 + 6378137.0, 1e-6);
  EXPECT_EQ(in.image.at<std::uint16_t>(0, 0), 0);  // the fill value
  EXPECT_EQ(in.image.at<std::uint16_t>(5, 5), 500);
}

TEST(GoesNetcdf, FloatAttributesAsInRealFilesStayWithinTheirStoragePrecision) {
  Grid g;
  g.attribute_type = NC_FLOAT;
  const ImageMetadata m = *ReadImageInput({WriteAbiFile("float", g)}).metadata;
  const auto p = m.Geometry().PixelFromGeodetic({RadFromDeg(-84.690932), RadFromDeg(33.846162), 0.0});
  // float32 keeps 24 bits (relative 6e-8): the offset (0.11 rad at most) is off by up to 7e-9 rad and
  // 241 steps of the scale by 241 x 5.6e-5 x 6e-8 = 8e-10 rad; with the PUG's rounding, under 1e-3 px.
  EXPECT_NEAR(p.pixel.x(), 234.0, 1e-3);
  EXPECT_NEAR(p.pixel.y(), 241.0, 1e-3);
}

TEST(GoesNetcdf, AFileWithoutTheProjectionVariableIsAClearError) {
  Grid g;
  g.with_projection = false;
  const auto path = WriteAbiFile("noproj", g);
  try {
    ReadImageInput({path});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("goes_imager_projection"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace limbus
