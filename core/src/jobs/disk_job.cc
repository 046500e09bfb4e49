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
  if (!input->metadata)
    throw InputError(input->files.front() + ": a " + input->format +
                     " file carries no navigation: give --meta META.json (docs/metadata.md)");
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

}  // namespace

DiskRun RunDiskJob(const DiskJob& job) {
  DiskRun run;
  run.options = job.pipeline;
  if (job.estimate_given) run.estimate_why = "--estimate";
  ReadOptions band = job.read;
  if (job.band_only && job.metadata.empty() && job.pipeline.limb_band) {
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

}  // namespace limbus
