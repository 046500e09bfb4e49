// Speed of the disk pipeline on a SEVIRI-size 16-bit image already decoded,
// on one core, per stage, beside OpenCV's pixel-level threshold +
// findContours + fitEllipse on the same image (the ratio is the figure:
// BM_DiskPipeline_Default / BM_OpenCvPeer in --benchmark_format=json).
//   build/tests/bench/limbus_bench_pipeline --benchmark_repetitions=5
// BM_RankValueMedian: the selection most of the robust statistics take.
// BM_NormalEquations / BM_NormalEquationsEigenPeer: the fits' J^T J and J^T r.
// BM_DiskPipeline_BaselineSimd: the default with the kernels held at SSE2.
//
// Both sides get the same allocator: glibc serves a block above its mmap
// threshold with fresh pages, faulted in on first touch, and raises that
// threshold only past a freed block strictly larger than the next request.
// The peer's three 13.7 MB temporaries an iteration were therefore mapped and
// faulted anew each time (137 ms a round on this VM against 13 ms) unless a
// benchmark before it had freed a larger block: the figure depended on the
// filter. main() fixes the thresholds so that every benchmark reuses its
// memory whatever ran before; the limbus pipeline allocates no frame-size
// temporary and was not affected (26.4-27.1 ms before, 25.6 after, one sitting).
#include <map>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/common/normal_equations.h"
#include "limbus/common/statistics.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/simd.h"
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

void RunPipeline(benchmark::State& state, const limbus::DiskPipelineOptions& o, const std::string& label) {
  const auto& sim = Image();
  std::map<std::string, double> stage_sum;
  for (auto _ : state) {
    const limbus::DiskReport r = limbus::RunDiskPipeline(sim.image, sim.metadata, o);
    for (const auto& [stage, ms] : r.stage_ms) stage_sum[stage] += ms;
    benchmark::DoNotOptimize(r.corrections.pitch_arcsec);
  }
  for (const auto& [stage, ms] : stage_sum)
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
  state.SetLabel(label);
}

// The default pipeline: area edges in the limb band, geometric fit, the estimate.
void BM_DiskPipeline_Default(benchmark::State& state) {
  RunPipeline(state, limbus::DiskPipelineOptions{}, "default: limb band, area edges, geometric fit");
}
BENCHMARK(BM_DiskPipeline_Default)->Unit(benchmark::kMillisecond);

// The default pipeline with the kernels at SSE2 where the processor has AVX2
// (limbus/simd.h; the same report): what AVX2 saves, and the speed on a
// processor without it. The label says which level ran.
void BM_DiskPipeline_BaselineSimd(benchmark::State& state) {
  const limbus::SimdLevel before = limbus::ActiveSimdLevel();
  limbus::SetSimdLevel(limbus::SimdLevel::kBaseline);
  RunPipeline(state, limbus::DiskPipelineOptions{}, "default, kernels at the baseline (SSE2 on x86-64)");
  limbus::SetSimdLevel(before);
}
BENCHMARK(BM_DiskPipeline_BaselineSimd)->Unit(benchmark::kMillisecond);

// The same on the full frame (the paper's segmentation): what the band saves.
void BM_DiskPipeline_FullFrame(benchmark::State& state) {
  limbus::DiskPipelineOptions o;
  o.limb_band = false;
  RunPipeline(state, o, "full frame, area edges, geometric fit");
}
BENCHMARK(BM_DiskPipeline_FullFrame)->Unit(benchmark::kMillisecond);

// The paper's edge points (the bilinear surface, 20 points per tetrad).
void BM_DiskPipeline_PaperEdges(benchmark::State& state) {
  limbus::DiskPipelineOptions o;
  o.edge_mode = limbus::EdgeMode::kPaper;
  RunPipeline(state, o, "limb band, paper edges, geometric fit");
}
BENCHMARK(BM_DiskPipeline_PaperEdges)->Unit(benchmark::kMillisecond);

