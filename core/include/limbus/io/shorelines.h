// limbus/io/shorelines.h -- the world's shorelines and land mask from GSHHG
// (Wessel and Smith's Global Self-consistent, Hierarchical, High-resolution
// Geography, Debian gmt-gshhg-high), read through GMT's C API (libgmt: the
// modules `coast -M` and `grdlandmask`), for the landmark chips (issue 41).
// Nothing here is digitised by hand.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "limbus/landmarks/shoreline_chips.h"

namespace limbus {

struct ShorelineQuery {
  Eigen::Vector4d box_deg = Eigen::Vector4d(-180, 180, -90, 90);  // lon_min, lon_max (may pass 180), lat_min, lat_max
  char resolution = 'h';       // GSHHG's f(ull), h(igh), i(ntermediate), l(ow), c(rude)
  double min_area_km2 = 20.0;  // smaller features are left out (GMT's -A)
  int max_level = 2;           // 1 land/sea, 2 lakes, 3 islands in lakes, 4 ponds in those
};

// The shorelines in the box; GMT cuts them at its 2-degree bins: pieces
// whose ends meet are joined again. InputError when GMT or GSHHG is missing,
// with GMT's own message.
std::vector<Shoreline> ReadShorelines(const ShorelineQuery& query);

// A land mask on a longitude/latitude grid (cell centres at lon0 + i
// lon_step, lat0 + j lat_step), from grdlandmask: 1 land (GSHHG levels 1 and
// 3), 0 water.
struct LandMask {
  double lon0_deg = 0.0, lat0_deg = 0.0, lon_step_deg = 0.0, lat_step_deg = 0.0;
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> land;  // row-major, rows from lat0 upward
  // The nearest cell's value; water outside the grid.
  bool IsLand(double lon_deg, double lat_deg) const;
};
LandMask ReadLandMask(const Eigen::Vector4d& box_deg, double lon_step_deg, double lat_step_deg, char resolution = 'h');

// "GSHHG <version> (<resolution>) through GMT <version>", for reports.
std::string ShorelineSourceDescription(char resolution);

}  // namespace limbus
