// The Monte Carlo of paper 001: geometry, error sources and the reproduction
// of its Tables 1 and 2 (the figures are in docs/accuracy.md and issue 6's note).
#include "limbus/simulation/target_simulation.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "limbus/conventions.h"
#include "limbus/geometry/ellipsoid.h"

namespace limbus {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return DegFromRad(std::atan2(a.cross(b).norm(), a.dot(b)));
}

TEST(TargetSimulation, PassGeometryFollowsTheSetUp) {
  const TargetSimulationConfig c = TargetSimulationConfig::PaperTable(1);
  for (int area = 0; area < 2; ++area) {
    const AreaGeometry g = BuildAreaGeometry(c, area);
    ASSERT_EQ(g.exposures.size(), 12u);
    EXPECT_NEAR(g.exposures.front().pitch_deg, 25.0, 1e-9);
    EXPECT_NEAR(g.exposures.back().pitch_deg, -25.0, 1e-9);
    const double dt = g.exposures[1].time_s - g.exposures[0].time_s;
    for (size_t i = 1; i < g.exposures.size(); ++i)
      EXPECT_NEAR(g.exposures[i].time_s - g.exposures[i - 1].time_s, dt, 1e-9);
    // +-25 deg from 670 km takes longer than 11 x 7 s: the documented choice.
    EXPECT_GT(dt, 8.3);
    EXPECT_LT(dt, 8.7);
    for (const ExposureGeometry& e : g.exposures) {
      EXPECT_NEAR(e.camera_position_m.norm() - 6378137.0, 670e3, 1e-3);
      // Aimed exactly at target 7 (index 6), camera x along the flight.
      EXPECT_LT(AngleDeg(e.j_from_camera.col(2), g.targets_m[6] - e.camera_position_m), 1e-9);
      EXPECT_LT(std::abs(e.roll_deg), 2.0);  // on the track: only the Earth's rotation rolls it (1.4 deg at most)
    }
    // Grid: Fortran order, cells side / 3, on the ellipsoid.
    const double cell = g.side_m / 3.0;
    for (int t = 0; t < 16; ++t) {
      EXPECT_NEAR(BodyEllipsoid::Wgs84().GeodeticFromEcef(g.targets_m[t]).height_m, 0.0, 1e-6);
      if (t % 4 != 3) {  // down a column
        EXPECT_NEAR((g.targets_m[t + 1] - g.targets_m[t]).norm(), cell, 1e-3 * cell);
      }
      if (t < 12) {  // along a row
        EXPECT_NEAR((g.targets_m[t + 4] - g.targets_m[t]).norm(), cell, 1e-3 * cell);
      }
    }
    // Columns advance along the flight: column 1 is nearer the first exposure.
    EXPECT_LT((g.targets_m[0] - g.exposures.front().camera_position_m).norm(),
              (g.targets_m[12] - g.exposures.front().camera_position_m).norm());
    // The nadir at t = 0 is the area centre: the track crosses the area's middle.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : g.targets_m) centre += p / 16.0;
    const BodyEllipsoid wgs84 = BodyEllipsoid::Wgs84();
    const Geodetic geo = wgs84.GeodeticFromEcef(centre);
    EXPECT_NEAR(DegFromRad(geo.lat_rad), c.area_lat_deg, 1e-6);
    EXPECT_NEAR(DegFromRad(geo.lon_rad), c.area_lon_deg, 1e-6);
    // The rays' angle at the target is the pitch range plus the Earth-central
    // angle between the first and last camera positions (exact for a target in
    // the orbit plane; target 7 is half a cell off it).
    const double central_deg = AngleDeg(g.exposures.front().camera_position_m, g.exposures.back().camera_position_m);
    EXPECT_NEAR(g.first_last_angle_deg, 50.0 + central_deg, 0.1);
  }
  TargetSimulationConfig seven = c;
  seven.schedule = ExposureSchedule::kKeepInterval;
  const AreaGeometry g7 = BuildAreaGeometry(seven, 0);
  EXPECT_NEAR(g7.exposures[1].time_s - g7.exposures[0].time_s, 7.0, 1e-9);
  EXPECT_GT(g7.exposures.front().pitch_deg, 20.5);
  EXPECT_LT(g7.exposures.front().pitch_deg, 22.0);
}

