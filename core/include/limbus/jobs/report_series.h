// limbus/jobs/report_series.h -- the corrections of many disk reports as a
// series in image time (a day's images, a batch's), and each correction's
// inverse-variance mean: what `limbus batch` summarises and `limbus view`
// charts.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace limbus {

struct SeriesPoint {
  std::string report;
  double unix_s = 0.0;
  // In kCorrectionNames order: pitch, roll, yaw (arcsec), altitude (m), epsilon, limb height (m).
  std::array<double, 6> value{}, sigma{};
  std::array<std::string, 6> status{};
};

struct SeriesInput {
  std::vector<SeriesPoint> points;  // in time order
  std::vector<std::string> notes;   // reports left out and why
};

// Reports given as files or folders (every *.json in them that is a disk
// report). A report without an image time, or not a disk report, is left out
// with a note; InputError when none is left.
SeriesInput SeriesFromReports(const std::vector<std::string>& paths);

// Inverse-variance mean of parameter k over the reports where it was
// estimated, its 1-sigma, and the spread (RMS about the mean) to compare with
// it; n = 0 when none was estimated.
struct SeriesMean {
  double mean = 0.0, sigma = 0.0, spread = 0.0;
  int n = 0;
};
SeriesMean WeightedMean(const SeriesInput& series, std::size_t k);

}  // namespace limbus
