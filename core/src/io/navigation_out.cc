#include "limbus/io/navigation_out.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Dense>

#include "limbus/common/errors.h"
#include "limbus/constants.h"
#include "limbus/conventions.h"
#include "limbus/geometry/sensor_model.h"

namespace limbus {

namespace {

// The sub-satellite point (on the body's surface below the satellite).
Geodetic SubsatellitePoint(const ImageMetadata& m) {
  const Eigen::Vector3d& p = m.satellite.position_in_ecef_m;
  return {std::atan2(p.y(), p.x()), std::asin(p.z() / p.norm()), 0.0};
}

// d pixel / d (the Earth's east, north shift angle) at the sub-satellite
// point, px/rad: a pitch moves the Earth west, a roll south (conventions.h).
Eigen::Matrix2d PixelPerShiftAngle(const ImageMetadata& nominal) {
  constexpr double h = 1e-6;
  const Geodetic ssp = SubsatellitePoint(nominal);
  ImageMetadata pitched = nominal, rolled = nominal;
  pitched.satellite.attitude.pitch_rad += h;
  rolled.satellite.attitude.roll_rad += h;
  const Eigen::Vector2d p0 = nominal.Geometry().PixelFromGeodetic(ssp).pixel;
  Eigen::Matrix2d j;
  j.col(0) = -(pitched.Geometry().PixelFromGeodetic(ssp).pixel - p0) / h;
  j.col(1) = -(rolled.Geometry().PixelFromGeodetic(ssp).pixel - p0) / h;
  return j;
}

std::string Signed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%+.*f", decimals, v);
  return b;
}

}  // namespace

InrShift InrShiftOf(const CorrectionEstimate& est, const ImageMetadata& nominal) {
  InrShift s;
  s.east_status = ToString(est.status[0]);
  s.north_status = ToString(est.status[1]);
  const double east_rad = -RadFromArcsec(est.value[0]), north_rad = -RadFromArcsec(est.value[1]);
  const double east_sigma_rad = RadFromArcsec(est.sigma[0]), north_sigma_rad = RadFromArcsec(est.sigma[1]);
  s.east_urad = 1e6 * east_rad, s.north_urad = 1e6 * north_rad;
  s.east_sigma_urad = 1e6 * east_sigma_rad, s.north_sigma_urad = 1e6 * north_sigma_rad;
  // On the ground at the sub-satellite point an angle subtends the height above it.
  const double height_km = (nominal.satellite.distance_m() - nominal.body.equatorial_radius_m()) / 1000.0;
  s.east_km = east_rad * height_km, s.north_km = north_rad * height_km;
  s.east_sigma_km = east_sigma_rad * height_km, s.north_sigma_km = north_sigma_rad * height_km;
  const Eigen::Matrix2d j = PixelPerShiftAngle(nominal);
  const double px_east = j.col(0).norm(), px_north = j.col(1).norm();
  s.east_px = east_rad * px_east, s.north_px = north_rad * px_north;
  s.east_sigma_px = east_sigma_rad * px_east, s.north_sigma_px = north_sigma_rad * px_north;
  s.image_shift_px = j * Eigen::Vector2d(east_rad, north_rad);
  const Eigen::Matrix2d spread = j * Eigen::Vector2d(east_sigma_rad, north_sigma_rad).asDiagonal();
  s.image_sigma_px = spread.rowwise().norm();
  return s;
}

