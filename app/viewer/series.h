// A day at a glance: the corrections of many disk reports against image time
// (pitch, roll, yaw, altitude, scale epsilon, each with its 1-sigma bar;
// values the data could not determine drawn grey), and the day's weighted
// mean of each, epsilon's as the paper suggests (its scale factor is
// averaged over a day).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "viewer/viewer.h"

namespace limbus::app {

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

// The text lines under the charts: each parameter's mean, sigma, spread and count.
std::vector<std::string> SeriesTextLines(const SeriesInput& series);

// Parameter k's (0-4) axis label, and a value and a sigma as drawn: epsilon as
// (epsilon - 1) x 1e6, so that its axis reads in ppm.
const char* SeriesLabel(std::size_t k);
double SeriesShown(std::size_t k, double value);
double SeriesShownSigma(std::size_t k, double sigma);

int ShowSeries(const SeriesInput& series, const ViewOptions& options);

}  // namespace limbus::app
