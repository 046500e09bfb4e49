#include "limbus/jobs/disk_job.h"

#include <cmath>
#include <optional>

#include "limbus/io/metadata.h"

namespace limbus {

ImageMetadata MetadataFor(const std::filesystem::path& sidecar, ImageInput* input) {
  if (!sidecar.empty()) {
    ImageMetadata meta = LoadImageMetadata(sidecar);
    input->navigation = {{"all", "", "--meta " + sidecar.string()}};
    if (input->metadata)
      input->notes.push_back("the navigation read from the file is replaced by --meta " + sidecar.string());
    return meta;
  }
  if (!input->metadata) {
    std::string why;
    for (const std::string& note : input->notes) why += "; " + note;
    throw InputError(input->files.front() + ": a " + input->format +
                     " file carries no navigation: give --meta META.json (docs/metadata.md)" + why);
  }
  return *input->metadata;
}

SizeParameter DefaultEstimate(const ImageInput& input, bool sidecar_given, std::string* why) {
  // The distance of a rectified product's fixed projection is known: the size measures the atmosphere.
  const bool known = !sidecar_given && input.container != ImageFormat::kPngOrTiff;
  *why = known ? "default: the " + input.format + " navigation fixes the distance"
               : "default: the distance comes from the sidecar with its uncertainty";
  return known ? SizeParameter::kLimbHeight : SizeParameter::kAltitude;
}

namespace {

// One read and one run: the estimate chosen, and what was chosen noted.
void ReadAndRun(const DiskJob& job, const ReadOptions& read, DiskRun* run) {
  DiskPipelineOptions& po = run->options;
  run->input = ReadImageInput(job.files, read);
  run->meta = MetadataFor(job.metadata, &run->input);
  if (!job.estimate_given) po.estimate = DefaultEstimate(run->input, !job.metadata.empty(), &run->estimate_why);
  run->input.notes.push_back("the disk's size measures the " + ToString(po.estimate) + " (" + run->estimate_why + ")");
  if (po.estimate == SizeParameter::kLimbHeight && po.limb_height_m > 0.0 && std::isnan(po.limb_height_prior_mean_m))
    run->input.notes.push_back("--limb-height-m " + std::to_string(static_cast<long long>(po.limb_height_m)) +
                               " m is the limb height's prior mean (the size measures the limb height)");
  run->failure.clear();
  try {
    run->report = RunDiskPipeline(run->input.image, run->meta, po);
  } catch (const DiskPipelineError& e) {
    run->failure = e.what();
  }
}

// The measure chosen and noted.
void ChooseMeasure(const DiskJob& job, DiskRun* run) {
  if (job.measure) {
    run->measure = *job.measure;
    run->measure_why = "--measure";
  } else {
    run->measure =
        DefaultMeasure(job.metadata.empty() && run->input.container != ImageFormat::kPngOrTiff, &run->measure_why);
  }
  run->input.notes.push_back(
      "the corrections are measured by the " +
      std::string(run->measure == Measure::kBoth ? "limb and the landmarks" : ToString(run->measure)) + " (" +
      run->measure_why + ")");
}

// The limb pipeline on the job (read the band first where it may, then the
// whole image when the band did not hold the limb).
DiskRun RunLimbJob(const DiskJob& job) {
  DiskRun run;
  run.options = job.pipeline;
  if (job.estimate_given) run.estimate_why = "--estimate";
  ReadOptions band = job.read;
  if (job.band_only && job.metadata.empty() && job.pipeline.limb_band && job.measure == Measure::kLimb) {
    const DiskPipelineOptions po = job.pipeline;  // the band does not depend on the estimate
    band.wanted = [po](const ImageMetadata& m) -> std::optional<std::vector<LineSpans>> {
      try {
        return PipelineWantedPixels(m, po);
      } catch (const std::exception&) {  // metadata the pipeline refuses: read it all, and let the pipeline say why
        return std::nullopt;
      }
    };
  }
  ReadAndRun(job, band, &run);
  if (!run.input.wanted_only || (run.failure.empty() && run.report.segmentation.region == "limb band")) return run;
  const std::string why = run.failure.empty() ? "the limb was not in the band" : run.failure;
  ReadAndRun(job, job.read, &run);
  run.input.notes.push_back("read the whole image: the limb band read first did not do (" + why + ")");
  return run;
}

// The landmarks measured and fused into the run's report.
void AddLandmarks(const DiskJob& job, DiskRun* run) {
  const LandmarkPriors priors = LandmarkPriorsFrom(run->options);
  LandmarkReport marks = MeasureLandmarks(run->input.image, run->meta, job.landmarks, priors);
  marks.measure = run->measure;
  FuseWithLimb(run->report.estimate, priors, &marks);
  run->report.estimate = marks.fused.estimate;
  run->report.corrections.pitch_arcsec = marks.fused.estimate.value[0];
  run->report.corrections.roll_arcsec = marks.fused.estimate.value[1];
  run->report.corrections.yaw_arcsec = marks.fused.estimate.value[2];
  run->report.stage_ms.emplace_back("landmarks", marks.time_ms);
  if (!marks.fused.consistent)
    run->report.quality.warnings.push_back(
        "the limb and the landmarks disagree: chi-square " + std::to_string(marks.fused.consistency_chi2).substr(0, 5) +
        " for " + std::to_string(marks.fused.consistency_dof) + " degrees of freedom (p < 0.01)");
  if (!marks.solution.warning.empty()) run->report.quality.warnings.push_back("landmarks: " + marks.solution.warning);
  if (marks.solution.measured)  // the masked edge's warning says what the limb alone gives
    for (std::string& w : run->report.quality.warnings) {
      const std::string said = "the corrections are their priors";
      const size_t at = w.find(said);
      if (at != std::string::npos)
        w.replace(at, said.size(), "the limb gives no correction (the landmarks measure pitch, roll and yaw)");
    }
  run->landmarks = std::move(marks);
}

}  // namespace

DiskRun RunDiskJob(const DiskJob& job) {
  DiskRun run = RunLimbJob(job);
  ChooseMeasure(job, &run);
  if (run.measure == Measure::kLimb || !run.failure.empty()) return run;
  AddLandmarks(job, &run);
  return run;
}

}  // namespace limbus