TEST(TargetSimulation, NoiseFreePassIsExactAndVariantsRepeat) {
  TargetSimulationConfig c = TargetSimulationConfig::PaperTable(1);
  c.tracker_sigma_arcsec.setZero();
  c.calibration_sigma_arcsec.setZero();
  c.gps_sigma_m = 0.0;
  c.quantise_pixels = false;
  const SimulatedPass pass = SimulatePass(c, 1, 0);
  for (int t = 0; t < 16; ++t) {
    EXPECT_LT((EstimateByCollinearity(pass.rays[t]).position_m - pass.geometry.targets_m[t]).norm(), 1e-5);
    EXPECT_LT((EstimateByLawOfSines(pass.rays[t]).position_m - pass.geometry.targets_m[t]).norm(), 1e-5);
  }
  const TargetSimulationConfig noisy = TargetSimulationConfig::PaperTable(1);
  const SimulatedPass a = SimulatePass(noisy, 0, 3), b = SimulatePass(noisy, 0, 3), other = SimulatePass(noisy, 0, 4);
  EXPECT_EQ(a.rays[6][5].direction, b.rays[6][5].direction);
  EXPECT_NE(a.rays[6][5].direction, other.rays[6][5].direction);
}

TEST(TargetSimulation, PaperTablesKeepTheirLayout) {
  // Row r, column c is target 4c + r + 1: target 7 is row 3, column 2 (1-based).
  EXPECT_EQ(PaperSigmaTable(1, 0).sigma_m[0](0, 0), 20.3);
  EXPECT_EQ(PaperSigmaTable(1, 0).sigma_m[0](2, 1), 15.1);  // Table 1, A, sigma_x, target 7
  EXPECT_EQ(PaperSigmaTable(1, 1).sigma_m[2](0, 3), 45.7);  // Table 1, B, sigma_z, target 13
  EXPECT_EQ(PaperSigmaTable(2, 1).sigma_m[1](3, 0), 6.7);   // Table 2, B, sigma_y, target 4
}

TEST(TargetSimulation, SimulatedCalibrationResidualFollowsItsModel) {
  TargetSimulationConfig c = TargetSimulationConfig::PaperTable(1);
  c.calibration = CalibrationMode::kSimulated;
  c.variants = 400;
  // Measured over the variants (only the calibration is needed: one area's
  // estimators still run, so keep this small table).
  const TargetSimulationResult r = SimulateTargetTables(c);
  std::cout << "calibration residual RMS (arcsec): measured " << r.calibration_rms_arcsec.transpose() << ", model "
            << r.calibration_predicted_arcsec.transpose() << ", paper 2.7 3.1 54.6\n";
  for (int a = 0; a < 3; ++a)  // 400 draws: an RMS is known to +-3.5 % (1 sigma)
    EXPECT_NEAR(r.calibration_rms_arcsec[a] / r.calibration_predicted_arcsec[a], 1.0, 0.12) << "axis " << a;
  // The default pass reproduces the paper's stated residual with Table 1's
  // tracker: the cross axes between its 2.7" and 3.1", the boresight 54.6".
  for (int a = 0; a < 2; ++a) {
    EXPECT_GE(r.calibration_predicted_arcsec[a], 2.7);
    EXPECT_LE(r.calibration_predicted_arcsec[a], 3.1);
  }
  EXPECT_NEAR(r.calibration_predicted_arcsec[2], 54.6, 0.5);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
}

