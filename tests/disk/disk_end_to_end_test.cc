// End to end on each sample scenario: simulate with its own truth and noise,
// run the pipeline, compare the report with the truth. Tolerances are four
// times the RMS errors the Monte Carlo measured for the same set-up
// (tests/bench/limbus_disk_monte_carlo, 100 images for the SEVIRI cases,
// 30 for GOES and Elektro; figures in issue 4's closing note), so a failure
// means the method got worse, not bad luck (p < 1e-4 per value).
#include <gtest/gtest.h>

#include "limbus/disk/disk_pipeline.h"
#include "limbus/simulation/disk_simulator.h"
#include "test_util.h"

namespace limbus {
namespace {

struct EndToEnd {
  const char* scenario;
  double limb_height_m;                              // the compensation the analyst would give
  double roll_pitch_arcsec, yaw_arcsec, altitude_m;  // 4 x Monte Carlo RMS; yaw < 0: not estimated
};

void PrintTo(const EndToEnd& e, std::ostream* os) { *os << e.scenario; }

class DiskEndToEnd : public ::testing::TestWithParam<EndToEnd> {};

TEST_P(DiskEndToEnd, ReportMatchesTruthWithinTheMonteCarloSpread) {
  const EndToEnd& c = GetParam();
  const DiskScenario sc = LoadDiskScenario(test::ResourcePath(std::string("scenarios/") + c.scenario));
  const SimulatedDisk sim = SimulateDisk(sc);
  DiskPipelineOptions o;
  o.limb_height_m = c.limb_height_m;
  const DiskReport r = RunDiskPipeline(sim.image, sim.metadata, o);
  const DiskTruth& t = sim.truth;
  EXPECT_NEAR(r.corrections.roll_arcsec, t.roll_arcsec, c.roll_pitch_arcsec);
  EXPECT_NEAR(r.corrections.pitch_arcsec, t.pitch_arcsec, c.roll_pitch_arcsec);
  EXPECT_NEAR(r.corrections.altitude_m, t.altitude_m, c.altitude_m);
  if (c.yaw_arcsec > 0) {
    EXPECT_FALSE(r.fit.tilt_fixed);
    EXPECT_NEAR(r.corrections.yaw_arcsec, t.yaw_arcsec, c.yaw_arcsec);
  } else {
    EXPECT_TRUE(r.fit.tilt_fixed);  // too little limb to estimate the tilt
  }
  std::printf("[ e2e      ] %s: roll %+.3f, pitch %+.3f, yaw %+.1f arcsec, altitude %+.0f m off the truth\n",
              c.scenario, r.corrections.roll_arcsec - t.roll_arcsec, r.corrections.pitch_arcsec - t.pitch_arcsec,
              r.corrections.yaw_arcsec - t.yaw_arcsec, r.corrections.altitude_m - t.altitude_m);
}

INSTANTIATE_TEST_SUITE_P(SampleScenarios, DiskEndToEnd,
                         ::testing::Values(EndToEnd{"seviri_ir_scenario.json", 0.0, 0.14, 220.0, 600.0},
                                           EndToEnd{"seviri_vis_scenario.json", 0.0, 2.4, -1.0, 3100.0},
                                           EndToEnd{"goes_scenario.json", 10000.0, 0.24, 510.0, 21800.0},
                                           EndToEnd{"elektro_l_scenario.json", 0.0, 1.2, 1000.0, 790.0}),
                         [](const ::testing::TestParamInfo<EndToEnd>& p) {
                           const std::string name = p.param.scenario;
                           return name.substr(0, name.find("_scenario"));
                         });

}  // namespace
}  // namespace limbus
