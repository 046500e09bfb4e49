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
  ReadOptions read;
  DiskPipelineOptions priors;  // the pointing and yaw priors, as limbus disk has them
};

int RunLandmarks(const LandmarksOptions& o) {
  std::vector<NamedPath> inputs = {{"--meta", o.meta}};
  for (const std::string& image : o.images) inputs.push_back({"image", image});
  OutputFiles outputs({{"--report", o.report}, {"--chips", o.chips}}, inputs);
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
  return {sub, [o] { return RunLandmarks(*o); }};
}

}  // namespace limbus::app
