// For the satpy comparison (compare_with_satpy.py): Himawari Standard Data
// segment files written from JMA's guide (tests/io/hsd_test_file.h) for satpy's
// ahi_hsd and limbus to read: an infrared disk (band 11) at a fifth of the
// 2 km grid's size, segments FIRST..LAST of 10, little-endian.
// Usage: limbus_write_hsd_files OUT_DIR FIRST LAST [COLUMNS] (default 1100; a tenth as many lines a segment)
#include <cmath>
#include <iostream>
#include <string>

#include "io/hsd_test_file.h"

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::cerr << "usage: limbus_write_hsd_files OUT_DIR FIRST LAST [COLUMNS]\n";
    return 2;
  }
  limbus::test::HsdSpec s;
  if (argc == 5) {  // the same disk on a coarser grid
    const int columns = std::stoi(argv[4]);
    const double scale = static_cast<double>(columns) / s.columns;
    s.cfac = s.lfac = static_cast<std::uint32_t>(std::lround(s.cfac * scale));
    s.coff = s.loff = static_cast<float>(columns / 2) + 0.5f;
    s.columns = columns, s.lines_per_segment = columns / 10;
  }
  std::filesystem::create_directories(argv[1]);
  // The disk by the sphere of the equatorial radius seen from the file's distance: enough for values to compare.
  const double edge_rad = std::asin(s.req_km / s.distance_km);
  for (int k = std::stoi(argv[2]); k <= std::stoi(argv[3]); ++k)
    limbus::test::WriteHsdSegment(argv[1], s, k, [&](int c, int l) -> std::uint16_t {
      const double x = (c + 1 - static_cast<double>(s.coff)) * 65536.0 / s.cfac * M_PI / 180.0;
      const double y = (l + 1 - static_cast<double>(s.loff)) * 65536.0 / s.lfac * M_PI / 180.0;
      if (std::hypot(x, y) > 0.16) return s.outside_count;
      return std::hypot(x, y) < edge_rad ? static_cast<std::uint16_t>(1000 + (c + 3 * l) % 97) : 4000;
    });
  return 0;
}
