// The limbus subcommands. Each Register* adds its subcommand to the CLI11 app
// and returns it with the action to run when it is chosen; actions return
// the exit status and throw limbus::UsageError (or MetadataError) for bad input.
#pragma once

#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "limbus/common/option_range.h"
#include "limbus/disk/correction_estimate.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/cf_netcdf.h"
#include "limbus/io/image_input.h"
#include "limbus/io/metadata.h"
#include "limbus/io/output_files.h"
#include "limbus/io/target_observations.h"

namespace limbus::app {

// Bad command-line input: the message is printed and the exit status is 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A registered subcommand and what runs when it is chosen.
struct Command {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;
};

Command RegisterGeo(CLI::App& app);
Command RegisterSimulateDisk(CLI::App& app);
Command RegisterSimulateDay(CLI::App& app);
Command RegisterDisk(CLI::App& app);
Command RegisterView(CLI::App& app);
Command RegisterTargets(CLI::App& app);
Command RegisterPlugins(CLI::App& app);
Command RegisterMeta(CLI::App& app);
Command RegisterBatch(CLI::App& app);
Command RegisterLandmarks(CLI::App& app);
std::string VersionReport();

// Runs the target estimators (`method`: collinearity, sines, optimal or all)
// on an observation file, prints each estimate to `os` and returns the
// report `targets solve --report` writes (format "limbus-target-report").
TargetReport SolveTargetObservations(const std::string& obs_path, const std::string& method, std::ostream& os);

// --channel NAME on a subcommand that reads image files: the SEVIRI native
// channel to read (ReadOptions::channel).
void AddChannelOption(CLI::App* sub, ReadOptions* options);

// A navigation out as a grid (io/navigation_out.h, io/geotiff.h,
// io/cf_netcdf.h): --area, --geotiff, --netcdf.
struct GridOutPaths {
  std::string area, geotiff, netcdf;
  bool Any() const { return !area.empty() || !geotiff.empty() || !netcdf.empty(); }
  bool NeedsImage() const { return !geotiff.empty() || !netcdf.empty(); }
  std::vector<NamedPath> Declared() const { return {{"--area", area}, {"--geotiff", geotiff}, {"--netcdf", netcdf}}; }
};
// The corrected navigation out, on limbus disk and limbus landmarks:
// --corrected-meta and the grid's.
struct NavigationOutPaths {
  std::string corrected_meta;
  GridOutPaths grid;
  bool Any() const { return !corrected_meta.empty() || grid.Any(); }
  std::vector<NamedPath> Declared() const {
    std::vector<NamedPath> d = grid.Declared();
    d.push_back({"--corrected-meta", corrected_meta});
    return d;
  }
};
void AddNavigationOutOptions(CLI::App* sub, NavigationOutPaths* paths);
// The grid's options alone (limbus meta: a file's own navigation); `what`
// names the navigation in their help ("the corrected navigation").
void AddGridOutOptions(CLI::App* sub, GridOutPaths* paths, const std::string& what);
// What goes into the grid outputs beside the navigation: the image (null:
// none asked for that needs it), the notes (GeoTIFF metadata, netCDF global
// attributes), the corrections as netCDF variables; `what` and `area_id`
// name the navigation and the area.
struct GridOutContent {
  const cv::Mat* image = nullptr;
  std::vector<std::string> notes;
  std::vector<CfScalar> scalars;
  std::string what, area_id, title;
};
// Writes the pyresample area, the GeoTIFF and the CF netCDF of `navigation`
// that `paths` asks for (declared outputs of `outputs`), each fit's
// residual printed to `log` and kept in the file.
void WriteGridOutputs(const GridOutPaths& paths, const ImageMetadata& navigation, const GridOutContent& content,
                      std::ostream& log, OutputFiles* outputs);
// Prints the INR line and writes what `paths` asks for (declared outputs of
// `outputs`) from `estimate` applied to `nominal`; `report` and `command`
// name the run in the sidecar's comment and the GeoTIFF's notes.
void WriteNavigationOut(const NavigationOutPaths& paths, const CorrectionEstimate& estimate,
                        const ImageMetadata& nominal, const ImageInput& input, const std::string& command,
                        const std::string& report, OutputFiles* outputs);

// A number from lo to hi. CLI::Range lets NaN through (every comparison with
// it is false) and infinities too when a bound is one; this one does not:
// "--flag: expected a number in [lo, hi], got nan".
CLI::Validator FiniteRange(double lo, double hi);
// The same for a library option's range (limbus/common/option_range.h), its
// values times `scale` in `unit` (nullptr: the range's own): the CLI and the
// library check one range.
CLI::Validator FiniteRange(const OptionRange& range, double scale = 1.0, const char* unit = nullptr);

// 0, 1, 2, ... up to 19 digits, without sign or point: "expected a whole
// number >= 0, got -1" (CLI::NonNegativeNumber printed its range in 309 digits).
CLI::Validator WholeNumber();

// "A,B" -> two finite numbers; `what` names the option in the message.
std::pair<double, double> ParseNumberPair(const std::string& text, const std::string& what);

}  // namespace limbus::app
