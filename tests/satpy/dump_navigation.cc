// For the satpy comparison (compare_with_satpy.py): what limbus's readers
// make of a set of files, on a grid of pixels. Writes JSON: the format, the
// image size, and for every STEP-th column and line the pixel's value and
// its geodetic longitude and latitude (null off the disk). With one FILE
// ending .json, that sidecar's navigation alone (values null).
// Usage: limbus_dump_navigation STEP OUT.json FILE...
#include <cmath>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "limbus/conventions.h"
#include "limbus/io/image_input.h"
#include "limbus/io/metadata.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: limbus_dump_navigation STEP OUT.json FILE...\n";
    return 2;
  }
  try {
    const int step = std::stoi(argv[1]);
    const std::vector<std::filesystem::path> files(argv + 3, argv + argc);
    const bool sidecar = files.size() == 1 && files.front().extension() == ".json";
    const limbus::ImageInput in = sidecar ? limbus::ImageInput{} : limbus::ReadImageInput(files);
    const limbus::ImageMetadata meta = sidecar ? limbus::LoadImageMetadata(files.front()) : in.metadata.value();
    const limbus::ImagingGeometry geometry = meta.Geometry();
    nlohmann::json out = {
        {"format", sidecar ? "sidecar" : in.format}, {"width", meta.width_px}, {"height", meta.height_px}};
    nlohmann::json& pixels = out["pixels"] = nlohmann::json::array();
    for (int line = 0; line < meta.height_px; line += step)
      for (int column = 0; column < meta.width_px; column += step) {
        nlohmann::json value = nullptr;
        if (!sidecar)
          value = in.image.depth() == CV_16U ? in.image.at<std::uint16_t>(line, column)
                                             : in.image.at<std::uint8_t>(line, column);
        nlohmann::json p = {{"column", column}, {"line", line}, {"value", value}, {"lon", nullptr}, {"lat", nullptr}};
        if (const auto g = geometry.GeodeticFromPixel({column, line}))
          p["lon"] = limbus::DegFromRad(g->lon_rad), p["lat"] = limbus::DegFromRad(g->lat_rad);
        pixels.push_back(p);
      }
    std::ofstream(argv[2]) << out.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "limbus_dump_navigation: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
