// limbus/jobs/disk_job.h -- one disk job as a user runs it: read the image's
// files (with a sidecar or with the file's own navigation), choose what the
// disk's size measures, run the disk pipeline (disk/disk_pipeline.h), and,
// when the limb band read first did not hold the limb, read the whole image
// and run it again. `limbus disk` and `limbus batch` run their images
// through it; a library user can run one the same way.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/jobs/landmark_job.h"

namespace limbus {

struct DiskJob {
  std::vector<std::filesystem::path> files;  // one image: a PNG/TIFF, a netCDF, a native file or HRIT segments
  std::filesystem::path metadata;            // a sidecar (docs/metadata.md); empty: the file's own navigation
  ReadOptions read;                          // the channel; `wanted` is set by the job when band_only
  DiskPipelineOptions pipeline;
  bool estimate_given = false;  // pipeline.estimate as given; false: DefaultEstimate chooses
  // What measures the corrections; nullopt: DefaultMeasure chooses. With the
  // landmarks the whole image is read (band_only is ignored).
  std::optional<Measure> measure;
  LandmarkOptions landmarks;
  // Let a reader that can read only the limb band's pixels (the GOES-R
  // netCDF and SEVIRI native readers): for a caller that neither gives a
  // sidecar nor shows the whole image.
  bool band_only = false;
};

// An image read for the disk pipeline, its metadata, the options it ran with
// and the pipeline's report (or, in `failure`, why the pipeline could not
// geo-reference it). The reader's notes include what the size measured and
// why, and a whole image read after the band.
struct DiskRun {
  ImageInput input;
  ImageMetadata meta;
  DiskPipelineOptions options;  // the job's, with the estimate chosen
  std::string estimate_why;     // why that estimate ("--estimate" when given)
  DiskReport report;            // with the landmarks: its estimate and corrections are the fused ones
  std::string failure;          // DiskPipelineError's message; empty when the report is there
  Measure measure = Measure::kLimb;
  std::string measure_why;                  // why that measure ("--measure" when given)
  std::optional<LandmarkReport> landmarks;  // when the measure includes them and the limb pipeline ran
};

// Reads and runs the job. InputError (bad files, metadata or options) is
// thrown; DiskPipelineError is caught into DiskRun::failure.
DiskRun RunDiskJob(const DiskJob& job);

// The metadata of an image: from `sidecar` when given (recorded in the
// input's navigation sources), else what the reader derived from the file;
// InputError naming the file when neither exists (a PNG without a sidecar).
ImageMetadata MetadataFor(const std::filesystem::path& sidecar, ImageInput* input);

// What the disk's size measures when the caller does not say: the limb height
// for a product whose fixed projection gives the distance (HRIT, netCDF,
// native, without a sidecar), else the altitude; `why` says which and why.
SizeParameter DefaultEstimate(const ImageInput& input, bool sidecar_given, std::string* why);

}  // namespace limbus
