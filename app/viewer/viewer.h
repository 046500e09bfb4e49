// Showing a disk result: offscreen to PNG (deterministic: fixed size and
// camera, no multisampling) or in an interactive window. No VTK here: the
// views that draw are in the render module (viewer/render_module.h), the
// scenes' VTK parts in viewer/render.h.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/io/metadata.h"
#include "limbus/io/output_files.h"
#include "limbus/landmarks/landmark_solution.h"
#include "viewer/scene_input.h"

namespace limbus::app {

struct ViewOptions {
  std::string screenshot;  // empty: interactive window
  std::string write_to;    // where the screenshot's bytes go (a staging file), when not `screenshot` itself
  std::string layout_to;   // --layout: where each viewport's rectangle is written (a staging file); empty: not
  int width_px = 1024, height_px = 1024;
  bool default_overlays = true;       // the built-in plugin's overlays and analyses
  std::vector<std::string> overlays;  // more, by name, from any loaded plugin
};

// Adds --overlay and --no-default-overlays to a command.
void AddOverlayOptions(CLI::App* command, ViewOptions* options);
// Adds --layout LAYOUT.json (each viewport's name and pixel rectangle) to a command.
void AddLayoutOption(CLI::App* command, std::string* path);

// "WxH" -> width, height; InputError otherwise.
void ParseSize(const std::string& text, ViewOptions* options);

// The scene of a result in memory (`limbus disk --screenshot`), with the same
// text a report's view shows; `source` is what was read (its format and
// files), `navigation` the nominal navigation (for the INR shift).
DiskSceneInput SceneInputFromReport(const DiskReport& report, const DiskPipelineOptions& options, const cv::Mat& image,
                                    const std::string& title, const ImageInput* source = nullptr,
                                    const LandmarkReport* landmarks = nullptr,
                                    const ImageMetadata* navigation = nullptr);
// A JSON file; InputError naming the file (and `what` it should be) otherwise.
nlohmann::json ReadJsonFile(const std::string& path, const std::string& what);
// A report written by `limbus disk` (read from `report_path`), and the image
// and points it names.
DiskSceneInput SceneInputFromReportJson(const nlohmann::json& report, const std::string& report_path);
// The files a disk report's view reads: the report, its image and its points file (where it names one).
std::vector<NamedPath> DiskReportInputs(const nlohmann::json& report, const std::string& report_path);

// The layout JSON (--layout) to its staging file; InputError when it cannot be written.
void WriteLayout(const std::string& path, const std::string& json);

// Renders (starting Xvfb when there is no display); returns the exit status.
// In the program these load the render module on first use (render_loader.cc);
// the viewer library (and its tests) has them itself.
int ShowDiskScene(const DiskSceneInput& input, const ViewOptions& options);
int ShowTargetScene(const TargetSceneInput& input, const ViewOptions& options);

// "limbus-disk-report", "limbus-target-report" or "limbus-target-observations"
// (the document's format field); InputError naming `path` otherwise.
std::string ReportFormat(const nlohmann::json& document, const std::string& path);

}  // namespace limbus::app
