// `limbus batch`: the options, the QA view's renderer, the progress lines and
// the exit status; the batch itself is the core's (limbus/jobs/batch.h).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <malloc.h>
#include <unistd.h>

#include "cli/commands.h"
#include "limbus/common/errors.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/jobs/batch.h"
#include "limbus/jobs/disk_job.h"
#include "viewer/headless.h"
#include "viewer/viewer.h"

namespace limbus::app {
namespace {

namespace fs = std::filesystem;

struct BatchOptions {
  std::vector<std::string> inputs, merge;
  std::string out, shard, channel;
  int threads = 0;
  DiskPipelineOptions pipeline;
  BatchOutputs outputs;
  std::string size = "1024x1024";  // the screenshots'
};

// The QA view of an image's run for `qa`, written to `staging` (jobs/batch.h calls it one image at a time).
void RenderQa(const DiskRun& run, const fs::path& qa, const fs::path& staging, const std::string& size) {
  const LandmarkReport* marks = run.landmarks ? &*run.landmarks : nullptr;
  ViewOptions v;
  v.screenshot = qa.string();
  v.write_to = staging;
  ParseSize(size, &v);
  const DiskSceneInput scene = SceneInputFromReport(run.report, run.options, run.input.image, run.input.files.front(),
                                                    &run.input, marks, &run.meta);
  if (ShowDiskScene(scene, v) != 0) throw InputError(qa.string() + ": the QA view could not be rendered");
}

// One line per image where stderr is not a terminal, a progress line where it is.
void PrintProgress(const BatchOutcome& r, std::size_t finished, std::size_t total,
                   std::chrono::steady_clock::time_point start, bool tty) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rate = static_cast<double>(finished) / std::max(elapsed, 1e-3);
  if (tty) {
    if (r.status == "failed" || r.status == "implausible")  // the reason on screen, above the counter
      std::fprintf(stderr, "\r%s %s: %s\n", r.id.c_str(), r.status.c_str(),
                   r.reason.substr(0, r.reason.find('\n')).c_str());
    std::fprintf(stderr, "\r%zu/%zu images, %.2f/s, %.0f s left   ", finished, total, rate,
                 static_cast<double>(total - finished) / rate);
  } else {
    std::fprintf(stderr, "%s %s %.2f s%s%s\n", r.id.c_str(), r.status.c_str(), r.seconds, r.reason.empty() ? "" : ": ",
                 r.reason.substr(0, r.reason.find('\n')).c_str());
  }
}

int MergeBatches(const BatchOptions& o) {
  std::vector<fs::path> dirs(o.merge.begin(), o.merge.end());
  CheckBatchShards(dirs, o.out);
  fs::create_directories(o.out);
  std::vector<std::string> notes;
  const std::size_t failed = WriteBatchSummary(dirs, o.out, std::nullopt, &notes);
  for (const auto& n : notes) std::cerr << "limbus batch: warning: " << n << "\n";
  std::cout << "merged " << dirs.size() << " folders into " << (fs::path(o.out) / "summary.csv").string() << ", "
            << failed << " failed images\n";
  return failed > 0 ? 3 : 0;
}

int RunBatchCommand(const BatchOptions& o) {
  if (o.out.empty()) throw InputError("--out DIR is required");
  if (!o.merge.empty()) return MergeBatches(o);
  BatchJob job;
  job.images = CollectBatchImages(o.inputs, o.channel);
  if (!o.shard.empty()) {
    ShardRecord shard = ParseShard(o.shard);
    job.images = ShareOf(job.images, &shard);
    job.shard = shard;
  }
  job.out = o.out;
  job.pipeline = o.pipeline;
  job.outputs = o.outputs;
  job.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // One display for the run's screenshots (a private Xvfb when there is none), not one Xvfb per image.
  std::optional<DisplayGuard> display;
  if (o.outputs.screenshots) display.emplace(DisplayUse::kOffscreen);
  job.screenshot = [size = o.size](const DiskRun& run, const fs::path& qa, const fs::path& staging) {
    RenderQa(run, qa, staging, size);
  };
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  job.progress = [&](const BatchOutcome& r, std::size_t finished, std::size_t total) {
    PrintProgress(r, finished, total, start, tty);
  };
  job.note = [](const std::string& n) { std::cerr << "limbus batch: warning: " << n << "\n"; };
  // Freed blocks stay in the process for the next image: by glibc's defaults a
  // frame-size block (a 27.6 MB image, a native file's 17.9 MB of line records)
  // went back to the kernel now and then and was mapped and page-faulted anew
  // (docs/performance.md, "Batch").
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  const std::vector<BatchOutcome> outcomes = RunBatch(job);
  if (tty) std::fprintf(stderr, "\n");
  int lost = 0;
  for (const auto& r : outcomes)
    if (!r.note_lost.empty())
      ++lost, std::cerr << "limbus batch: error: " << r.id << " failed (" << r.reason.substr(0, r.reason.find('\n'))
                        << ") and its failure note could not be written: " << r.note_lost << "\n";
  int failed = 0, implausible = 0, skipped = 0;
  for (const auto& r : outcomes)
    failed += r.status == "failed", implausible += r.status == "implausible", skipped += r.status == "skipped";
  const std::size_t n = job.images.size();
  std::cout << n << " images: " << n - failed - implausible - skipped << " done, " << skipped << " already done, "
            << implausible << " implausible, " << failed << " failed; summary in "
            << (fs::path(o.out) / "summary.csv").string() << "\n";
  if (lost > 0) return 2;  // the summary lacks those images: the output folder is the problem
  return failed + implausible > 0 ? 3 : 0;
}

}  // namespace

Command RegisterBatch(CLI::App& app) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* sub = app.add_subcommand(
      "batch", "Geo-reference many images (files, folders or manifests): a report each and one summary");
  sub->add_option("inputs", o->inputs,
                  "Image files (HRIT segments are grouped by name), folders of them, or manifests (one image per "
                  "line: its files)");
  sub->add_option("--out", o->out, "Folder for the reports, summary.csv and summary.json")->required();
  sub->add_option("--threads", o->threads, "Images processed at once (default: all cores)")->check(CLI::Range(1, 256));
  sub->add_option("--shard", o->shard, "K/N: the K-th of N deterministic shares of the inputs");
  sub->add_option("--merge", o->merge, "Join the summaries of these output folders into --out instead")
      ->expected(1, -1);
  sub->add_flag("--points", o->outputs.points, "Also write ID.points.csv (every edge point with its flag)");
  sub->add_option("--channel", o->channel,
                  "Only this channel: HRIT segments by their names (IR_108, HRV, B11, ...), the channel read from a "
                  "SEVIRI native file (default IR_108); other files are taken as they are");
  sub->add_option("--measure", o->outputs.measure,
                  "What measures the corrections: limb, landmarks or both (default: both for HRIT, native and "
                  "netCDF products, limb for PNG/TIFF with a sidecar)")
      ->transform(CLI::CheckedTransformer(MeasureNames(), CLI::ignore_case));
  CLI::Option* shots = sub->add_flag(
      "--screenshots", o->outputs.screenshots,
      "Also render each image's QA view to ID.qa.png (offscreen; Xvfb is started when there is no display)");
  sub->add_option("--size", o->size, "Screenshot size WxH (default 1024x1024)")->needs(shots);
  return {sub, [o] {
            if (o->inputs.empty() && o->merge.empty()) throw InputError("limbus batch: give inputs or --merge DIR...");
            return RunBatchCommand(*o);
          }};
}

}  // namespace limbus::app
