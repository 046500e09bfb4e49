// `limbus simulate-disk`: render a synthetic full-disk image with known truth;
// `limbus simulate-day`: a series of them with a slow drift and the Sun moving.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include <unistd.h>

#include "cli/commands.h"
#include "limbus/conventions.h"
#include "limbus/io/output_files.h"
#include "limbus/simulation/disk_series.h"
#include "limbus/simulation/disk_simulator.h"

namespace limbus::app {
namespace {

struct SimulateOptions {
  std::string scenario, image, meta, truth, utc;
  std::optional<std::uint64_t> seed;
  std::optional<double> roll_arcsec, pitch_arcsec, yaw_arcsec, altitude_error_m;
};

void CheckRange(const std::optional<double>& v, double lo, double hi, const char* flag) {
  if (v && !(*v >= lo && *v <= hi)) {
    std::ostringstream msg;
    msg << flag << ": expected a number in [" << lo << ", " << hi << "], got " << *v;
    throw UsageError(msg.str());
  }
}

int RunSimulate(const SimulateOptions& o) {
  DiskScenario sc = LoadDiskScenario(o.scenario);
  CheckImageFileExtension(o.image);
  OutputFiles outputs({{"--image", o.image}, {"--meta", o.meta}, {"--truth", o.truth}},
                      {{"--scenario", o.scenario},
                       {"the scenario's metadata", sc.nominal.source},
                       {"the scenario's texture", sc.scene.texture_path}});
  CheckRange(o.roll_arcsec, -36000, 36000, "--roll-arcsec");
  CheckRange(o.pitch_arcsec, -36000, 36000, "--pitch-arcsec");
  CheckRange(o.yaw_arcsec, -36000, 36000, "--yaw-arcsec");
  CheckRange(o.altitude_error_m, -1e6, 1e6, "--altitude-error-m");
  if (o.seed) sc.seed = *o.seed;
  if (o.roll_arcsec) sc.truth.attitude_error.roll_rad = RadFromArcsec(*o.roll_arcsec);
  if (o.pitch_arcsec) sc.truth.attitude_error.pitch_rad = RadFromArcsec(*o.pitch_arcsec);
  if (o.yaw_arcsec) sc.truth.attitude_error.yaw_rad = RadFromArcsec(*o.yaw_arcsec);
  if (o.altitude_error_m) sc.truth.distance_error_m = *o.altitude_error_m;
  if (!o.utc.empty()) {
    try {
      sc.nominal.utc = UtcTime::Parse(o.utc);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--utc: ") + e.what());
    }
  }

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  std::string last_stage;
  auto progress = [&](const std::string& stage, double fraction) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (tty) {
      std::cerr << "\rsimulate-disk: " << stage << " " << std::setw(3) << static_cast<int>(fraction * 100) << "%  "
                << std::fixed << std::setprecision(1) << s << " s   " << std::flush;
      if (fraction >= 1.0) std::cerr << "\n";
    } else if (fraction >= 1.0 || stage != last_stage) {
      if (fraction >= 1.0)
        std::cerr << "simulate-disk: " << stage << " done at " << std::fixed << std::setprecision(2) << s << " s\n";
    }
    last_stage = stage;
  };
  std::cerr << "simulate-disk: " << sc.nominal.width_px << " x " << sc.nominal.height_px << " "
            << ToString(sc.nominal.band) << ", " << sc.render.supersampling << "x" << sc.render.supersampling
            << " samples, seed " << sc.seed << "\n";
  const SimulatedDisk result = SimulateDisk(sc, progress);

