// The views' inputs from results and reports, their options and their
// layout file: what the program does before it draws (no VTK; the drawing is
// in the render module, viewer/render_module.h).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "limbus/common/errors.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/image_input.h"
#include "limbus/io/landmark_files.h"
#include "limbus/io/limits.h"
#include "limbus/io/metadata.h"
#include "limbus/io/navigation_out.h"
#include "viewer/viewer.h"

namespace limbus::app {

void AddOverlayOptions(CLI::App* command, ViewOptions* o) {
  command->add_option("--overlay", o->overlays,
                      "Add an overlay or analysis from a plugin, by name (repeatable; see limbus plugins)");
  command->add_flag(
      "--no-default-overlays", [o](std::int64_t) { o->default_overlays = false; },
      "Leave out the built-in overlays (residual whiskers, limb coverage)");
}

void AddLayoutOption(CLI::App* command, std::string* path) {
  command->add_option("--layout", *path,
                      "Also write each viewport's name and pixel rectangle (x right, y down from the top left) as "
                      "JSON: {\"viewports\": [{\"name\": \"image\", \"rect\": [x0, y0, x1, y1]}, ...]}");
}

void ParseSize(const std::string& text, ViewOptions* o) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || w < 64 || h < 64 || w > 8192 || h > 8192 || !in.eof())
    throw InputError("--size: expected WxH with each side from 64 to 8192, got \"" + text + "\"");
  o->width_px = w;
  o->height_px = h;
}

namespace {

DiskSceneInput SceneInput(const DiskReportSummary& summary, const std::vector<EdgePointRecord>& points,
                          const cv::Mat& image, const std::string& title) {
  DiskSceneInput in;
  in.image = image;
  in.fitted_px = summary.fitted_image_px;
  in.reference_px = summary.reference_image_px;
  in.geometric_fit_px = summary.geometric_fit_image_px;
  in.estimate_limb_px = summary.estimate_limb_px;
  in.geometric_fit_limb_px = summary.geometric_fit_limb_px;
  in.reference_limb_px = summary.reference_limb_px;
  in.shift_measured = ShiftMeasured(summary);
  // The INR sigmas at the sub-satellite point, east-west along the columns and north-south along the lines.
  if (std::isfinite(summary.inr_east[1]) && std::isfinite(summary.inr_north[1]))
    in.shift_sigma_px = {summary.inr_east[1], summary.inr_north[1]};
  for (const auto& p : points) in.points.push_back({p.pixel, ToString(p.flag), p.residual_m});
  in.text_lines.push_back(VerdictLine(summary));
  in.text_lines.push_back(title);
  std::string source =
      "source: " + summary.source_format + (summary.source_channel.empty() ? "" : " " + summary.source_channel) + ",";
  for (const auto& f : summary.image_files) source += " " + std::filesystem::path(f).filename().string();
  in.text_lines.push_back(source);
  in.half_turn = !summary.orientation.north_up && !summary.orientation.east_right;
  if (in.half_turn) in.text_lines.push_back("drawn north up: the stored image turned half a turn");
  for (const auto& line : CorrectionTextLines(summary)) in.text_lines.push_back(line);
  return in;
}

}  // namespace

DiskSceneInput SceneInputFromReport(const DiskReport& report, const DiskPipelineOptions& options, const cv::Mat& image,
                                    const std::string& title, const ImageInput* source, const LandmarkReport* landmarks,
                                    const ImageMetadata* navigation) {
  DiskSceneInput in =
      SceneInput(SummariseDiskReport(report, options, title, "", source, navigation), report.points, image, title);
  if (!landmarks) return in;
  for (const LandmarkChip& c : landmarks->chips) {
    if (c.coast_px.empty() || !c.centre_px.allFinite()) continue;
    SceneChip chip;
    const Eigen::Vector2d moved = c.predicted_shift_px.allFinite() ? c.predicted_shift_px : Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : c.coast_px) chip.coast_px.push_back(p + moved);
    chip.centre_px = c.centre_px;
    chip.accepted = c.flag == ChipFlag::kAccepted;
    chip.shift_px = chip.accepted ? c.shift_px : Eigen::Vector2d::Zero();
    in.chips.push_back(std::move(chip));
  }
  for (const std::string& line : LandmarkTextLines(*landmarks)) in.text_lines.push_back(line);
  return in;
}

nlohmann::json ReadJsonFile(const std::string& path, const std::string& what) {
  const std::string text = ReadTextFile(path, what);  // bounded: limbus/io/limits.h
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
}

std::string ReportFormat(const nlohmann::json& r, const std::string& path) {
  const std::string format = r.is_object() ? r.value("format", "") : "";
  if (format != "limbus-disk-report" && format != "limbus-target-report" && format != "limbus-target-observations")
    throw InputError(path +
                     ": field 'format': expected \"limbus-disk-report\" (limbus disk), \"limbus-target-report\" "
                     "(limbus targets solve) or \"limbus-target-observations\" (docs/targets.md)");
  return format;
}

