// `limbus geo`: pixel <-> longitude/latitude for one image's metadata.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "limbus/conventions.h"
#include "limbus/io/metadata.h"
#include "limbus/jobs/disk_job.h"

namespace limbus::app {

std::pair<double, double> ParseNumberPair(const std::string& text, const std::string& what) {
  const auto comma = text.find(',');
  auto number = [&](const std::string& part) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) {
      throw UsageError(what + ": expected two finite numbers as A,B, got \"" + text + "\"");
    }
    return v;
  };
  if (comma == std::string::npos) throw UsageError(what + ": expected two numbers as A,B, got \"" + text + "\"");
  return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

namespace {

struct GeoOptions {
  std::vector<std::string> images;
  std::string meta;
  std::string lonlat;
  std::string pixel;
  bool json = false;
  ReadOptions read;
};

int RunGeo(const GeoOptions& o) {
  ImageMetadata meta;
  if (o.images.empty()) {
    meta = LoadImageMetadata(o.meta);
  } else {
    ImageInput input = ReadImageInput({o.images.begin(), o.images.end()}, o.read);
    meta = MetadataFor(o.meta, &input);
  }
  const ImagingGeometry geometry = meta.Geometry();
  nlohmann::ordered_json out;
  std::ostringstream text;
  text << std::fixed;

  if (!o.lonlat.empty()) {
    const auto [lon_deg, lat_deg] = ParseNumberPair(o.lonlat, "--lonlat");
    if (lat_deg < -90.0 || lat_deg > 90.0) throw UsageError("--lonlat: latitude must be in [-90, 90] deg");
    if (lon_deg < -360.0 || lon_deg > 360.0) throw UsageError("--lonlat: longitude must be in [-360, 360] deg");
    const PixelLookup hit = geometry.PixelFromGeodetic({RadFromDeg(lon_deg), RadFromDeg(lat_deg), 0.0});
    out["lon_deg"] = lon_deg;
    out["lat_deg"] = lat_deg;
    out["visible"] = hit.visibility == Visibility::kVisible;
    text << std::setprecision(6) << "lon " << lon_deg << " deg, lat " << lat_deg << " deg: ";
    if (hit.visibility == Visibility::kVisible) {
      const bool inside = meta.Contains(hit.pixel);
      out["column"] = hit.pixel.x();
      out["line"] = hit.pixel.y();
      out["in_image"] = inside;
      text << "column " << std::setprecision(4) << hit.pixel.x() << ", line " << hit.pixel.y();
      if (!inside)
        text << " (seen by the satellite but outside the " << meta.width_px << " x " << meta.height_px << " image)";
    } else {
      const char* why = hit.visibility == Visibility::kHidden ? "behind the limb as seen from the satellite"
                                                              : "outside the sensor's field of view";
      out["reason"] = why;
      text << "not visible (" << why << ")";
    }
  } else {
    const auto [column, line] = ParseNumberPair(o.pixel, "--pixel");
    const auto g = geometry.GeodeticFromPixel({column, line});
    out["column"] = column;
    out["line"] = line;
    out["in_image"] = meta.Contains({column, line});
    out["on_disk"] = g.has_value();
    text << std::setprecision(4) << "column " << column << ", line " << line << ": ";
    if (g) {
      out["lon_deg"] = DegFromRad(g->lon_rad);
      out["lat_deg"] = DegFromRad(g->lat_rad);
      text << std::setprecision(6) << "lon " << DegFromRad(g->lon_rad) << " deg, lat " << DegFromRad(g->lat_rad)
           << " deg";
    } else {
      text << "off the disk (the line of sight misses the " << meta.body.name() << " body)";
    }
    if (!meta.Contains({column, line}))
      text << " [outside the " << meta.width_px << " x " << meta.height_px << " image]";
  }

  if (o.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << text.str() << "\n";
  }
  return 0;
}

}  // namespace

Command RegisterGeo(CLI::App& app) {
  auto options = std::make_shared<GeoOptions>();
  CLI::App* sub = app.add_subcommand("geo", "Longitude/latitude of a pixel, or the pixel of a longitude/latitude");
  sub->add_option("images", options->images,
                  "The image's files (HRIT segments, GOES-R netCDF): the navigation is read from them");
  sub->add_option("--meta", options->meta, "Image metadata JSON (docs/metadata.md), instead of or over the files");
  AddChannelOption(sub, &options->read);
  auto* lonlat = sub->add_option("--lonlat", options->lonlat, "LON,LAT in degrees (east, north): print its pixel");
  auto* pixel =
      sub->add_option("--pixel", options->pixel, "COL,LINE (0-based, pixel centres at integers): print its lon/lat");
  lonlat->excludes(pixel);
  sub->add_flag("--json", options->json, "Print one JSON object instead of text");
  return {sub, [options] {
            if (options->images.empty() && options->meta.empty())
              throw UsageError("geo: give the image's files or --meta META.json");
            if (options->lonlat.empty() == options->pixel.empty())
              throw UsageError("geo: give exactly one of --lonlat LON,LAT or --pixel COL,LINE");
            return RunGeo(*options);
          }};
}

}  // namespace limbus::app