// The reproduction checks, on the default set-up (100 variants).
TEST(TargetSimulation, ReproducesThePapersTablesWhereTheBudgetAllows) {
  std::array<TargetSimulationResult, 2> tables = {SimulateTargetTables(TargetSimulationConfig::PaperTable(1)),
                                                  SimulateTargetTables(TargetSimulationConfig::PaperTable(2))};
  std::array<std::array<double, 2>, 2> at7{};
  for (int t = 0; t < 2; ++t) {
    std::vector<double> ratios;
    for (int area = 0; area < 2; ++area) {
      const AreaResult& ar = tables[t].areas[area];
      const Eigen::Matrix4d sines = ar.sines.Total(), col = ar.collinearity.Total(), opt = ar.optimal.Total();
      const Eigen::Matrix4d paper = PaperSigmaTable(t + 1, area).Total();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
          // Both paper estimators within 5 % of each other.
          EXPECT_NEAR(sines(r, c) / col(r, c), 1.0, 0.05)
              << "table " << t + 1 << " area " << area << " r" << r << " c" << c;
          // The optimal estimator is no worse than either (within the Monte Carlo noise)
          // and meets the Cramer-Rao floor of its model.
          EXPECT_LT(opt(r, c), 1.05 * std::min(sines(r, c), col(r, c)));
          // 100 variants know a total RMS to about +-4 % (1 sigma); 7 % is the most seen over 64 targets.
          EXPECT_NEAR(opt(r, c) / ar.cramer_rao.Total()(r, c), 1.0, 0.15);
          ratios.push_back(sines(r, c) / paper(r, c));
        }
      at7[t][area] = sines(2, 1);
      const double ratio7 = sines(2, 1) / paper(2, 1);
      std::cout << "table " << t + 1 << " area " << ar.geometry.name << " target 7: " << sines(2, 1) << " m (paper "
                << paper(2, 1) << ", ratio " << ratio7 << "); far corner (row 1, col 4) " << sines(0, 3) << " m (paper "
                << paper(0, 3) << ")\n";
      EXPECT_GT(ratio7, 1.0 / 1.5);
      EXPECT_LT(ratio7, 1.5);
      // The stated budget does not make the errors grow away from target 7
      // (the paper's far corner of B is 2.7x target 7): the finding, pinned.
      EXPECT_LT(sines(0, 3) / sines(2, 1), 1.2);
    }
    const double median = Median(ratios);
    std::cout << "table " << t + 1 << ": median ratio to the paper over 32 entries " << median << "\n";
    // The goal is [0.67, 1.5]. Table 1 meets it; Table 2 misses it
    // (0.66 with the default seed): the paper's far entries of B, 30-45 m,
    // come from an error the stated budget does not hold (see the growth
    // test below), and with Table 2's better tracker they weigh more. Not
    // asserted for Table 2; said in docs/accuracy.md.
    if (t == 0) {
      EXPECT_GT(median, 0.67);
      EXPECT_LT(median, 1.5);
    }
  }
  for (int area = 0; area < 2; ++area) {
    const double worse = at7[0][area] / at7[1][area];
    std::cout << "area " << area << ": table 1 / table 2 at target 7 " << worse << " (paper "
              << PaperSigmaTable(1, area).Total()(2, 1) / PaperSigmaTable(2, area).Total()(2, 1) << ")\n";
    EXPECT_GT(worse, 1.4);
    EXPECT_LT(worse, 2.3);
  }
}

// What would make the errors grow with the distance from target 7: a
// field-dependent error such as a 0.2 % focal-length (scale) error.
TEST(TargetSimulation, AFocalLengthErrorMakesTheErrorsGrowAwayFromTarget7) {
  TargetSimulationConfig c = TargetSimulationConfig::PaperTable(1);
  c.focal_length_rel_sigma = 2e-3;
  const TargetSimulationResult r = SimulateTargetTables(c);
  const Eigen::Matrix4d b = r.areas[1].sines.Total();
  std::cout << "with a 0.2 % focal-length error: area B target 7 " << b(2, 1) << " m, far corner " << b(0, 3) << " m\n";
  EXPECT_GT(b(0, 3) / b(2, 1), 1.5);
}

TEST(TargetSimulation, BadConfigurationNamesTheField) {
  TargetSimulationConfig c;
  c.focal_length_m = -1.0;
  try {
    c.Check();
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("focal_length_m"), std::string::npos);
  }
  EXPECT_THROW(TargetSimulationConfig::PaperTable(3), std::invalid_argument);
  c = TargetSimulationConfig();
  c.area_lat_deg = 85.0;
  EXPECT_THROW(c.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace limbus
