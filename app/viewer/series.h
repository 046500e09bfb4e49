// A day at a glance: the corrections of many disk reports against image time
// (pitch, roll, yaw, altitude, scale epsilon, each with its 1-sigma bar;
// values the data could not determine drawn grey), and the day's weighted
// mean of each, epsilon's as the paper suggests (its scale factor is
// averaged over a day).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "limbus/jobs/report_series.h"
#include "viewer/viewer.h"

namespace limbus::app {

using limbus::SeriesFromReports;
using limbus::SeriesInput;
using limbus::SeriesMean;
using limbus::SeriesPoint;
using limbus::WeightedMean;

// The text lines under the charts: each parameter's mean, sigma, spread and count.
std::vector<std::string> SeriesTextLines(const SeriesInput& series);

// Parameter k's (0-4) axis label, and a value and a sigma as drawn: epsilon as
// (epsilon - 1) x 1e6, so that its axis reads in ppm.
const char* SeriesLabel(std::size_t k);
double SeriesShown(std::size_t k, double value);
double SeriesShownSigma(std::size_t k, double sigma);

int ShowSeries(const SeriesInput& series, const ViewOptions& options);

}  // namespace limbus::app
