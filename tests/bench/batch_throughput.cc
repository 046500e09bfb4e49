// Throughput of `limbus batch` on a simulated day, with 1 and 2 threads in the
// same run (a benchmark program, not a test: the figures go to the README).
//
//   build/tests/bench/limbus_bench_batch [--images N] [--scenario S.json]
//       [--repetitions R] [--work DIR] [--threads 1,2] [--input DIR|MANIFEST --images N]
//
// --input times an existing folder or manifest of N images instead (real HRIT
// segments, say) and reports the input bytes per second.
// Simulates the day once into WORK/day (kept: a second run reuses it), then
// for each thread count runs `limbus batch WORK/day --out WORK/out-T` R times
// from an empty output folder and reports the median wall time, images per
// second, and the ratio to one thread. End to end: reading the PNG and its
// sidecar, the method, the report written. Default: 24 SEVIRI-like 3712 x
// 3712 16-bit infrared images (resources/scenarios/seviri_ir_scenario.json).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

int Run(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

int main(int argc, char** argv) {
  int images = 24, repetitions = 3;
  std::string scenario = LIMBUS_SOURCE_DIR "/resources/scenarios/seviri_ir_scenario.json";
  fs::path work = fs::temp_directory_path() / "limbus_bench_batch";
  std::vector<int> threads = {1, 2};
  std::string input;
  CLI::App cli{"Throughput of limbus batch, end to end, with each thread count in the same run"};
  cli.add_option("--images", images, "images to simulate, or to take from --input")->check(CLI::Range(1, 1000000));
  cli.add_option("--scenario", scenario, "disk scenario to simulate")->check(CLI::ExistingFile);
  cli.add_option("--repetitions", repetitions, "runs per thread count (median)")->check(CLI::Range(1, 1000000));
  cli.add_option("--work", work, "work folder (the simulated day is kept there)");
  cli.add_option("--input", input, "an existing folder or manifest instead of the simulated day")
      ->check(CLI::ExistingPath);
  cli.add_option("--threads", threads, "thread counts, such as 1,2")->delimiter(',')->check(CLI::Range(1, 1024));
  CLI11_PARSE(cli, argc, argv);
  fs::path day = work / ("day-" + std::to_string(images));
  std::uintmax_t bytes = 0;
  if (!input.empty()) {
    day = input;
    if (fs::is_directory(day)) {
      for (const auto& e : fs::directory_iterator(day)) bytes += e.file_size();
    } else {  // a manifest: every file of every line
      std::ifstream in(input);
      for (std::string line; std::getline(in, line);) {
        std::istringstream words(line.substr(0, line.find('#')));
        for (std::string f; words >> f;)
          bytes += fs::file_size(fs::path(f).is_absolute() ? fs::path(f) : day.parent_path() / f);
      }
    }
  } else {
    if (!fs::exists(day / "truth.csv")) {
      std::cerr << "simulating " << images << " images into " << day << " (once)\n";
      const std::string cmd = std::string(LIMBUS_EXE) + " simulate-day --scenario " + scenario + " --out " +
                              day.string() + " --images " + std::to_string(images) +
                              " --interval-min 60 --pitch-drift 2 --roll-drift -1.5 --yaw-drift 5 --epsilon-drift "
                              "2e-6 2>/dev/null >/dev/null";
      if (Run(cmd) != 0) {
        std::cerr << "simulate-day failed: " << cmd << "\n";
        return 1;
      }
    }
    for (const auto& e : fs::directory_iterator(day))
      if (e.path().extension() == ".png") bytes += e.file_size();
  }
  std::printf("limbus batch on %d images of %s (%.0f MB of input), median of %d runs\n", images, day.string().c_str(),
              static_cast<double>(bytes) / 1e6, repetitions);
  std::printf("%8s %10s %10s %10s %10s\n", "threads", "wall_s", "images/s", "MB/s", "speed-up");
  double one = 0.0;
  for (int t : threads) {
    std::vector<double> wall;
    for (int r = 0; r < repetitions; ++r) {
      const fs::path out = work / ("out-" + std::to_string(t));
      fs::remove_all(out);
      const auto start = std::chrono::steady_clock::now();
      const int status = Run(std::string(LIMBUS_EXE) + " batch " + day.string() + " --out " + out.string() +
                             " --threads " + std::to_string(t) + " >/dev/null 2>&1");
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (status != 0 && status != 3) {
        std::cerr << "limbus batch exited " << status << "\n";
        return 1;
      }
    }
    std::sort(wall.begin(), wall.end());
    const double median = wall[wall.size() / 2];
    if (one == 0.0) one = median;
    std::printf("%8d %10.3f %10.2f %10.1f %10.2f\n", t, median, images / median,
                static_cast<double>(bytes) / 1e6 / median, one / median);
  }
  return 0;
}
