// Speed of the target-geolocation Monte Carlo (issue 6): one paper table,
// 100 variants x 2 areas x 16 targets, every estimator; and each estimator on
// one target's 12 rays, so the table's cost can be read off.
#include <benchmark/benchmark.h>

#include "limbus/simulation/target_simulation.h"

namespace {

void BM_PaperTable(benchmark::State& state) {
  limbus::TargetSimulationConfig c = limbus::TargetSimulationConfig::PaperTable(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(limbus::SimulateTargetTables(c));
  state.SetLabel("100 variants, 32 targets, 3 estimators + Cramer-Rao");
}
BENCHMARK(BM_PaperTable)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

const limbus::SimulatedPass& Pass() {
  static const limbus::SimulatedPass pass = limbus::SimulatePass(limbus::TargetSimulationConfig::PaperTable(1), 1, 0);
  return pass;
}

void BM_Collinearity(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(limbus::EstimateByCollinearity(Pass().rays[12]));
}
BENCHMARK(BM_Collinearity)->Unit(benchmark::kMicrosecond);

void BM_LawOfSines(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(limbus::EstimateByLawOfSines(Pass().rays[12]));
}
BENCHMARK(BM_LawOfSines)->Unit(benchmark::kMicrosecond);

void BM_Optimal(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(limbus::EstimateOptimal(Pass().rays[12], Pass().model));
}
BENCHMARK(BM_Optimal)->Unit(benchmark::kMicrosecond);

// One target seen N times over: the 12 rays repeated. Linear in N (issue 14:
// 10^5 rays took over 120 s when the parallel-ray test compared every pair).
std::vector<limbus::TargetRay> ManyRays(int n) {
  std::vector<limbus::TargetRay> rays;
  for (int i = 0; i < n; ++i) rays.push_back(Pass().rays[12][static_cast<size_t>(i % 12)]);
  return rays;
}

void BM_CollinearityManyRays(benchmark::State& state) {
  const auto rays = ManyRays(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(limbus::EstimateByCollinearity(rays));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_CollinearityManyRays)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Complexity()
    ->Unit(benchmark::kMillisecond);

void BM_OptimalManyRays(benchmark::State& state) {
  const auto rays = ManyRays(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(limbus::EstimateOptimal(rays, Pass().model));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_OptimalManyRays)->RangeMultiplier(10)->Range(1000, 100000)->Complexity()->Unit(benchmark::kMillisecond);

void BM_SimulatePass(benchmark::State& state) {
  const limbus::TargetSimulationConfig c = limbus::TargetSimulationConfig::PaperTable(1);
  int v = 0;
  for (auto _ : state) benchmark::DoNotOptimize(limbus::SimulatePass(c, 1, v++));
}
BENCHMARK(BM_SimulatePass)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
