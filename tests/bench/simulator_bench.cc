// Render time of a SEVIRI-size full disk (3712 x 3712, 16-bit, 4 x 4 samples)
// on one core: adaptive integration (analytic limb, 4 x 4 where the scene
// varies inside a pixel) against 4 x 4 samples in every pixel.
//   build/tests/bench/limbus_bench_simulator --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "limbus/simulation/disk_simulator.h"

namespace {

limbus::DiskScenario Scenario(bool everywhere) {
  limbus::DiskScenario sc = limbus::LoadDiskScenario(LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json");
  sc.render.supersample_everywhere = everywhere;
  return sc;
}

void BM_SimulateSeviriFullDisk(benchmark::State& state) {
  const limbus::DiskScenario sc = Scenario(state.range(0) != 0);
  for (auto _ : state) {
    const limbus::SimulatedDisk sim = limbus::SimulateDisk(sc);
    benchmark::DoNotOptimize(sim.image.data);
  }
  state.SetLabel(state.range(0) ? "4x4 in every pixel" : "adaptive: analytic limb, 4x4 where needed");
}
BENCHMARK(BM_SimulateSeviriFullDisk)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
