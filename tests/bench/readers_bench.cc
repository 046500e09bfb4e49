// Speed of reading the real formats, beside a plain cv::imread of the same
// pixels as a 16-bit PNG (issue 10). Files: the real HRIT segments of
// tests/data/realdata (provenance in its README) and a 5424 x 5424 GOES-R ABI
// netCDF-4 written once by tests/abi_test_file.h (the full-disk 2 km grid),
// and a full-disk 3712 x 3712 SEVIRI native file (tests/seviri_native_file.h:
// the simulated SEVIRI-like infrared disk as 10-bit counts with the real
// Meteosat-9 prologue), written once and left in the temporary folder as
// limbus_bench_native_full_disk.nat for limbus_bench_batch --input (README).
//   build/tests/bench/limbus_bench_readers --benchmark_repetitions=3
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "abi_test_file.h"
#include "limbus/disk/disk_pipeline.h"
#include "limbus/io/image_input.h"
#include "limbus/simulation/disk_simulator.h"
#include "seviri_native_file.h"

namespace {

namespace fs = std::filesystem;

fs::path Real(const std::string& name) { return fs::path(LIMBUS_SOURCE_DIR) / "tests/data/realdata" / name; }
const std::vector<fs::path> kMsg = {Real("H-000-MSG2__-MSG2________-IR_108___-000004___-201010111400-__"),
                                    Real("H-000-MSG2__-MSG2________-IR_108___-000005___-201010111400-__"),
                                    Real("H-000-MSG2__-MSG2________-_________-PRO______-201010111400-__")};
const std::vector<fs::path> kHimawari = {Real("IMG_DK01B11_202009201110_010.hrit.bz2")};

// A full-disk 5424 x 5424 ABI file (the 2 km grid), written once.
const fs::path& AbiFile() {
  static const fs::path path = [] {
    limbus::test::Grid g;
    g.columns = g.rows = 5424;
    g.x_offset = -0.151844;
    g.y_offset = 0.151844;
    g.attribute_type = NC_FLOAT;
    g.chunk = 226;  // as real full-disk files store Rad: 226 x 226 chunks, deflated
    return limbus::test::WriteAbiFile("bench_5424", g);
  }();
  return path;
}

// A full-disk SEVIRI native file of the simulated SEVIRI-like infrared disk, its
// counts scaled to 10 bits; written once.
const fs::path& NativeFullDisk() {
  static const fs::path path = [] {
    const fs::path p = fs::temp_directory_path() / "limbus_bench_native_full_disk.nat";
    const limbus::SimulatedDisk sim = limbus::SimulateDisk(
        limbus::LoadDiskScenario(LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json"));
    double high = 0.0;
    cv::minMaxLoc(sim.image, nullptr, &high);
    cv::Mat counts;
    sim.image.convertTo(counts, CV_16U, 1023.0 / std::max(1.0, high));
    limbus::test::NativeFile f;
    f.south = f.east = 1;
    limbus::test::WriteNative(p, f, counts);
    return p;
  }();
  return path;
}

// The same pixels as a 16-bit PNG, for cv::imread.
fs::path AsPng(const std::vector<fs::path>& files, const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("limbus_bench_" + name + ".png");
  if (!fs::exists(p)) cv::imwrite(p.string(), limbus::ReadImagePixels(files));
  return p;
}

void BM_Read(benchmark::State& state, const std::vector<fs::path>& files, const char* label) {
  cv::setNumThreads(1);
  for (auto _ : state) benchmark::DoNotOptimize(limbus::ReadImageInput(files).image.data);
  state.SetLabel(label);
}
// Only the pixels of the limb band the disk pipeline reads (ReadOptions::wanted, PipelineWantedPixels).
void BM_ReadLimbBand(benchmark::State& state, const fs::path& file, const char* label) {
  cv::setNumThreads(1);
  limbus::ReadOptions band;
  band.wanted = [](const limbus::ImageMetadata& m) { return limbus::PipelineWantedPixels(m, {}); };
  for (auto _ : state) benchmark::DoNotOptimize(limbus::ReadImageInput({file}, band).image.data);
  state.SetLabel(label);
}
void BM_Imread(benchmark::State& state, const std::vector<fs::path>& files, const std::string& name) {
  cv::setNumThreads(1);
  const fs::path png = AsPng(files, name);
  for (auto _ : state) benchmark::DoNotOptimize(cv::imread(png.string(), cv::IMREAD_UNCHANGED).data);
  state.SetLabel("cv::imread of the same pixels as a 16-bit PNG");
}

BENCHMARK_CAPTURE(BM_Read, MsgTwoSegmentsAndPrologue, kMsg, "EUMETSAT HRIT, 3712 x 928, 10-bit")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Imread, MsgPng, kMsg, "msg")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Read, HimawariBzip2Segment, kHimawari, "JMA HRIT bzip2, 2750 x 275, 16-bit")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Imread, HimawariPng, kHimawari, "himawari")->Unit(benchmark::kMillisecond);
void BM_ReadAbi(benchmark::State& state) { BM_Read(state, {AbiFile()}, "GOES-R ABI netCDF-4, 5424 x 5424"); }
BENCHMARK(BM_ReadAbi)->Unit(benchmark::kMillisecond);
void BM_ReadAbiLimbBand(benchmark::State& state) {
  BM_ReadLimbBand(state, AbiFile(), "the same, only the chunks of the limb band");
}
BENCHMARK(BM_ReadAbiLimbBand)->Unit(benchmark::kMillisecond);
void BM_ImreadAbi(benchmark::State& state) { BM_Imread(state, {AbiFile()}, "abi"); }
BENCHMARK(BM_ImreadAbi)->Unit(benchmark::kMillisecond);
void BM_ReadNativeFullDisk(benchmark::State& state) {
  BM_Read(state, {NativeFullDisk()}, "SEVIRI native, 3712 x 3712, 10-bit");
}
BENCHMARK(BM_ReadNativeFullDisk)->Unit(benchmark::kMillisecond);
void BM_ReadNativeLimbBand(benchmark::State& state) {
  BM_ReadLimbBand(state, NativeFullDisk(), "the same, only the limb band's pixels unpacked");
}
BENCHMARK(BM_ReadNativeLimbBand)->Unit(benchmark::kMillisecond);
void BM_ImreadNative(benchmark::State& state) { BM_Imread(state, {NativeFullDisk()}, "native"); }
BENCHMARK(BM_ImreadNative)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