CorrectedNavigation CorrectNavigation(const ImageMetadata& nominal, const CorrectionEstimate& est) {
  CorrectedNavigation out;
  out.metadata = nominal;
  const auto estimated = [&](size_t k) { return est.status[k] == ParameterStatus::kEstimated; };
  const auto line = [&](size_t k, int decimals) {
    return std::string(kCorrectionNames[k]) + " " + Signed(est.value[k], decimals) + " (+- " +
           Signed(est.sigma[k], decimals).substr(1) + ")";
  };
  RollPitchYaw& att = out.metadata.satellite.attitude;
  double* angles[3] = {&att.pitch_rad, &att.roll_rad, &att.yaw_rad};
  for (size_t k = 0; k < 3; ++k) {
    if (!estimated(k)) continue;
    *angles[k] += RadFromArcsec(est.value[k]);
    out.applied.push_back(line(k, 3));
  }
  if (estimated(3)) {
    const double d = nominal.satellite.distance_m();
    out.metadata.satellite.position_in_ecef_m *= (d + est.value[3]) / d;
    out.applied.push_back(line(3, 1));
  }
  // Epsilon multiplies the scan direction's y (SPEC 1.8); a CGMS grid's LFAC / epsilon scales the scan angle
  // instead: atan(tan(t) / eps) - t / eps = (t - sin(2t) / 2)(eps - 1) ~ (2/3) t^3 (eps - 1) apart at angle t.
  const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(nominal.sensor.get());
  if (estimated(4) && cgms && est.value[4] > 0.0) {
    CgmsParameters p = cgms->parameters();
    p.lfac /= est.value[4];
    out.metadata.sensor = std::make_shared<CgmsGeosSensor>(p);
    const double edge_rad = std::asin(nominal.body.equatorial_radius_m() / nominal.satellite.distance_m());
    const double bound_px =
        2.0 / 3.0 * std::pow(edge_rad, 3) * std::abs(est.value[4] - 1.0) / RadFromDeg(kCgmsTwoPow16 / std::abs(p.lfac));
    char bound[96];
    std::snprintf(bound, sizeof bound, " as LFAC / epsilon (within %.4f px of the scaled scan direction)", bound_px);
    out.applied.push_back(line(4, 8) + bound);
  } else if (estimated(4)) {
    out.not_applied.push_back(line(4, 8) + ": a frame camera's sensor has one focal length, no line scale of its own");
  }
  if (estimated(5))
    out.not_applied.push_back(line(5, 1) +
                              ": a property of the limb (limbus disk --limb-height-m), not of the navigation");
  return out;
}

std::string FixedGrid::Proj() const {
  std::ostringstream s;
  s.precision(12);
  s << "+proj=geos +lon_0=" << lon0_deg << " +h=" << height_m << " +a=" << a_m << " +b=" << b_m
    << " +sweep=" << (sweep_y ? "y" : "x") << " +units=m +no_defs";
  return s.str();
}

Eigen::Vector4d FixedGrid::ExtentM(int width_px, int height_px) const {
  const auto x = [&](double c) { return RadFromDeg((c - coff) * kCgmsTwoPow16 / cfac) * height_m; };
  const auto y = [&](double l) {
    return -RadFromDeg((l - loff) * kCgmsTwoPow16 / lfac) * height_m;
  };  // scan y runs south
  return {x(-0.5), y(height_px - 0.5), x(width_px - 0.5), y(-0.5)};
}

namespace {

// On-Earth pixels on a `per_axis` x `per_axis` grid and the scan angles
// (deg) PROJ's satellite (on the equator at the navigation's distance, no
// attitude, no mounting) sees their ground at; `g` gets the projection's
// parameters.
struct GridSamples {
  std::vector<Eigen::Vector2d> pixel, scan_deg;
};
GridSamples SampleFixedGrid(const ImageMetadata& nav, FixedGrid* g, int per_axis = 48) {
  const auto* cgms = dynamic_cast<const CgmsGeosSensor*>(nav.sensor.get());
  if (!cgms)
    throw InputError(nav.source + ": the navigation is not a CGMS geos grid (" +
                     (nav.sensor ? nav.sensor->Describe() : std::string("no sensor")) +
                     "): PROJ's geos projection cannot draw it");
  const Geodetic ssp = SubsatellitePoint(nav);
  g->lon0_deg = DegFromRad(ssp.lon_rad);
  g->a_m = nav.body.equatorial_radius_m();
  g->b_m = nav.body.polar_radius_m();
  g->height_m = nav.satellite.distance_m() - g->a_m;
  g->sweep_y = cgms->parameters().sweep == Sweep::kY;
  ImageMetadata ideal = nav;
  ideal.satellite = SatelliteState::FromSubsatellitePoint(ssp.lon_rad, nav.satellite.distance_m());
  const ImagingGeometry seen = nav.Geometry(), drawn = ideal.Geometry();
  GridSamples s;
  const int step_x = std::max(1, nav.width_px / per_axis), step_y = std::max(1, nav.height_px / per_axis);
  // Offset by half a step: pixels between the fit's, when a coarser grid is checked against a finer one.
  for (int l = step_y / 2; l < nav.height_px; l += step_y)
    for (int c = step_x / 2; c < nav.width_px; c += step_x) {
      const std::optional<Geodetic> ground = seen.GeodeticFromPixel(Eigen::Vector2d(c, l));
      if (!ground) continue;
      const PixelLookup look = drawn.PixelFromGeodetic(*ground);
      if (look.visibility != Visibility::kVisible) continue;
      s.pixel.emplace_back(c, l);
      const Eigen::Vector2d a = cgms->ScanAnglesFromPixel(look.pixel);
      s.scan_deg.emplace_back(DegFromRad(a.x()), DegFromRad(a.y()));
    }
  g->samples = static_cast<int>(s.pixel.size());
  if (g->samples < 3) throw InputError(nav.source + ": no pixel of the image sees the Earth: no fixed grid to fit");
  return s;
}

}  // namespace