// The pixel-level peer: 8-bit Otsu threshold, findContours, fitEllipse.
void BM_OpenCvPeer(benchmark::State& state) {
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
BENCHMARK(BM_OpenCvPeer)->Unit(benchmark::kMillisecond);

// The median of n Gaussian residuals by RankValue (rule (17) takes two of 64
// every fourth point; its last <= 16 values are selected by counting), each
// iteration on a fresh copy of one of 256 samples.
void BM_RankValueMedian(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss;
  std::vector<std::vector<double>> samples(256, std::vector<double>(n));
  for (auto& sample : samples)
    for (double& x : sample) x = gauss(rng);
  std::vector<double> work(n);
  std::size_t i = 0;
  for (auto _ : state) {
    work = samples[i++ % samples.size()];
    benchmark::DoNotOptimize(limbus::RankValue(work.data(), n, n / 2));
  }
}
BENCHMARK(BM_RankValueMedian)->Arg(16)->Arg(64)->Arg(544)->Arg(9000)->Unit(benchmark::kNanosecond);

// The same with rule (17)'s guess: the median of the neighbourhood four
// points back (n values of a stream of Gaussian residuals, the guess from the
// n values four before them), the first pivot RankValue is given. 8192
// neighbourhoods: with 256 the branch predictor learnt the sequence, and a
// version that branched on the values looked as fast here as it was slow in
// the pipeline.
void BM_RankValueMedianWithGuess(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss;
  constexpr std::size_t kNeighbourhoods = 8192;
  std::vector<double> stream(kNeighbourhoods * 4 + n);
  for (double& x : stream) x = gauss(rng);
  std::vector<double> guesses(kNeighbourhoods);
  for (std::size_t s = 0; s < guesses.size(); ++s) {
    std::vector<double> before(stream.begin() + static_cast<long>(4 * s),
                               stream.begin() + static_cast<long>(4 * s + n));
    guesses[s] = limbus::Median(before);
  }
  std::vector<double> work(n);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t s = i++ % guesses.size();
    const auto from = stream.begin() + static_cast<long>(4 * s + 4);
    std::copy(from, from + static_cast<long>(n), work.begin());
    benchmark::DoNotOptimize(limbus::RankValue(work.data(), n, n / 2, guesses[s]));
  }
}
BENCHMARK(BM_RankValueMedianWithGuess)->Arg(64)->Unit(benchmark::kNanosecond);

// J^T J and J^T r of an 8000 x 5 Jacobian (the correction estimate's, the
// geometric fit's: eight a pipeline run on the SEVIRI-like sample, seven
// Jacobians of the two fits' compressed costs and the estimate's covariance),
// by NormalEquations and, in the same run, by Eigen's products as the fits
// took them before.
using Jacobian5 = Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor>;
std::pair<Jacobian5, Eigen::VectorXd> RandomJacobian(long rows) {
  std::mt19937 rng(1);
  std::normal_distribution<double> gauss;
  Jacobian5 j(rows, 5);
  Eigen::VectorXd r(rows);
  for (long i = 0; i < rows; ++i) {
    for (int k = 0; k < 5; ++k) j(i, k) = gauss(rng);
    r[i] = gauss(rng);
  }
  return {j, r};
}

void BM_NormalEquations(benchmark::State& state) {
  const auto [j, r] = RandomJacobian(state.range(0));
  Eigen::Matrix<double, 5, 5> h;
  Eigen::Matrix<double, 5, 1> g;
  for (auto _ : state) {
    limbus::NormalEquations<5>(j, r, &h, &g);
    benchmark::DoNotOptimize(h.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_NormalEquations)->Arg(8000)->Unit(benchmark::kMicrosecond);

void BM_NormalEquationsEigenPeer(benchmark::State& state) {
  const auto [j, r] = RandomJacobian(state.range(0));
  for (auto _ : state) {
    const Eigen::Matrix<double, 5, 5> h = j.transpose() * j;
    const Eigen::Matrix<double, 5, 1> g = j.transpose() * r;
    benchmark::DoNotOptimize(h.data());
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_NormalEquationsEigenPeer)->Arg(8000)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  // 256 MB: above any block either side allocates (the image is 27.6 MB).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
