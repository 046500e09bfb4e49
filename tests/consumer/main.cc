// Uses the installed limbus::core: the pixel of the sub-satellite point.
#include <cstdio>
#include <memory>

#include "limbus/geometry/imaging_geometry.h"
#include "limbus/version.h"

int main() {
  using namespace limbus;
  const ImagingGeometry g(
      BodyEllipsoid::Wgs84(), SatelliteState::FromSubsatellitePoint(0.0, 42164e3),
      std::make_shared<CgmsGeosSensor>(CgmsParameters{1856, 1856, -13642337, -13642337, Sweep::kY}));
  const PixelLookup hit = g.PixelFromGeodetic({0.0, 0.0, 0.0});
  std::printf("limbus %s: sub-satellite pixel %.3f %.3f\n", Version().c_str(), hit.pixel.x(), hit.pixel.y());
  return hit.visibility == Visibility::kVisible && hit.pixel.isApprox(Eigen::Vector2d(1856, 1856)) ? 0 : 1;
}
