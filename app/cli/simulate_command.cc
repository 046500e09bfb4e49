// `limbus simulate-disk`: render a synthetic full-disk image with known truth.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>

#include <unistd.h>

#include "cli/commands.h"
#include "limbus/conventions.h"
#include "limbus/io/output_files.h"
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

}  // namespace

Command RegisterSimulateDisk(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate-disk", "Render a synthetic full-disk image with known truth");
  sub->add_option("--scenario", o->scenario, "Scenario JSON (resources/scenarios/)")->required();
  sub->add_option("--image", o->image, "Output image (.png, .tif)")->required();
  sub->add_option("--meta", o->meta, "Output nominal metadata JSON (what the pipeline is given)")->required();
  sub->add_option("--truth", o->truth, "Output truth JSON")->required();
  sub->add_option("--seed", o->seed, "Random seed, a whole number >= 0 (overrides the scenario's)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--roll-arcsec", o->roll_arcsec, "True roll error, arcsec");
  sub->add_option("--pitch-arcsec", o->pitch_arcsec, "True pitch error, arcsec");
  sub->add_option("--yaw-arcsec", o->yaw_arcsec, "True yaw error, arcsec");
  sub->add_option("--altitude-error-m", o->altitude_error_m, "True error of the satellite's distance, m");
  sub->add_option("--utc", o->utc, "Image time, e.g. 2024-03-20T20:28:00Z");
  return {sub, [o] { return RunSimulate(*o); }};
}

}  // namespace limbus::app
