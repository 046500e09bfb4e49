// Small synthetic scenes shared by the simulator and pipeline tests.
#pragma once

#include "limbus/conventions.h"
#include "limbus/simulation/disk_simulator.h"
#include "test_util.h"

namespace limbus::test {

// A SEVIRI-like geometry at a quarter of the resolution (928 x 928, 69 arcsec
// pixels): the same projection, small enough to render in a fraction of a second.
inline DiskScenario SmallScenario(Band band = Band::kInfrared) {
  DiskScenario sc;
  sc.source = "small-test-scenario";
  sc.nominal = LoadSample("seviri_fulldisk_0deg.json");
  sc.nominal.width_px = sc.nominal.height_px = 928;
  sc.nominal.sensor =
      std::make_shared<CgmsGeosSensor>(CgmsParameters{463.5, 463.5, -13642337.0 / 4, -13642337.0 / 4, Sweep::kY});
  sc.nominal.scans.lines_per_scan = 3;
  sc.nominal.band = band;
  sc.truth.attitude_error = {RadFromArcsec(100), RadFromArcsec(-60), RadFromArcsec(300)};
  sc.truth.distance_error_m = 5000;
  return sc;
}

// A flat, bright disk on black space: the edge profile is the pixel's box filter.
inline DiskScenario FlatBrightDisk() {
  DiskScenario sc = SmallScenario();
  sc.scene.space_level = 0.0;
  sc.scene.disk_level = 1.0;
  sc.scene.limb_darkening = 0.0;
  return sc;
}

}  // namespace limbus::test