  try {
    WriteImage(result.image, outputs.Staging(o.image));
  } catch (const InputError&) {
    throw InputError(o.image + ": cannot write the image");
  }
  outputs.WriteText(o.meta, ImageMetadataToJson(result.metadata), "metadata file");
  outputs.WriteText(o.truth, result.truth.ToJson(), "truth file");
  outputs.Commit();
  std::cout << "wrote " << o.image << " (" << result.image.cols << " x " << result.image.rows << ", "
            << (result.image.depth() == CV_16U ? 16 : 8) << "-bit), " << o.meta << ", " << o.truth << "\n";
  std::cout << std::fixed << std::setprecision(2) << "lit share " << result.truth.lit_share << ", impulse pixels "
            << result.truth.impulse_pixels << ", stars " << result.truth.stars_placed << "\n";
  return 0;
}

struct SimulateDayOptions {
  std::string scenario, out, start;
  int images = 24;
  double interval_min = 60.0;
  DayDrift drift;
};

// DIR/day-NNN.png with its .meta.json and .truth.json, and DIR/truth.csv:
// each image's time and the corrections the pipeline should report.
int RunSimulateDay(const SimulateDayOptions& o) {
  namespace fs = std::filesystem;
  const DiskScenario base = LoadDiskScenario(o.scenario);
  DaySeriesOptions d;
  d.images = o.images;
  d.interval_s = 60.0 * o.interval_min;
  d.drift = o.drift;
  if (!o.start.empty()) {
    try {
      d.start = UtcTime::Parse(o.start);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--start: ") + e.what());
    }
  }
  const std::vector<DiskScenario> day = DaySeries(base, d);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (!fs::is_directory(o.out)) throw InputError(o.out + ": cannot create the output folder (--out)");
  std::ostringstream csv;
  csv << std::setprecision(12)
      << "id,image_utc,pitch_arcsec,roll_arcsec,yaw_arcsec,altitude_m,scale_epsilon,lit_share\n";
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < day.size(); ++k) {
    std::ostringstream id;
    id << "day-" << std::setw(3) << std::setfill('0') << k + 1;
    const fs::path stem = fs::path(o.out) / id.str();
    const std::string image = stem.string() + ".png", meta = stem.string() + ".meta.json",
                      truth = stem.string() + ".truth.json";
    const SimulatedDisk sim = SimulateDisk(day[k]);
    OutputFiles outputs({{"image", image}, {"metadata", meta}, {"truth", truth}}, {{"--scenario", o.scenario}});
    WriteImage(sim.image, outputs.Staging(image));
    outputs.WriteText(meta, ImageMetadataToJson(sim.metadata), "metadata file");
    outputs.WriteText(truth, sim.truth.ToJson(), "truth file");
    outputs.Commit();
    const DiskTruth& t = sim.truth;
    csv << id.str() << "," << sim.metadata.utc.ToIso8601() << "," << t.pitch_arcsec << "," << t.roll_arcsec << ","
        << t.yaw_arcsec << "," << t.altitude_m << "," << t.scale_epsilon << "," << t.lit_share << "\n";
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "simulate-day: " << k + 1 << " / " << day.size() << " " << sim.metadata.utc.ToIso8601() << " lit "
              << std::fixed << std::setprecision(2) << t.lit_share << ", " << std::setprecision(1) << s << " s\n"
              << std::defaultfloat;
  }
  const std::string truth_csv = (fs::path(o.out) / "truth.csv").string();
  OutputFiles table({{"truth.csv", truth_csv}}, {{"--scenario", o.scenario}});
  table.WriteText(truth_csv, csv.str(), "truth table");
  table.Commit();
  std::cout << "wrote " << day.size() << " images with their metadata and truth, and " << truth_csv << "\n";
  return 0;
}

}  // namespace

Command RegisterSimulateDay(CLI::App& app) {
  auto o = std::make_shared<SimulateDayOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate-day",
      "Render a series of disks (a simulated day) with a slow drift and the Sun moving, truth per image");
  sub->add_option("--scenario", o->scenario, "Scenario JSON (resources/scenarios/)")->required();
  sub->add_option("--out", o->out, "Folder for day-NNN.png, .meta.json, .truth.json and truth.csv")->required();
  sub->add_option("--images", o->images, "Number of images")->check(CLI::Range(1, 1000));
  sub->add_option("--interval-min", o->interval_min, "Minutes between image times")->check(FiniteRange(0.01, 1440.0));
  sub->add_option("--start", o->start, "The first image's time (default: the scenario's), e.g. 2024-03-20T00:00:00Z");
  sub->add_option("--pitch-drift", o->drift.pitch_arcsec_per_h, "Pitch drift, arcsec per hour")
      ->check(FiniteRange(-3600.0, 3600.0));
  sub->add_option("--roll-drift", o->drift.roll_arcsec_per_h, "Roll drift, arcsec per hour")
      ->check(FiniteRange(-3600.0, 3600.0));
  sub->add_option("--yaw-drift", o->drift.yaw_arcsec_per_h, "Yaw drift, arcsec per hour")
      ->check(FiniteRange(-3600.0, 3600.0));
  sub->add_option("--altitude-drift", o->drift.distance_m_per_h, "Distance error drift, m per hour")
      ->check(FiniteRange(-1e5, 1e5));
  sub->add_option("--epsilon-drift", o->drift.scale_epsilon_per_h, "Scan scale epsilon drift, per hour")
      ->check(FiniteRange(-1e-3, 1e-3));
  return {sub, [o] { return RunSimulateDay(*o); }};
}

Command RegisterSimulateDisk(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate-disk", "Render a synthetic full-disk image with known truth");
  sub->add_option("--scenario", o->scenario, "Scenario JSON (resources/scenarios/)")->required();
  sub->add_option("--image", o->image, "Output image (.png, .tif)")->required();
  sub->add_option("--meta", o->meta, "Output nominal metadata JSON (what the pipeline is given)")->required();
  sub->add_option("--truth", o->truth, "Output truth JSON")->required();
  sub->add_option("--seed", o->seed, "Random seed, a whole number >= 0 (overrides the scenario's)")
      ->check(WholeNumber());
  sub->add_option("--roll-arcsec", o->roll_arcsec, "True roll error, arcsec");
  sub->add_option("--pitch-arcsec", o->pitch_arcsec, "True pitch error, arcsec");
  sub->add_option("--yaw-arcsec", o->yaw_arcsec, "True yaw error, arcsec");
  sub->add_option("--altitude-error-m", o->altitude_error_m, "True error of the satellite's distance, m");
  sub->add_option("--utc", o->utc, "Image time, e.g. 2024-03-20T20:28:00Z");
  return {sub, [o] { return RunSimulate(*o); }};
}

}  // namespace limbus::app
