// limbus/landmarks/shoreline_chips.h -- how far the image's coasts lie from
// where its navigation puts them (issue 41), chip by chip.
//
// The shorelines (GSHHG, read by io/shorelines.h) are projected through the
// image's nominal navigation, resampled every pixel along their length and
// cut into chips: pieces of coast about chip_length_px long (a closed island
// shorter than two chips stays whole). Each chip is fitted, over the pixels
// within band_px of its coast, by a blurred step across the coast moved by a
// 2-D shift s:
//   I(p) = a + b Phi(d(p - s) / sigma_blur),
// d the signed distance to the projected coast (pixels), Phi the normal CDF.
// A coarse search over whole-pixel shifts within search_px, then Levenberg-
// Marquardt in (s, a, b, sigma_blur). Pixels within band_px + 2 of another
// coast (an island off this one, the far side of an estuary) are left out. The shift is "where the image's coast
// is minus where the navigation puts it", in pixels (column, line); its
// information matrix (inverse covariance) comes from the fit's Jacobian and
// residuals, inflated by the residuals' correlation between neighbouring
// pixels. A straight coast determines only the shift across it: its
// information matrix is then nearly rank one, and the solution
// (landmark_solution.h) uses it as it is.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/geometry/image_metadata.h"

namespace limbus {

// One shoreline: GSHHG level 1 is land against sea, 2 lake, 3 island in a
// lake, 4 pond in such an island. Closed when the first and last points are
// the same place.
struct Shoreline {
  std::vector<Eigen::Vector2d> lon_lat_deg;
  int level = 1;
  bool closed = false;
};

struct LandmarkOptions {
  double chip_length_px = 32.0;   // along the coast, [8, 500]
  double search_px = 6.0;         // largest shift looked for in each axis, [1, 50]
  double band_px = 4.0;           // pixels within this of the coast are fitted, [2, 20]
  double min_contrast_snr = 5.0;  // |b| / residual RMS, [0, 1000]: weaker chips are "weak"
  double max_blur_px = 3.0;       // a sharper step is needed, (0.3, 20]: else "blurred"
  // Share of the chip's variance the step explains, [0, 1]: a cloud over the
  // coast, or a coast the image does not show, explains little.
  double min_fit_r2 = 0.5;
  // Visible bands: a chip where the Sun is further than this from the zenith
  // is "night", [0, pi].
  double max_solar_zenith_rad = 85.0 * 3.14159265358979323846 / 180.0;
  // InputError naming the field, its range and the value.
  void Check() const;
};

enum class ChipFlag {
  kAccepted,
  kMasked,        // a pixel of the chip is a fill value (0): space, a mask, a missing line
  kNight,         // visible band, the Sun too low
  kWeakContrast,  // min_contrast_snr
  kBlurred,       // max_blur_px
  kIncoherent,    // min_fit_r2: clouds, or no land-sea step there
  kPeakAtEdge,    // the best shift lies on the search window's edge
  kNotConverged,  // the fit did not settle
  kOutlier,       // accepted, then rejected by the solution's robust fit
  kCrowded,       // under 30 pixels near this coast and no other (archipelagos, estuaries, a coast off the image)
};
std::string ToString(ChipFlag flag);  // "accepted", "masked", "night", "weak", "blurred", ...
inline constexpr int kChipFlagCount = 10;

struct LandmarkChip {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector2d lon_lat_deg = Eigen::Vector2d::Constant(kNaN);  // the chip's middle coast point
  Eigen::Vector2d centre_px = Eigen::Vector2d::Constant(kNaN);    // where the navigation puts it
  Eigen::Vector2d normal_px = Eigen::Vector2d::Constant(kNaN);    // mean unit normal of the coast (left of its run)
  double length_px = 0.0;
  bool island = false;  // a whole closed shoreline
  int level = 1;
  int pixels = 0;  // fitted
  // Observed minus predicted position of the coast, px (column, line), and
  // its information matrix (px^-2).
  Eigen::Vector2d shift_px = Eigen::Vector2d::Constant(kNaN);
  Eigen::Matrix2d information_px = Eigen::Matrix2d::Zero();
  double contrast = kNaN;    // b: the step's height, image units (its sign: which side is brighter)
  double snr = kNaN;         // |b| / residual RMS
  double blur_px = kNaN;     // sigma_blur
  double fit_r2 = kNaN;      // share of the variance explained
  double correlation = 1.0;  // the sigma inflation from correlated residuals (>= 1)
  ChipFlag flag = ChipFlag::kMasked;
  std::vector<Eigen::Vector2d> coast_px;  // the chip's coast as the navigation puts it, 1 px apart
  // The shift the attitude solution predicts here (landmark_solution.h), px;
  // NaN before a solution: the coast through the corrected navigation is
  // coast_px + predicted_shift_px (to first order).
  Eigen::Vector2d predicted_shift_px = Eigen::Vector2d::Constant(kNaN);

  // The shift across and along the coast (across: along normal_px), px, and
  // their 1-sigma; along: NaN sigma when the chip does not determine it
  // (more than the search window).
  double ShiftAcrossPx() const { return shift_px.dot(normal_px); }
  double ShiftAlongPx() const { return shift_px.dot(Eigen::Vector2d(-normal_px.y(), normal_px.x())); }
  double SigmaAcrossPx() const;
  double SigmaAlongPx() const;
};

// The chips of these shorelines in this image, measured. `image`: CV_8U,
// CV_16U or CV_32F, one channel, the size the metadata says (InputError
// otherwise). Shorelines or parts of them outside the image, hidden behind
// the limb or off the sensor are left out; chips whose pixels or search
// window leave the image too.
std::vector<LandmarkChip> MeasureLandmarkChips(const cv::Mat& image, const ImageMetadata& metadata,
                                               const std::vector<Shoreline>& shorelines,
                                               const LandmarkOptions& options = {});

// The longitude/latitude box of the image's Earth pixels, degrees (lon_min,
// lon_max, lat_min, lat_max), sampled every `step_px` and on the borders,
// widened by margin_deg; longitudes may run past 180 (an image across the
// antimeridian). An empty box (min > max) when no pixel sees the Earth.
Eigen::Vector4d GeographicFootprintDeg(const ImageMetadata& metadata, int step_px = 16, double margin_deg = 0.5);

}  // namespace limbus
