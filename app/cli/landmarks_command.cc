// `limbus landmarks`: the attitude from the image's coasts alone (issue 41),
// for an image without a limb (a SEVIRI HRV window, a segment inside the
// disk) or to look at the chips by themselves.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "limbus/io/landmark_files.h"
#include "limbus/io/output_files.h"
#include "limbus/jobs/disk_job.h"

namespace limbus::app {
namespace {

struct LandmarksOptions {
  std::vector<std::string> images;
  std::string meta, report, chips;
  NavigationOutPaths navigation_out;  // --corrected-meta, --area, --geotiff, --netcdf
  ReadOptions read;
  DiskPipelineOptions priors;  // the pointing and yaw priors, as limbus disk has them
};

// The coasts' pitch, roll and yaw as a correction estimate; the distance,
// scale and limb height are not theirs to measure (fixed: never applied).
CorrectionEstimate CoastsEstimate(const LandmarkSolution& s) {
  CorrectionEstimate e;
  for (size_t k = 0; k < 3; ++k)
    e.value[k] = s.value_arcsec[k], e.sigma[k] = s.sigma_arcsec[k], e.status[k] = s.status[k];
  for (size_t k = 3; k < 6; ++k) e.status[k] = ParameterStatus::kFixed;
  e.value[4] = 1.0;  // epsilon's nominal
  return e;
}

int RunLandmarks(const LandmarksOptions& o) {
  std::vector<NamedPath> inputs = {{"--meta", o.meta}};
  for (const std::string& image : o.images) inputs.push_back({"image", image});
  std::vector<NamedPath> declared = {{"--report", o.report}, {"--chips", o.chips}};
  for (const NamedPath& p : o.navigation_out.Declared()) declared.push_back(p);
  OutputFiles outputs(declared, inputs);
  ImageInput input = ReadImageInput({o.images.begin(), o.images.end()}, o.read);
  std::vector<NamedPath> read;
  for (const std::string& f : input.files) read.push_back({"file read", f});
  outputs.CheckAgainst(read);
  const ImageMetadata meta = MetadataFor(o.meta, &input);
  std::cout << "read: " << input.format << ", " << input.files.size() << (input.files.size() == 1 ? " file" : " files")
            << ", " << input.image.cols << " x " << input.image.rows << " px\n";
  for (const std::string& note : input.notes) std::cout << "  note: " << note << "\n";
  LandmarkReport report = MeasureLandmarks(input.image, meta, LandmarkOptions{}, LandmarkPriorsFrom(o.priors));
  report.measure = Measure::kLandmarks;
  outputs.WriteText(o.report, LandmarkReportToJson(report, meta, input.files.front(), o.chips, &input), "report");
  if (!o.chips.empty()) outputs.WriteText(o.chips, ChipsCsv(report.chips), "chips file");
  for (const std::string& line : LandmarkTextLines(report)) std::cout << "  " << line << "\n";
  WriteNavigationOut(o.navigation_out, CoastsEstimate(report.solution), meta, input, "limbus landmarks", o.report,
                     &outputs);
  std::cout << "time " << static_cast<long long>(report.time_ms) << " ms; wrote " << o.report
            << (o.chips.empty() ? "" : ", " + o.chips) << "\n";
  outputs.Commit();
  if (!report.solution.measured) {
    std::cerr << "limbus landmarks: not measured: " << report.solution.why << ": exit 3\n";
    return 3;
  }
  return 0;
}

}  // namespace

Command RegisterLandmarks(CLI::App& app) {
  auto o = std::make_shared<LandmarksOptions>();
  CLI::App* sub = app.add_subcommand(
      "landmarks", "Measure pitch, roll and yaw from the image's coasts (GSHHG shorelines), without the limb");
  sub->add_option("images", o->images, "The image's files, as limbus disk takes them")->required();
  AddChannelOption(sub, &o->read);
  sub->add_option("--meta", o->meta, "Image metadata JSON (docs/metadata.md): required for PNG/TIFF");
  sub->add_option("--report", o->report, "Output report JSON (limbus-landmarks-report, docs/report.md)")->required();
  sub->add_option("--chips", o->chips, "Output CSV of every chip with its shift, sigma and flag");
  AddNavigationOutOptions(sub, &o->navigation_out);
  return {sub, [o] { return RunLandmarks(*o); }};
}

}  // namespace limbus::app