namespace {

// A relative path is taken from the working directory, as limbus disk wrote
// it, or else from the report's own directory (a report moved with its files).
std::string LocateBesideReport(const std::string& file, const std::string& report_path) {
  const std::filesystem::path given(file);
  if (given.is_absolute() || std::filesystem::exists(given)) return given.string();
  return (std::filesystem::path(report_path).parent_path() / given).string();
}

// Why `path` is no file to read ("does not exist", "is not a regular file":
// a folder, a FIFO), or empty when it is one.
std::string NotThere(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return "";
  return std::filesystem::exists(path, ec) ? "is not a regular file" : "does not exist";
}

// The report's estimate as CorrectNavigation takes it: values, sigmas and
// statuses (a status other than estimated leaves the value out).
CorrectionEstimate EstimateOf(const DiskReportSummary& s) {
  CorrectionEstimate e;
  const Corrections& c = s.corrections;
  e.value = {c.pitch_arcsec, c.roll_arcsec, c.yaw_arcsec, c.altitude_m, c.scale_epsilon, s.limb_height_m};
  e.sigma = s.sigma;
  for (size_t k = 0; k < 6; ++k)
    e.status[k] = s.status[k] == "estimated" ? ParameterStatus::kEstimated
                  : s.status[k] == "fixed"   ? ParameterStatus::kFixed
                                             : ParameterStatus::kPrior;
  return e;
}

// The report's chips (from its chips file) as the view draws them: each
// chip's coast a straight piece of its length through its centre along the
// coast, moved from the nominal to the report's corrected navigation (the
// chips file keeps no polylines), and each accepted chip's measured shift.
// Appends what cannot be drawn to `missing`.
std::vector<SceneChip> ChipsOfReport(const nlohmann::json& r, const std::string& path, const DiskReportSummary& summary,
                                     const ImageInput* input, std::vector<std::string>* missing) {
  const auto marks = r.find("landmarks");
  if (marks == r.end() || !marks->is_object()) return {};
  if (!marks->contains("chips_file") || !(*marks)["chips_file"].is_string()) {
    missing->push_back("the landmarks were measured without --chips (limbus disk ... --chips C.csv): no chips drawn");
    return {};
  }
  const std::string located = LocateBesideReport((*marks)["chips_file"], path);
  if (const std::string why = NotThere(located); !why.empty()) {
    missing->push_back("the chips file cannot be read: " + located + " " + why + "; no chips drawn");
    return {};
  }
  const std::vector<LandmarkChip> chips = ReadChipsCsv(located);
  const std::string meta = r.value("metadata", "");
  std::optional<ImageMetadata> nominal;
  if (std::filesystem::path(meta).extension() == ".json")
    nominal = LoadImageMetadata(LocateBesideReport(meta, path));
  else if (input)
    nominal = input->metadata;
  if (!nominal) {
    missing->push_back("the report's navigation cannot be read: the chips are drawn where the nominal one puts them");
  }
  // The two geometries once, not per chip.
  std::optional<ImagingGeometry> seen, fixed;
  if (nominal) {
    seen.emplace(nominal->Geometry());
    fixed.emplace(CorrectNavigation(*nominal, EstimateOf(summary)).metadata.Geometry());
  }
  std::vector<SceneChip> out;
  for (const LandmarkChip& c : chips) {
    if (!c.normal_px.allFinite()) continue;
    SceneChip chip;
    Eigen::Vector2d moved = Eigen::Vector2d::Zero();
    if (seen) {
      const Geodetic g{RadFromDeg(c.lon_lat_deg.x()), RadFromDeg(c.lon_lat_deg.y()), 0.0};
      const PixelLookup a = seen->PixelFromGeodetic(g), b = fixed->PixelFromGeodetic(g);
      if (a.visibility == Visibility::kVisible && b.visibility == Visibility::kVisible) moved = b.pixel - a.pixel;
    }
    const Eigen::Vector2d along(-c.normal_px.y(), c.normal_px.x());
    const double half = 0.5 * (std::isfinite(c.length_px) ? c.length_px : 10.0);
    chip.coast_px = {c.centre_px - half * along + moved, c.centre_px + half * along + moved};
    chip.centre_px = c.centre_px;
    chip.accepted = c.flag == ChipFlag::kAccepted;
    chip.shift_px = chip.accepted && c.shift_px.allFinite() ? c.shift_px : Eigen::Vector2d::Zero();
    out.push_back(std::move(chip));
  }
  return out;
}

}  // namespace

