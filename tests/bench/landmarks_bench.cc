// Speed of the landmarks (issue 41) on a SEVIRI-size 3712 x 3712 full disk
// on one core: the chips and their solution (BM_LandmarkChips, the issue's
// target 200 ms), reading the shorelines through GMT (BM_ReadShorelines), and
// two peers in the same run, as ratios: the limb pipeline on the same image
// (BM_DiskPipelinePeer) and OpenCV's normalised cross-correlation
// (matchTemplate, the classic landmark matcher) of a 44 x 44 template over
// the same 6 px search window at every chip (BM_MatchTemplatePeer).
//   build/tests/bench/limbus_bench_landmarks --benchmark_repetitions=3
// The scene: the GSHHG land mask (grdlandmask, 0.03 deg) seen from 0 deg,
// blur 0.8 px, noise 10 against a land-sea step of 300; about 10 s to set up.
#include <cmath>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/shorelines.h"
#include "limbus/landmarks/landmark_solution.h"
#include "limbus/simulation/disk_simulator.h"
#include "limbus/simulation/land_scene.h"

namespace {

struct Scene {
  limbus::ImageMetadata meta;
  limbus::ShorelineQuery query;
  std::vector<limbus::Shoreline> shores;
  cv::Mat image;    // CV_32F
  cv::Mat image16;  // CV_16U, for the limb pipeline
  std::vector<limbus::LandmarkChip> chips;
};

const Scene& TheScene() {
  static const Scene scene = [] {
    cv::setNumThreads(1);
    Scene s;
    s.meta = limbus::LoadDiskScenario(LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json").nominal;
    s.query.box_deg = limbus::GeographicFootprintDeg(s.meta);
    s.shores = limbus::ReadShorelines(s.query);
    const limbus::LandMask mask = limbus::ReadLandMask(s.query.box_deg, 0.03, 0.03);
    limbus::LandSceneOptions o;
    o.blur_sigma_px = 0.8;
    o.noise_sigma = 10.0;
    o.supersample = 8;
    s.image = limbus::RenderLandScene(s.meta, mask, o);
    s.image.convertTo(s.image16, CV_16U);
    s.chips = limbus::MeasureLandmarkChips(s.image, s.meta, s.shores);
    return s;
  }();
  return scene;
}

void BM_LandmarkChips(benchmark::State& state) {
  const Scene& s = TheScene();
  int accepted = 0;
  for (auto _ : state) {
    std::vector<limbus::LandmarkChip> chips = limbus::MeasureLandmarkChips(s.image, s.meta, s.shores);
    const limbus::LandmarkSolution sol = limbus::SolveLandmarkAttitude(&chips, s.meta);
    accepted = sol.chips_accepted;
    benchmark::DoNotOptimize(sol.value_arcsec[0]);
  }
  state.counters["chips"] = static_cast<double>(s.chips.size());
  state.counters["accepted"] = accepted;
}
BENCHMARK(BM_LandmarkChips)->Unit(benchmark::kMillisecond);

void BM_ReadShorelines(benchmark::State& state) {
  const Scene& s = TheScene();
  for (auto _ : state) benchmark::DoNotOptimize(limbus::ReadShorelines(s.query).size());
}
BENCHMARK(BM_ReadShorelines)->Unit(benchmark::kMillisecond);

void BM_DiskPipelinePeer(benchmark::State& state) {
  const Scene& s = TheScene();
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(limbus::RunDiskPipeline(s.image16, s.meta).corrections.pitch_arcsec);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
}
BENCHMARK(BM_DiskPipelinePeer)->Unit(benchmark::kMillisecond);

void BM_MatchTemplatePeer(benchmark::State& state) {
  const Scene& s = TheScene();
  const int half = 22, search = 6;
  std::vector<cv::Point> centres;
  for (const limbus::LandmarkChip& c : s.chips) {
    const cv::Point p(static_cast<int>(std::lround(c.centre_px.x())), static_cast<int>(std::lround(c.centre_px.y())));
    if (p.x - half - search >= 0 && p.y - half - search >= 0 && p.x + half + search < s.image.cols &&
        p.y + half + search < s.image.rows)
      centres.push_back(p);
  }
  cv::Mat result;
  for (auto _ : state)
    for (const cv::Point& p : centres) {
      const cv::Mat templ = s.image(cv::Rect(p.x - half, p.y - half, 2 * half, 2 * half));
      const cv::Mat window =
          s.image(cv::Rect(p.x - half - search, p.y - half - search, 2 * (half + search), 2 * (half + search)));
      cv::matchTemplate(window, templ, result, cv::TM_CCOEFF_NORMED);
      benchmark::DoNotOptimize(result.data);
    }
  state.counters["chips"] = static_cast<double>(centres.size());
}
BENCHMARK(BM_MatchTemplatePeer)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
