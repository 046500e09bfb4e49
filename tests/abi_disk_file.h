// A GOES-R ABI-like netCDF holding a simulated full disk (issue 11's band-only
// reading tests): the disk is rendered in the file's own navigation, so the
// limb lies where the file says it does.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "abi_test_file.h"
#include "limbus/io/image_input.h"
#include "limbus/simulation/disk_simulator.h"
#include "small_scenarios.h"

namespace limbus::test {

// The full-disk 2 km grid at a quarter of its resolution: 1356 x 1356 pixels
// of 2.24e-4 rad, stored in 113 x 113 chunks.
inline Grid QuarterFullDiskGrid() {
  Grid g;
  g.columns = g.rows = 1356;
  g.scale_rad = 4 * 5.6e-5;
  g.x_offset = -0.151844, g.y_offset = 0.151844;
  g.chunk = 113;
  return g;
}

// Writes `g`'s file with SmallScenario's infrared disk (its scene and true
// errors) rendered in that file's navigation; the pixels go to `*pixels`, and
// `g->pixels` points at them (so that the same disk can be written again
// under other navigation).
inline std::filesystem::path WriteSimulatedAbiDisk(
    const std::string& name, Grid* g, cv::Mat* pixels,
    const std::filesystem::path& folder = std::filesystem::temp_directory_path()) {
  const ImageInput nav = ReadImageInput(std::vector<std::filesystem::path>{WriteAbiFile(name + "_nav", *g, folder)});
  DiskScenario sc = SmallScenario();
  sc.nominal = *nav.metadata;
  const SimulatedDisk sim = SimulateDisk(sc);
  sim.image.convertTo(*pixels, CV_16U, sim.image.depth() == CV_8U ? 257.0 : 1.0);
  g->pixels = pixels;
  return WriteAbiFile(name, *g, folder);
}

}  // namespace limbus::test
