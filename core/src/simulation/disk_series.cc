#include "limbus/simulation/disk_series.h"

#include <sstream>

#include "limbus/common/errors.h"
#include "limbus/conventions.h"

namespace limbus {

std::vector<DiskScenario> DaySeries(const DiskScenario& base, const DaySeriesOptions& o) {
  if (!(o.images >= 1 && o.images <= 1000))
    throw ScenarioError("day series: images: expected 1..1000, got " + std::to_string(o.images));
  if (!(o.interval_s > 0.0 && o.interval_s <= 86400.0)) {
    std::ostringstream msg;
    msg << "day series: interval: expected (0, 86400] s, got " << o.interval_s;
    throw ScenarioError(msg.str());
  }
  const double start_s = (o.start ? *o.start : base.nominal.utc).UnixSeconds();
  std::vector<DiskScenario> out;
  out.reserve(static_cast<size_t>(o.images));
  for (int k = 0; k < o.images; ++k) {
    DiskScenario s = base;
    const double hours = k * o.interval_s / 3600.0;
    s.nominal.utc = UtcTime::FromUnixSeconds(start_s + k * o.interval_s);
    s.seed = base.seed + static_cast<std::uint64_t>(k);
    s.truth.attitude_error.pitch_rad += RadFromArcsec(o.drift.pitch_arcsec_per_h * hours);
    s.truth.attitude_error.roll_rad += RadFromArcsec(o.drift.roll_arcsec_per_h * hours);
    s.truth.attitude_error.yaw_rad += RadFromArcsec(o.drift.yaw_arcsec_per_h * hours);
    s.truth.distance_error_m += o.drift.distance_m_per_h * hours;
    s.truth.scale_epsilon += o.drift.scale_epsilon_per_h * hours;
    s.source = base.source + " (day image " + std::to_string(k + 1) + " of " + std::to_string(o.images) + ")";
    try {
      s.Check();
    } catch (const ScenarioError& e) {
      throw ScenarioError("day series: image " + std::to_string(k + 1) + " after " + std::to_string(hours) +
                          " h of drift: " + e.what());
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace limbus
