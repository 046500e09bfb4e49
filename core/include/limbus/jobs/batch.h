// limbus/jobs/batch.h -- many images, one report each, one summary for the
// run (`limbus batch` is a thin layer on this). Resumable (an image whose
// report is complete is skipped), never half-written (every output is staged
// and renamed), a failing image is recorded and the run goes on; a run can be
// one of N deterministic shares, and the summaries of a run's shares merged.
//
// An output folder holds ID.report.json per image (ID.points.csv, ID.qa.png
// when asked), ID.failed.txt for an image that failed, summary.csv and
// summary.json (format limbus-batch-summary, version 2; docs/guide.md).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/jobs/disk_job.h"

namespace limbus {

// One image: its files (every file of the image is listed: HRIT segments are
// grouped by name) and a name for its outputs.
struct BatchImage {
  std::string id;
  std::vector<std::filesystem::path> files;
  std::filesystem::path meta;  // a PNG/TIFF's sidecar, <stem>.meta.json beside it
  std::string channel;         // a SEVIRI native file's channel to read, else empty
};

// Files, folders (every image file in them) and manifests (a text file, one
// image per line: its files separated by spaces; '#' starts a comment), as
// images sorted by id. An image's id is its files' key however it was given,
// so that one run resumes another's. `channel`: only HRIT segments of that
// channel. InputError for a missing input or two images under one id.
std::vector<BatchImage> CollectBatchImages(const std::vector<std::string>& inputs, const std::string& channel);

// A run's share: the k-th (1-based) of n, every n-th image of the sorted list.
struct ShardRecord {
  int k = 0, n = 0;
  std::size_t images = 0;  // how many images the share holds
};
// "K/N" with 1 <= K <= N; InputError naming --shard otherwise.
ShardRecord ParseShard(const std::string& text);
std::vector<BatchImage> ShareOf(const std::vector<BatchImage>& images, ShardRecord* shard);

// What the run writes per image besides the report, and what measures.
struct BatchOutputs {
  bool points = false;             // ID.points.csv
  bool screenshots = false;        // ID.qa.png, by `screenshot` below
  std::optional<Measure> measure;  // nullopt: DefaultMeasure per image
};

// One image's outcome: ok, implausible, failed or skipped (its report was there).
struct BatchOutcome {
  std::string id, status, reason;
  double seconds = 0.0;
  std::string note_lost;  // why a failed image's note could not be written (no space, no permission)
};

struct BatchJob {
  std::vector<BatchImage> images;
  std::filesystem::path out;
  DiskPipelineOptions pipeline;
  BatchOutputs outputs;
  int threads = 1;                   // images processed at once
  std::optional<ShardRecord> shard;  // recorded in summary.json for a merge
  // Renders an image's QA view for `qa` (ID.qa.png) into `staging`, renamed
  // to `qa` when the image's outputs are complete; InputError when it
  // cannot. Called one image at a time. Required when outputs.screenshots.
  std::function<void(const DiskRun& run, const std::filesystem::path& qa, const std::filesystem::path& staging)>
      screenshot;
  // Called after each image, one at a time, with how many are finished.
  std::function<void(const BatchOutcome& outcome, std::size_t finished, std::size_t total)> progress;
  // Called with each report the summary left out and why (unparsable, no image time).
  std::function<void(const std::string& note)> note;
};

// Runs every image not done yet and writes the summary; the outcomes in the
// order the images finished. InputError for what stops the run before it
// starts (a report of another image under an id).
std::vector<BatchOutcome> RunBatch(const BatchJob& job);

// summary.csv and summary.json in `out` (made if missing) from every report
// and failure note in `dirs`; returns the number of failed images. A report
// left out (unparsable, no image time) is named in summary.json's `notes` and
// in `notes`.
std::size_t WriteBatchSummary(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                              const std::optional<ShardRecord>& shard = std::nullopt,
                              std::vector<std::string>* notes = nullptr);

// Folders of one sharded run (each summary.json with a shard record) must be
// all N shards, each once and complete; InputError naming the folder
// otherwise. Folders without shard records (plain runs) are merged as they
// are. `out`, where the merged summary goes, must not be one of them (its
// shard summary would be replaced).
void CheckBatchShards(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out = {});

}  // namespace limbus