FixedGrid FitFixedGrid(const ImageMetadata& nav) {
  FixedGrid g;
  const GridSamples s = SampleFixedGrid(nav, &g);
  // Per axis: scan angle = slope (pixel - offset); a yaw would need the other axis too.
  Eigen::MatrixXd a(g.samples, 2);
  std::array<Eigen::VectorXd, 2> angle{Eigen::VectorXd(g.samples), Eigen::VectorXd(g.samples)};
  std::array<Eigen::Vector2d, 2> fit;
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < g.samples; ++i) {
      a(i, 0) = 1.0, a(i, 1) = s.pixel[static_cast<size_t>(i)][axis];
      angle[static_cast<size_t>(axis)][i] = s.scan_deg[static_cast<size_t>(i)][axis];
    }
    fit[static_cast<size_t>(axis)] = a.colPivHouseholderQr().solve(angle[static_cast<size_t>(axis)]);
  }
  g.cfac = kCgmsTwoPow16 / fit[0][1], g.coff = -fit[0][0] / fit[0][1];
  g.lfac = kCgmsTwoPow16 / fit[1][1], g.loff = -fit[1][0] / fit[1][1];
  double sum2 = 0.0;
  for (int i = 0; i < g.samples; ++i) {
    const Eigen::Vector2d& p = s.pixel[static_cast<size_t>(i)];
    const Eigen::Vector2d r((angle[0][i] - fit[0][0] - fit[0][1] * p.x()) / fit[0][1],
                            (angle[1][i] - fit[1][0] - fit[1][1] * p.y()) / fit[1][1]);
    sum2 += r.squaredNorm();
    g.max_residual_px = std::max(g.max_residual_px, r.norm());
  }
  g.rms_residual_px = std::sqrt(sum2 / g.samples);
  return g;
}

GeoTransformFit FitGeoTransform(const ImageMetadata& nav) {
  GeoTransformFit out;
  out.grid = FitFixedGrid(nav);
  const GridSamples s = SampleFixedGrid(nav, &out.grid);
  const int n = out.grid.samples;
  Eigen::MatrixXd a(n, 3);
  Eigen::MatrixXd xy(n, 2);  // projection metres: the scan angle times h; PROJ's y runs north, the scan's south
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = s.pixel[static_cast<size_t>(i)];
    a.row(i) << 1.0, p.x() + 0.5, p.y() + 0.5;
    xy.row(i) << RadFromDeg(s.scan_deg[static_cast<size_t>(i)].x()) * out.grid.height_m,
        -RadFromDeg(s.scan_deg[static_cast<size_t>(i)].y()) * out.grid.height_m;
  }
  const Eigen::MatrixXd coef = a.colPivHouseholderQr().solve(xy);  // 3 x 2
  out.geo_transform = {coef(0, 0), coef(1, 0), coef(2, 0), coef(0, 1), coef(1, 1), coef(2, 1)};
  Eigen::Matrix2d m;
  m << coef(1, 0), coef(2, 0), coef(1, 1), coef(2, 1);  // metres per (pixel, line)
  const Eigen::Matrix2d px_per_m = m.inverse();
  const Eigen::MatrixXd residual_m = xy - a * coef;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = (px_per_m * residual_m.row(i).transpose()).norm();
    sum2 += r * r;
    out.max_residual_px = std::max(out.max_residual_px, r);
  }
  out.rms_residual_px = std::sqrt(sum2 / n);
  return out;
}

