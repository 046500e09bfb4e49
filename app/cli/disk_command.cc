// `limbus disk`: the disk pipeline on one image, with a JSON report.
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "limbus/conventions.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/cf_netcdf.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/geotiff.h"
#include "limbus/io/image_input.h"
#include "limbus/io/landmark_files.h"
#include "limbus/io/metadata.h"
#include "limbus/io/navigation_out.h"
#include "limbus/io/output_files.h"
#include "limbus/jobs/disk_job.h"
#include "limbus/version.h"
#include "viewer/viewer.h"

namespace limbus::app {
namespace {

struct DiskOptions {
  std::vector<std::string> images;
  bool estimate_given = false;
  double max_limb_sun_zenith_deg = 75.0;
  std::string meta, report, points, chips, screenshot, layout, size = "1024x1024";
  NavigationOutPaths navigation_out;  // --corrected-meta, --area, --geotiff, --netcdf
  std::optional<Measure> measure;     // --measure; nullopt: DefaultMeasure
  DiskPipelineOptions pipeline;       // filled by CLI11's checked transformers and ranges
  ViewOptions view;                   // --overlay, --no-default-overlays
  ReadOptions read;                   // --channel
};

// Prints the format, the files and what the reader noted (compensation, calibration direction, ...).
void PrintSource(const ImageInput& input) {
  std::cout << "read: " << input.format << ", " << input.files.size() << (input.files.size() == 1 ? " file" : " files")
            << ", " << input.image.cols << " x " << input.image.rows << " px\n";
  for (const std::string& note : input.notes) std::cout << "  note: " << note << "\n";
}

// Exit 3: the pipeline could not geo-reference the image (and what may).
int PrintFailure(const DiskRun& run, const std::string& first_image) {
  std::cerr << "limbus disk: cannot geo-reference " << run.input.files.front() << ": " << run.failure << "\n";
  if (run.measure != Measure::kLimb)
    std::cerr << "limbus disk: the landmarks alone: limbus landmarks " << first_image << " ... --report R.json\n";
  return 3;
}

// Every output of the command, checked against its inputs and each other.
OutputFiles DiskOutputs(const DiskOptions& o) {
  std::vector<NamedPath> inputs = {{"--meta", o.meta}};
  for (const std::string& image : o.images) inputs.push_back({"image", image});
  std::vector<NamedPath> outputs = {{"--report", o.report},
                                    {"--points", o.points},
                                    {"--chips", o.chips},
                                    {"--screenshot", o.screenshot},
                                    {"--layout", o.layout}};
  for (const NamedPath& p : o.navigation_out.Declared()) outputs.push_back(p);
  return OutputFiles(outputs, inputs);
}

int RunDisk(DiskOptions o) {
  o.pipeline.max_limb_solar_zenith_rad = RadFromDeg(o.max_limb_sun_zenith_deg);
  o.pipeline.Check();
  OutputFiles outputs = DiskOutputs(o);
  if (!o.chips.empty() && o.measure == Measure::kLimb)
    throw UsageError("--chips: --measure limb measures no landmarks: give --measure both or landmarks");
  DiskJob job;
  job.files = {o.images.begin(), o.images.end()};
  job.metadata = o.meta;
  job.read = o.read;
  job.pipeline = o.pipeline;
  job.estimate_given = o.estimate_given;
  job.measure = o.measure;
  // Without a sidecar, a QA view (which shows the whole image) or the
  // landmarks, the limb band may be all that is read.
  job.band_only =
      o.meta.empty() && o.screenshot.empty() && !o.navigation_out.grid.NeedsImage() && o.measure == Measure::kLimb;
  DiskRun run = RunDiskJob(job);
  std::vector<NamedPath> read;  // with what the reader found beside the images (a SEVIRI prologue)
  for (const std::string& f : run.input.files) read.push_back({"file read", f});
  outputs.CheckAgainst(read);
  const DiskPipelineOptions& po = run.options;
  const ImageInput& input = run.input;
  const ImageMetadata& meta = run.meta;
  DiskReport& report = run.report;
  const cv::Mat& image = input.image;
  PrintSource(input);
  if (!run.failure.empty()) return PrintFailure(run, o.images.front());
  const std::string& image_path = input.files.front();
  const LandmarkReport* marks = run.landmarks ? &*run.landmarks : nullptr;
  if (!o.chips.empty() && !marks)
    throw UsageError("--chips: the landmarks were not measured (" + ToString(run.measure) + ", " + run.measure_why +
                     "): give --measure both or landmarks");
  outputs.WriteText(o.report, DiskReportToJson(report, meta, po, image_path, o.points, &input, marks, o.chips),
                    "report");
  if (!o.points.empty()) outputs.WriteText(o.points, PointsCsv(report), "points file");
  if (!o.chips.empty()) outputs.WriteText(o.chips, ChipsCsv(marks->chips), "chips file");

  std::cout << std::fixed << std::setprecision(2) << "points: " << report.points.size() << " found, "
            << report.counts[PointFlag::kKept] << " kept; fit " << ToString(report.fit.method) << ", rms "
            << report.fit.rms_residual << " m; edge " << ToString(report.edge.edge) << "; size measures "
            << ToString(report.estimate.size) << (o.estimate_given ? "" : " (" + run.estimate_why + ")") << "\n";
  if (!report.segmentation.region_note.empty())
    std::cout << "  note: segmented the full frame; " << report.segmentation.region_note << "\n";
  if (marks) {
    for (const std::string& line : LandmarkTextLines(*marks)) std::cout << "  " << line << "\n";
    std::cout << "  " << DeterminedByLine(*marks) << "\n";
  }
  const DiskReportSummary summary = SummariseDiskReport(report, po, image_path, o.points, &input, &meta);
  std::cout << "  " << VerdictLine(summary) << "\n";
  for (const std::string& line : EstimateTextLines(summary)) {
    const bool alarm = line.rfind("IMPLAUSIBLE", 0) == 0 || line.rfind("warning", 0) == 0;
    (alarm ? std::cerr : std::cout) << (alarm ? "limbus disk: " : "  ") << line << "\n";
  }
  WriteNavigationOut(o.navigation_out, run.report.estimate, run.meta, run.input, "limbus disk", o.report, &outputs);
  double total = 0;
  for (const auto& [stage, ms] : report.stage_ms) total += ms;
  std::cout << std::setprecision(1) << "time " << total << " ms; wrote " << o.report
            << (o.points.empty() ? "" : ", " + o.points) << "\n";
  if (!o.screenshot.empty()) {
    ViewOptions v = o.view;
    v.screenshot = o.screenshot;
    v.write_to = outputs.Staging(o.screenshot);
    if (!o.layout.empty()) v.layout_to = outputs.Staging(o.layout);
    ParseSize(o.size, &v);
    const int status = ShowDiskScene(SceneInputFromReport(report, po, image, image_path, &input, marks, &meta), v);
    if (status != 0) return status;
  }
  outputs.Commit();
  if (!report.quality.ok) {
    std::cerr << "limbus disk: the result is implausible (see the report's quality block): exit 3\n";
    return 3;
  }
  return 0;
}

}  // namespace

void AddGridOutOptions(CLI::App* sub, GridOutPaths* paths, const std::string& what) {
  sub->add_option("--area", paths->area,
                  "Output pyresample area definition (satpy's areas.yaml format) of the CGMS fixed grid closest to " +
                      what + "; the fit's residual is printed and written in its description");
  sub->add_option("--geotiff", paths->geotiff,
                  "Output GeoTIFF (through GDAL) of the image with PROJ's geos CRS and the GeoTransform closest to " +
                      what +
                      " (ground control points where no GeoTransform is within 0.001 px); the fit's residual "
                      "is printed and in the file's metadata");
  sub->add_option("--netcdf", paths->netcdf,
                  "Output CF-1.8 netCDF of the image with the geostationary grid mapping and x/y (rad) of the fixed "
                  "grid closest to " +
                      what + " (lat/lon too where no grid is within 0.001 px), the corrections as variables");
}

void AddNavigationOutOptions(CLI::App* sub, NavigationOutPaths* paths) {
  sub->add_option("--corrected-meta", paths->corrected_meta,
                  "Output sidecar JSON (docs/metadata.md) of the image's navigation with every estimated correction "
                  "applied: give it to limbus geo or limbus disk as --meta");
  AddGridOutOptions(sub, &paths->grid, "the corrected navigation");
}

void WriteGridOutputs(const GridOutPaths& paths, const ImageMetadata& nav, const GridOutContent& content,
                      std::ostream& log, OutputFiles* outputs) {
  char line[240];
  const char* what = content.what.c_str();
  if (!paths.geotiff.empty()) {
    const GeoTiffWritten tif = WriteGeoTiff(*content.image, nav, outputs->Staging(paths.geotiff), content.notes);
    const GeoTransformFit& fit = tif.geo_transform;
    if (tif.gcps)
      std::snprintf(line, sizeof line,
                    "%zu ground control points (no GeoTransform is within 0.001 px of %s: %.5f px at most); "
                    "polynomial order %d reproduces it within %.5f px (gdalwarp -order %d)",
                    tif.gcps->points.size(), what, fit.max_residual_px, tif.gcps->polynomial_order,
                    tif.gcps->max_residual_px, tif.gcps->polynomial_order);
    else
      std::snprintf(line, sizeof line, "the GeoTransform closest to %s: %.5f px RMS, %.5f px at most", what,
                    fit.rms_residual_px, fit.max_residual_px);
    log << "  geotiff: " << line << "\n";
  }
  if (!paths.netcdf.empty()) {
    // CF's history: what wrote the file, from what.
    const CfContent cf{content.title, "written by limbus " + Version() + ": " + content.title, content.title,
                       content.scalars, content.notes};
    const CfNetcdfWritten nc = WriteCfNetcdf(*content.image, nav, outputs->Staging(paths.netcdf), cf);
    std::snprintf(line, sizeof line, "CF-1.8, the fixed grid closest to %s (%.5f px at most)%s", what,
                  nc.grid.max_residual_px, nc.lat_lon ? " and each pixel's lat/lon" : "");
    log << "  netcdf: " << line << "\n";
  }
  if (paths.area.empty()) return;
  const FixedGrid grid = FitFixedGrid(nav);
  std::snprintf(line, sizeof line, "the fixed grid closest to %s: %.5f px RMS, %.5f px at most", what,
                grid.rms_residual_px, grid.max_residual_px);
  log << "  area: " << line << "\n";
  outputs->WriteText(paths.area, PyresampleAreaYaml(grid, nav, content.area_id, std::string("limbus: ") + line),
                     "area file");
}

void WriteNavigationOut(const NavigationOutPaths& paths, const CorrectionEstimate& estimate,
                        const ImageMetadata& nominal, const ImageInput& input, const std::string& command,
                        const std::string& report, OutputFiles* outputs) {
  const InrShift inr = InrShiftOf(estimate, nominal);
  char line[320];
  std::snprintf(line, sizeof line,
                "INR, the Earth's shift (true minus nominal): east %+.3f px (%+.2f km, %+.2f urad) +- %.3f px, "
                "%s; north %+.3f px (%+.2f km, %+.2f urad) +- %.3f px, %s",
                inr.east_px, inr.east_km, inr.east_urad, inr.east_sigma_px, inr.east_status.c_str(), inr.north_px,
                inr.north_km, inr.north_urad, inr.north_sigma_px, inr.north_status.c_str());
  std::cout << "  " << line << "\n";
  if (!paths.Any()) return;
  const CorrectedNavigation nav = CorrectNavigation(nominal, estimate);
  std::string comment =
      "the navigation of " + input.files.front() + " corrected by " + command + " (" + report + "); applied:";
  for (const std::string& a : nav.applied) comment += " " + a + ";";
  if (nav.applied.empty()) comment += " nothing (no correction estimated);";
  for (const std::string& n : nav.not_applied) comment += " not applied: " + n + ";";
  std::cout << "  corrected navigation, applied:" << (nav.applied.empty() ? " nothing" : "") << "\n";
  for (const std::string& a : nav.applied) std::cout << "    " << a << "\n";
  for (const std::string& n : nav.not_applied) std::cout << "    not applied: " << n << "\n";
  if (!paths.corrected_meta.empty())
    outputs->WriteText(paths.corrected_meta, ImageMetadataToJson(nav.metadata, comment), "corrected sidecar");
  GridOutContent content;
  content.image = &input.image;
  content.notes = {comment};  // and what the reader did to the pixels (JMA's counts turned round)
  content.notes.insert(content.notes.end(), input.notes.begin(), input.notes.end());
  content.scalars = CorrectionScalars(estimate, inr, nav);
  content.what = "the corrected navigation";
  content.area_id = "limbus_corrected";
  content.title = input.platform + " " + input.channel + " (" + input.format + "), navigation corrected by " + command;
  WriteGridOutputs(paths.grid, nav.metadata, content, std::cout, outputs);
}

Command RegisterDisk(CLI::App& app) {
  auto o = std::make_shared<DiskOptions>();
  CLI::App* sub = app.add_subcommand("disk", "Geo-reference a full-disk image from its limb");
  sub->add_option("images", o->images,
                  "The image: an 8- or 16-bit PNG or TIFF (with --meta), the HRIT/LRIT segments of one image (JMA or "
                  "EUMETSAT, plain or bzip2, any order, with the SEVIRI prologue), or a GOES-R ABI netCDF")
      ->required();
  AddChannelOption(sub, &o->read);
  sub->add_option("--meta", o->meta,
                  "Image metadata JSON (docs/metadata.md): required for PNG/TIFF; for the other formats it replaces "
                  "the navigation read from the file");
  sub->add_option("--report", o->report, "Output report JSON")->required();
  sub->add_option("--points", o->points, "Output CSV of every edge point with its flag and residual");
  sub->add_option("--measure", o->measure,
                  "What measures the corrections: limb, landmarks (GSHHG coasts) or both, fused. Default: both for "
                  "HRIT, native and netCDF products (their limb is usually masked), limb for a PNG/TIFF with --meta")
      ->transform(CLI::CheckedTransformer(MeasureNames(), CLI::ignore_case));
  sub->add_option("--chips", o->chips, "Output CSV of every landmark chip with its shift, sigma and flag");
  AddNavigationOutOptions(sub, &o->navigation_out);
  sub->add_option("--fit", o->pipeline.fit_method, "Ellipse fit (default geometric)")
      ->transform(CLI::CheckedTransformer(FitMethodNames(), CLI::ignore_case));
  sub->add_option("--edge-mode", o->pipeline.edge_mode, "Edge points (default area)")
      ->transform(CLI::CheckedTransformer(EdgeModeNames(), CLI::ignore_case));
  sub->add_flag(
      "--full-frame", [o](std::int64_t) { o->pipeline.limb_band = false; },
      "Segment the whole frame as the paper does (default: the limb band (16) admits; the report says "
      "which was used)");
  sub->add_option("--local-level", o->pipeline.local_level,
                  "Edge level per point from the pixels either side (default: visible bands only)")
      ->transform(CLI::CheckedTransformer(LocalLevelNames(), CLI::ignore_case));
  sub->add_option("--limb-height-m", o->pipeline.limb_height_m,
                  "Apparent limb height of the atmosphere, m: compensated when the size measures the "
                  "altitude; the limb height's prior mean when it measures the limb height")
      ->check(FiniteRange(disk_option_ranges::kLimbHeight));
  sub->add_option("--max-limb-sun-zenith-deg", o->max_limb_sun_zenith_deg,
                  "Visible bands: edge points where the Sun is further than this from the zenith at the limb are "
                  "twilight and not used (default 75)")
      ->check(FiniteRange(disk_option_ranges::kMaxLimbSolarZenith, DegFromRad(1.0), " deg"));
  sub->add_option("--estimate", o->pipeline.estimate,
                  "What the disk's size measures: altitude (the distance is uncertain) or limb-height (the "
                  "distance is known). Default: limb-height for HRIT and netCDF products (fixed projection), "
                  "altitude for a PNG/TIFF with a sidecar")
      ->transform(CLI::CheckedTransformer(EstimateNames(), CLI::ignore_case))
      ->each([o](const std::string&) { o->estimate_given = true; });
  CLI::Option* shot = sub->add_option("--screenshot", o->screenshot, "Also render the QA view offscreen to this PNG");
  AddLayoutOption(sub, &o->layout);
  sub->add_option("--size", o->size, "Screenshot size WxH (default 1024x1024)");
  AddOverlayOptions(sub, &o->view);
  // What shapes the QA view means nothing without one: say so rather than ignore it.
  for (const char* name : {"--layout", "--size", "--overlay", "--no-default-overlays"})
    sub->get_option(name)->needs(shot);
  sub->add_option("--degree", o->pipeline.polynomial_degree, "Degree of the geo-referencing polynomial (default 1)")
      ->check(FiniteRange(disk_option_ranges::kPolynomialDegree));
  return {sub, [o] { return RunDisk(*o); }};
}

}  // namespace limbus::app
