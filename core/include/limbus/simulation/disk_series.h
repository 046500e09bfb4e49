// limbus/simulation/disk_series.h -- a simulated day: one scenario repeated at
// a fixed interval, the attitude, distance and scan scale drifting slowly and
// the Sun moving with the image time (visible images go from lit to unlit), so
// that a batch run can be scored against each image's truth.
#pragma once

#include <optional>
#include <vector>

#include "limbus/geometry/utc_time.h"
#include "limbus/simulation/disk_simulator.h"

namespace limbus {

// Linear drift of the true state per hour of image time from the first image.
struct DayDrift {
  double pitch_arcsec_per_h = 0.0, roll_arcsec_per_h = 0.0, yaw_arcsec_per_h = 0.0;
  double distance_m_per_h = 0.0;
  double scale_epsilon_per_h = 0.0;
};

struct DaySeriesOptions {
  int images = 24;               // 1..1000
  double interval_s = 3600.0;    // (0, 86400] s between image times
  std::optional<UtcTime> start;  // the first image's time; the scenario's when unset
  DayDrift drift;
};

// One scenario per image: time start + k interval, seed scenario seed + k, the
// true state the base's plus drift times the hours since the first image.
// ScenarioError naming the option when a drifted state leaves the simulator's
// admissible range (the scenario's own Check()).
std::vector<DiskScenario> DaySeries(const DiskScenario& base, const DaySeriesOptions& options);

}  // namespace limbus