namespace {

// The monomials u^i v^j, i + j <= order, in GDAL's order (1, u, v, u^2, uv, v^2, u^3, u^2 v, u v^2, v^3).
Eigen::VectorXd Monomials(int order, double u, double v) {
  Eigen::VectorXd t((order + 1) * (order + 2) / 2);
  int k = 0;
  for (int degree = 0; degree <= order; ++degree)
    for (int j = 0; j <= degree; ++j) t[k++] = std::pow(u, degree - j) * std::pow(v, j);
  return t;
}

}  // namespace

GcpFit FitGcps(const ImageMetadata& nav) {
  GcpFit out;
  out.grid = FitFixedGrid(nav);
  FixedGrid scratch;
  const GridSamples gcp = SampleFixedGrid(nav, &scratch, 16);
  const GridSamples check = SampleFixedGrid(nav, &scratch, 48);
  const double h = out.grid.height_m;
  const auto metres = [h](const Eigen::Vector2d& scan_deg) {
    return Eigen::Vector2d(RadFromDeg(scan_deg.x()) * h, -RadFromDeg(scan_deg.y()) * h);
  };
  for (size_t i = 0; i < gcp.pixel.size(); ++i) {
    const Eigen::Vector2d m = metres(gcp.scan_deg[i]);
    out.points.push_back({gcp.pixel[i].x() + 0.5, gcp.pixel[i].y() + 0.5, m.x(), m.y()});
  }
  // Centred and scaled pixel coordinates keep the cubic's normal equations well conditioned; the fitted map is the
  // same.
  const double cu = 0.5 * nav.width_px, cv = 0.5 * nav.height_px, scale = 0.5 * std::max(nav.width_px, nav.height_px);
  const double metres_per_px = std::abs(RadFromDeg(kCgmsTwoPow16 / out.grid.cfac)) * h;
  for (int order = 1; order <= 3; ++order) {
    const int terms = (order + 1) * (order + 2) / 2;
    if (static_cast<int>(out.points.size()) < 2 * terms) break;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(out.points.size()), terms);
    Eigen::MatrixXd xy(a.rows(), 2);
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const GroundControlPoint& p = out.points[static_cast<size_t>(i)];
      a.row(i) = Monomials(order, (p.pixel - cu) / scale, (p.line - cv) / scale).transpose();
      xy.row(i) << p.x_m, p.y_m;
    }
    const Eigen::MatrixXd coef = a.colPivHouseholderQr().solve(xy);
    double sum2 = 0.0, worst = 0.0;
    for (size_t i = 0; i < check.pixel.size(); ++i) {
      const Eigen::Vector2d fitted =
          (Monomials(order, (check.pixel[i].x() + 0.5 - cu) / scale, (check.pixel[i].y() + 0.5 - cv) / scale)
               .transpose() *
           coef)
              .transpose();
      const double r = (fitted - metres(check.scan_deg[i])).norm() / metres_per_px;
      sum2 += r * r, worst = std::max(worst, r);
    }
    out.polynomial_order = order;
    out.rms_residual_px = std::sqrt(sum2 / static_cast<double>(check.pixel.size()));
    out.max_residual_px = worst;
    if (worst <= kExactGridPx) break;
  }
  return out;
}

std::string PyresampleAreaYaml(const FixedGrid& g, const ImageMetadata& nav, const std::string& area_id,
                               const std::string& description) {
  const Eigen::Vector4d e = g.ExtentM(nav.width_px, nav.height_px);
  std::ostringstream s;
  s.precision(15);
  s << area_id << ":\n"
    << "  description: \"" << description << "\"\n"
    << "  projection:\n"
    << "    proj: geos\n"
    << "    lon_0: " << g.lon0_deg << "\n"
    << "    h: " << g.height_m << "\n"
    << "    a: " << g.a_m << "\n"
    << "    b: " << g.b_m << "\n"
    << "    sweep: " << (g.sweep_y ? "y" : "x") << "\n"
    << "    units: m\n"
    << "  shape:\n"
    << "    height: " << nav.height_px << "\n"
    << "    width: " << nav.width_px << "\n"
    << "  area_extent:\n"
    << "    lower_left_xy: [" << e[0] << ", " << e[1] << "]\n"
    << "    upper_right_xy: [" << e[2] << ", " << e[3] << "]\n"
    << "    units: m\n";
  return s.str();
}

}  // namespace limbus
