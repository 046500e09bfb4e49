#include "limbus/geometry/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "limbus/constants.h"
#include "limbus/conventions.h"

namespace limbus {
namespace {

void RequireFinite(double value, const char* field) {
  if (!std::isfinite(value)) {
    std::ostringstream msg;
    msg << field << " must be a finite number, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

std::string ToString(Sweep sweep) { return sweep == Sweep::kY ? "y" : "x"; }

void CgmsParameters::Check() const {
  RequireFinite(coff, "coff");
  RequireFinite(loff, "loff");
  RequireFinite(cfac, "cfac");
  RequireFinite(lfac, "lfac");
  if (cfac == 0.0) throw std::invalid_argument("cfac must be non-zero (columns per 2^-16 deg)");
  if (lfac == 0.0) throw std::invalid_argument("lfac must be non-zero (lines per 2^-16 deg)");
}

CgmsGeosSensor::CgmsGeosSensor(const CgmsParameters& parameters) : p_(parameters) { p_.Check(); }

Eigen::Vector2d CgmsGeosSensor::ScanAnglesFromPixel(const Eigen::Vector2d& pixel) const {
  const double x_deg = (pixel.x() - p_.coff) * kCgmsTwoPow16 / p_.cfac;
  const double y_deg = (pixel.y() - p_.loff) * kCgmsTwoPow16 / p_.lfac;
  return {RadFromDeg(x_deg), RadFromDeg(y_deg)};
}

Eigen::Vector2d CgmsGeosSensor::PixelFromScanAngles(const Eigen::Vector2d& scan_rad) const {
  return {p_.coff + DegFromRad(scan_rad.x()) * p_.cfac / kCgmsTwoPow16,
          p_.loff + DegFromRad(scan_rad.y()) * p_.lfac / kCgmsTwoPow16};
}

Eigen::Vector3d CgmsGeosSensor::ViewDirectionFromScanAngles(const Eigen::Vector2d& scan) const {
  const double sx = std::sin(scan.x()), cx = std::cos(scan.x());
  const double sy = std::sin(scan.y()), cy = std::cos(scan.y());
  if (p_.sweep == Sweep::kY) return {sx * cy, sy, cx * cy};
  return {sx, cx * sy, cx * cy};
}

std::optional<Eigen::Vector2d> CgmsGeosSensor::ScanAnglesFromViewDirection(const Eigen::Vector3d& d) const {
  const double n = d.norm();
  if (!(n > 0.0) || !std::isfinite(n) || d.z() <= 0.0) return std::nullopt;
  const Eigen::Vector3d u = d / n;
  if (p_.sweep == Sweep::kY) {
    // r = (sin x cos y, sin y, cos x cos y): y from r_y, x from the x-z plane.
    return Eigen::Vector2d(std::atan2(u.x(), u.z()), std::asin(std::clamp(u.y(), -1.0, 1.0)));
  }
  // r = (sin x, cos x sin y, cos x cos y).
  return Eigen::Vector2d(std::asin(std::clamp(u.x(), -1.0, 1.0)), std::atan2(u.y(), u.z()));
}

Eigen::Vector3d CgmsGeosSensor::ViewDirectionFromPixel(const Eigen::Vector2d& pixel) const {
  return ViewDirectionFromScanAngles(ScanAnglesFromPixel(pixel));
}

std::optional<Eigen::Vector2d> CgmsGeosSensor::PixelFromViewDirection(const Eigen::Vector3d& d) const {
  const auto scan = ScanAnglesFromViewDirection(d);
  if (!scan) return std::nullopt;
  return PixelFromScanAngles(*scan);
}

std::string CgmsGeosSensor::Describe() const {
  std::ostringstream s;
  s.precision(10);
  s << "CGMS normalized geostationary projection, sweep " << ToString(p_.sweep) << ", COFF " << p_.coff << ", LOFF "
    << p_.loff << ", CFAC " << p_.cfac << ", LFAC " << p_.lfac;
  return s.str();
}

std::unique_ptr<SensorModel> CgmsGeosSensor::Clone() const { return std::make_unique<CgmsGeosSensor>(*this); }

void FrameCameraParameters::Check() const {
  RequireFinite(focal_length_px, "focal_length_px");
  RequireFinite(principal_point_px.x(), "principal_point_px[0]");
  RequireFinite(principal_point_px.y(), "principal_point_px[1]");
  if (!(focal_length_px > 0.0)) throw std::invalid_argument("focal_length_px must be > 0");
}

FrameCamera::FrameCamera(const FrameCameraParameters& parameters) : p_(parameters) { p_.Check(); }

Eigen::Vector3d FrameCamera::ViewDirectionFromPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xy = (pixel - p_.principal_point_px) / p_.focal_length_px;
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

std::optional<Eigen::Vector2d> FrameCamera::PixelFromViewDirection(const Eigen::Vector3d& d) const {
  if (!(d.z() > 0.0) || !d.allFinite()) return std::nullopt;
  return Eigen::Vector2d(p_.principal_point_px + p_.focal_length_px * d.head<2>() / d.z());
}

std::string FrameCamera::Describe() const {
  std::ostringstream s;
  s.precision(10);
  s << "frame camera, focal length " << p_.focal_length_px << " px, principal point (" << p_.principal_point_px.x()
    << ", " << p_.principal_point_px.y() << ") px";
  return s.str();
}

std::unique_ptr<SensorModel> FrameCamera::Clone() const { return std::make_unique<FrameCamera>(*this); }

}  // namespace limbus
