// The series' text and axes (no VTK; the series itself is the core's,
// jobs/report_series.h; the charts are in series.cc).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "limbus/common/errors.h"
#include "limbus/io/disk_report.h"
#include "limbus/io/limits.h"
#include "viewer/series.h"

namespace limbus::app {

const char* SeriesLabel(std::size_t k) {
  constexpr const char* kLabels[5] = {"pitch (arcsec)", "roll (arcsec)", "yaw (arcsec)", "altitude (m)",
                                      "scale epsilon - 1 (1e-6)"};
  return kLabels[k];
}
double SeriesShown(std::size_t k, double v) { return k == 4 ? (v - 1.0) * 1e6 : v; }
double SeriesShownSigma(std::size_t k, double s) { return k == 4 ? s * 1e6 : s; }

std::vector<std::string> SeriesTextLines(const SeriesInput& series) {
  std::vector<std::string> lines;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu reports, %s to %s", series.points.size(),
                UtcTime::FromUnixSeconds(series.points.front().unix_s).ToIso8601().c_str(),
                UtcTime::FromUnixSeconds(series.points.back().unix_s).ToIso8601().c_str());
  lines.emplace_back(buf);
  for (std::size_t k = 0; k < 5; ++k) {
    const SeriesMean m = WeightedMean(series, k);
    if (m.n == 0) {
      std::snprintf(buf, sizeof buf, "%s: estimated in no report", SeriesLabel(k));
    } else {
      std::snprintf(buf, sizeof buf, "%s: weighted mean %.6g +- %.2g over %d estimated (spread %.2g)", SeriesLabel(k),
                    SeriesShown(k, m.mean), SeriesShownSigma(k, m.sigma), m.n, SeriesShownSigma(k, m.spread));
    }
    lines.emplace_back(buf);
  }
  for (const auto& n : series.notes) lines.push_back("warning: " + n);
  return lines;
}

}  // namespace limbus::app