std::vector<NamedPath> DiskReportInputs(const nlohmann::json& r, const std::string& path) {
  const DiskReportSummary summary = ParseDiskReport(r.dump(), path);
  std::vector<NamedPath> inputs = {{"report", path}};
  for (const std::string& file : summary.image_files)
    inputs.push_back({"the report's image", LocateBesideReport(file, path)});
  if (!summary.points_path.empty())
    inputs.push_back({"the report's points file", LocateBesideReport(summary.points_path, path)});
  if (r.contains("landmarks") && r["landmarks"].is_object() && r["landmarks"].value("chips_file", "") != "")
    inputs.push_back({"the report's chips file", LocateBesideReport(r["landmarks"]["chips_file"], path)});
  return inputs;
}

DiskSceneInput SceneInputFromReportJson(const nlohmann::json& r, const std::string& path) {
  const DiskReportSummary summary = ParseDiskReport(r.dump(), path);
  // What cannot be drawn is said, in the view and on stderr; the rest is drawn.
  std::vector<std::string> missing;
  std::vector<EdgePointRecord> points;
  // A points file that is not there (deleted since, or not a file) is said and the rest drawn; one that is
  // there but malformed is an error naming its line and column.
  bool points_read = false;
  if (!summary.points_path.empty()) {
    const std::string located = LocateBesideReport(summary.points_path, path);
    const std::string why = NotThere(located);
    if (why.empty()) {
      points = ReadPointsCsv(located);
      points_read = true;
    } else {
      missing.push_back("the points file cannot be read: " + located + " " + why + "; drawing the ellipses only");
    }
  }
  if (points_read) {
    long long found = static_cast<long long>(points.size()), kept = 0;
    for (const auto& p : points) kept += p.flag == PointFlag::kKept ? 1 : 0;
    if (found != summary.points_found || kept != summary.points_kept)
      missing.push_back("the points file " + summary.points_path + " holds " + std::to_string(found) + " points, " +
                        std::to_string(kept) + " kept; the report says " + std::to_string(summary.points_found) + ", " +
                        std::to_string(summary.points_kept) + ": not this report's points?");
  } else if (summary.points_path.empty()) {
    missing.push_back(
        "no points file: the report was written without --points (limbus disk ... --points P.csv); "
        "drawing the ellipses only");
  }
  std::vector<std::filesystem::path> files;
  for (const std::string& file : summary.image_files) files.push_back(LocateBesideReport(file, path));
  ReadOptions read;
  read.channel = summary.source_channel;
  std::optional<ImageInput> input;
  try {
    input = ReadImageInput(files, read);
  } catch (const InputError& e) {
    missing.push_back(std::string("the image cannot be read: ") + e.what() + "; drawing without it");
  }
  DiskSceneInput in = SceneInput(summary, points, input ? input->image : cv::Mat(), summary.image_path);
  in.chips = ChipsOfReport(r, path, summary, input ? &*input : nullptr, &missing);
  if (!in.chips.empty()) {
    long long accepted = 0;
    for (const SceneChip& c : in.chips) accepted += c.accepted ? 1 : 0;
    in.text_lines.push_back("landmarks: " + std::to_string(accepted) + " accepted of " +
                            std::to_string(in.chips.size()) +
                            " chips (the chips file's; each coast drawn straight through its chip)");
  }
  for (const auto& m : missing) {
    std::cerr << "limbus view: " << m << "\n";
    in.text_lines.push_back("warning: " + m);
  }
  return in;
}

void WriteLayout(const std::string& path, const std::string& json) {
  std::ofstream out(path, std::ios::binary);
  out << json;
  if (!out) throw InputError(path + ": cannot write the layout file");
}

TargetSceneInput TargetSceneInputFromReport(const TargetReport& r) {
  TargetSceneInput in;
  for (const auto& ray : r.rays) {
    in.camera_positions_m.push_back(ray.camera_position_m);
    in.directions.push_back(ray.direction);
  }
  if (r.optimal && r.optimal->whitened_residuals.size() == r.rays.size())
    in.whitened_residuals = r.optimal->whitened_residuals;
  if (r.collinearity) in.estimates_m["collinearity"] = r.collinearity->position_m;
  if (r.sines) in.estimates_m["sines"] = r.sines->position_m;
  if (r.optimal) {
    in.estimates_m["optimal"] = r.optimal->position_m;
    in.covariance_m2 = r.optimal->covariance_m2;
  }
  in.truth_m = r.truth_m;
  in.text_lines.push_back(r.observations);
  for (const auto& [method, p] : in.estimates_m) {
    char buf[160];
    if (in.truth_m)
      std::snprintf(buf, sizeof buf, "%-13s error %7.2f m", method.c_str(), (p - *in.truth_m).norm());
    else
      std::snprintf(buf, sizeof buf, "%-13s", method.c_str());
    in.text_lines.emplace_back(buf);
  }
  if (in.covariance_m2) {
    const Eigen::Vector3d s = in.covariance_m2->diagonal().cwiseSqrt();
    char buf[160];
    std::snprintf(buf, sizeof buf, "optimal sigma x %.1f  y %.1f  z %.1f m", s.x(), s.y(), s.z());
    in.text_lines.emplace_back(buf);
  }
  return in;
}

}  // namespace limbus::app
