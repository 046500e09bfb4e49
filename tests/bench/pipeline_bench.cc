// Speed of the disk pipeline on a SEVIRI-size 16-bit image already decoded,
// on one core, per stage, beside OpenCV's pixel-level threshold +
// findContours + fitEllipse on the same image (the ratio is the figure).
//   build/tests/bench/limbus_bench_pipeline --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/simulation/disk_simulator.h"

namespace {

const limbus::SimulatedDisk& Image() {
  static const limbus::SimulatedDisk sim = [] {
    cv::setNumThreads(1);
    return limbus::SimulateDisk(
        limbus::LoadDiskScenario(LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json"));
  }();
  return sim;
}

void BM_LimbusDiskPipeline(benchmark::State& state) {
  const auto& sim = Image();
  limbus::DiskPipelineOptions o;
  o.edge_mode = static_cast<limbus::EdgeMode>(state.range(0));
  std::map<std::string, double> stage_sum;
  for (auto _ : state) {
    const limbus::DiskReport r = limbus::RunDiskPipeline(sim.image, sim.metadata, o);
    for (const auto& [stage, ms] : r.stage_ms) stage_sum[stage] += ms;
    benchmark::DoNotOptimize(r.corrections.pitch_arcsec);
  }
  for (const auto& [stage, ms] : stage_sum)
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  state.SetLabel(limbus::ToString(o.edge_mode) + " edges, geometric fit");
}
BENCHMARK(BM_LimbusDiskPipeline)
    ->Arg(static_cast<int>(limbus::EdgeMode::kArea))
    ->Arg(static_cast<int>(limbus::EdgeMode::kPaper))
    ->Unit(benchmark::kMillisecond);

void BM_OpenCvThresholdContoursFitEllipse(benchmark::State& state) {
  const auto& sim = Image();
  for (auto _ : state) {
    cv::Mat binary;
    cv::Mat eight;
    sim.image.convertTo(eight, CV_8U, 1.0 / 256.0);
    cv::threshold(eight, binary, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    size_t best = 0;
    for (size_t i = 1; i < contours.size(); ++i)
      if (contours[i].size() > contours[best].size()) best = i;
    const cv::RotatedRect e = cv::fitEllipse(contours[best]);
    benchmark::DoNotOptimize(e.center.x);
  }
  state.SetLabel("8-bit Otsu threshold, findContours, fitEllipse (pixel level)");
}
BENCHMARK(BM_OpenCvThresholdContoursFitEllipse)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
