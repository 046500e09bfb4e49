// limbus/io/navigation_out.h -- the corrected navigation out of limbus: the
// Earth's shift in the units image navigation people use (INR: pixels, km at
// the sub-satellite point, microradians), a corrected sidecar, and the fixed
// grid (PROJ geos) that comes closest to it, as a pyresample area.
//
// Signs (conventions.h): corrections are true minus nominal; a positive pitch
// moves the Earth west in the image, a positive roll south. The shifts here
// are the Earth's apparent displacement, true minus nominal navigation,
// positive EAST and NORTH.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/disk/correction_estimate.h"
#include "limbus/geometry/image_metadata.h"

namespace limbus {

struct InrShift {
  std::string east_status, north_status;  // the pitch's and the roll's: "estimated", "prior", "fixed"
  double east_urad = 0.0, north_urad = 0.0, east_sigma_urad = 0.0, north_sigma_urad = 0.0;
  double east_km = 0.0, north_km = 0.0, east_sigma_km = 0.0, north_sigma_km = 0.0;  // on the ground at the SSP
  double east_px = 0.0, north_px = 0.0, east_sigma_px = 0.0, north_sigma_px = 0.0;  // in pixels at the SSP
  // The same shift in the stored image's own axes (a SEVIRI column runs west).
  Eigen::Vector2d image_shift_px = Eigen::Vector2d::Zero();  // (column, line)
  Eigen::Vector2d image_sigma_px = Eigen::Vector2d::Zero();
};
InrShift InrShiftOf(const CorrectionEstimate& estimate, const ImageMetadata& nominal);

// The nominal navigation with every estimated correction applied (the
// attitude; the distance for an altitude; the scale epsilon as a CGMS grid's
// LFAC / epsilon), and what could not be: epsilon on a frame camera (one
// focal length) and the limb height (a property of the limb, not of the
// navigation), each when estimated.
struct CorrectedNavigation {
  ImageMetadata metadata;
  std::vector<std::string> applied, not_applied;  // "pitch_arcsec +1.23 (+- 0.40)", "scale_epsilon ...: why"
};
CorrectedNavigation CorrectNavigation(const ImageMetadata& nominal, const CorrectionEstimate& estimate);

// The CGMS fixed grid (COFF, LOFF, CFAC, LFAC of a satellite with no attitude
// error, as PROJ's geos projection draws it) closest to a navigation, by
// least squares on a grid of on-Earth pixels, and how far it is from it: a
// yaw, or a roll on a sweep-y imager (a rotation about an axis the grid does
// not turn about), is not a shift of the grid. Throws InputError when the
// navigation's sensor is not a CGMS geos grid or no pixel sees the Earth.
struct FixedGrid {
  double coff = 0.0, loff = 0.0, cfac = 0.0, lfac = 0.0;
  bool sweep_y = true;
  double lon0_deg = 0.0, height_m = 0.0, a_m = 0.0, b_m = 0.0;  // PROJ geos: lon_0, h, a, b
  double max_residual_px = 0.0, rms_residual_px = 0.0;
  int samples = 0;
  std::string Proj() const;  // "+proj=geos +lon_0=... +h=... +a=... +b=... +sweep=y +units=m +no_defs"
  // The outer edges of the image's pixels in projection metres, as
  // pyresample's area_extent: (x of column -0.5, y of line height - 0.5,
  // x of column width - 0.5, y of line -0.5); reversed for a south-east-first grid.
  Eigen::Vector4d ExtentM(int width_px, int height_px) const;
};
FixedGrid FitFixedGrid(const ImageMetadata& navigation);

// The affine map from a pixel (GDAL's: (0, 0) the top-left corner of the
// first pixel, limbus's pixel centre c at c + 0.5) to the projection metres
// of the fixed grid's PROJ geos, closest to a navigation by least squares
// over its on-Earth pixels: a GDAL GeoTransform. Its rotation terms take up
// most of a yaw, which a grid cannot. Throws as FitFixedGrid.
struct GeoTransformFit {
  FixedGrid grid;                         // its PROJ parameters (and the grid's own fit)
  std::array<double, 6> geo_transform{};  // GDAL's order: x0, dx/dP, dx/dL, y0, dy/dP, dy/dL
  double max_residual_px = 0.0, rms_residual_px = 0.0;
};
GeoTransformFit FitGeoTransform(const ImageMetadata& navigation);

// Two tools agree on a pixel's place when they are within this: issue 42's
// criterion for a written navigation, 1e-3 px. A GeoTransform or a fixed
// grid further from the navigation than this is not written as exact.
constexpr double kExactGridPx = 1e-3;

// Ground control points where no GeoTransform is within kExactGridPx (a roll
// on a sweep-y imager, a yaw): a 16 x 16 grid of on-Earth pixels in GDAL's
// pixel/line (corner origin) and the projection metres of the closest fixed
// grid's PROJ geos; and the lowest polynomial order (1 to 3, GDAL's
// GCP_POLYNOMIAL: least squares over the points) that reproduces the
// navigation within kExactGridPx on a 48 x 48 grid of other pixels, or 3,
// with that polynomial's residual there. Throws as FitFixedGrid.
struct GroundControlPoint {
  double pixel = 0.0, line = 0.0, x_m = 0.0, y_m = 0.0;
};
struct GcpFit {
  FixedGrid grid;
  std::vector<GroundControlPoint> points;
  int polynomial_order = 1;
  double max_residual_px = 0.0, rms_residual_px = 0.0;
};
GcpFit FitGcps(const ImageMetadata& navigation);

// A pyresample area definition (satpy's areas.yaml format) for the grid.
std::string PyresampleAreaYaml(const FixedGrid& grid, const ImageMetadata& navigation, const std::string& area_id,
                               const std::string& description);

}  // namespace limbus
