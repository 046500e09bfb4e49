// limbus/sensor_model.h -- pixel (column, line) <-> unit view direction in the
// sensor frame (SPEC 1.1; axes and signs in conventions.h).
//
// Two models share one interface:
//  - CgmsGeosSensor: the CGMS 03 normalized geostationary projection, in both
//    sweep conventions; tests/geometry/sensor_model_test.cc checks it against PROJ's
//    +proj=geos on 20 000 points (agreement better than 1e-6 px);
//  - FrameCamera: a pinhole camera with focal length and principal point in
//    pixels.
// Round trips pixel -> direction -> pixel agree to 1e-9 px in the tests.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace limbus {

class SensorModel {
 public:
  virtual ~SensorModel() = default;
  // Unit view direction of the pixel, pointing from the sensor into the scene.
  virtual Eigen::Vector3d ViewDirectionFromPixel(const Eigen::Vector2d& pixel) const = 0;
  // The pixel that sees `direction_in_sensor` (any length > 0); nullopt when
  // the direction is behind the sensor or outside the model's domain.
  virtual std::optional<Eigen::Vector2d> PixelFromViewDirection(const Eigen::Vector3d& direction_in_sensor) const = 0;
  virtual std::string Describe() const = 0;
  virtual std::unique_ptr<SensorModel> Clone() const = 0;
};

enum class Sweep { kY, kX };  // kY: MSG/Elektro (PROJ +sweep=y); kX: GOES-R (+sweep=x)

std::string ToString(Sweep sweep);

struct CgmsParameters {
  double coff = 0.0;  // column of scan angle x = 0 (0-based, see conventions.h)
  double loff = 0.0;  // line of scan angle y = 0
  double cfac = 0.0;  // columns per 2^-16 degree of x; non-zero
  double lfac = 0.0;  // lines per 2^-16 degree of y; non-zero
  Sweep sweep = Sweep::kY;
  // Throws std::invalid_argument naming the field when a value is unusable.
  void Check() const;
};

class CgmsGeosSensor final : public SensorModel {
 public:
  explicit CgmsGeosSensor(const CgmsParameters& parameters);
  const CgmsParameters& parameters() const { return p_; }

  // Scan angles (x east, y south) in radians <-> pixel.
  Eigen::Vector2d ScanAnglesFromPixel(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d PixelFromScanAngles(const Eigen::Vector2d& scan_rad) const;
  // Sensor-frame unit direction <-> scan angles for this sweep.
  Eigen::Vector3d ViewDirectionFromScanAngles(const Eigen::Vector2d& scan_rad) const;
  std::optional<Eigen::Vector2d> ScanAnglesFromViewDirection(const Eigen::Vector3d& direction) const;

  Eigen::Vector3d ViewDirectionFromPixel(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Vector2d> PixelFromViewDirection(const Eigen::Vector3d& direction) const override;
  std::string Describe() const override;
  std::unique_ptr<SensorModel> Clone() const override;

 private:
  CgmsParameters p_;
};

struct FrameCameraParameters {
  double focal_length_px = 0.0;  // > 0
  Eigen::Vector2d principal_point_px = Eigen::Vector2d::Zero();
  void Check() const;
};

class FrameCamera final : public SensorModel {
 public:
  explicit FrameCamera(const FrameCameraParameters& parameters);
  const FrameCameraParameters& parameters() const { return p_; }

  Eigen::Vector3d ViewDirectionFromPixel(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Vector2d> PixelFromViewDirection(const Eigen::Vector3d& direction) const override;
  std::string Describe() const override;
  std::unique_ptr<SensorModel> Clone() const override;

 private:
  FrameCameraParameters p_;
};

}  // namespace limbus
