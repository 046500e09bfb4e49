// limbus/disk/disk_pipeline.h -- the disk method end to end (SPEC 1.4 to 1.8).
//
// image + nominal metadata -> segmentation (1.4, disk/segmentation.h) ->
// sub-pixel edge points (1.5, disk/limb_edge_points.h) -> auxiliary plane
// (1.3, geometry/imaging_geometry.h) -> outlier rules (16)-(18) (1.6,
// disk/outlier_rules.h) -> ellipse (1.7, disk/ellipse_fit.h) -> corrections,
// control points and a geo-referencing polynomial (1.8, disk/corrections.h).
// Every edge point is kept with the rule that rejected it, and each stage's
// time is recorded. The report's files are written and read by io/disk_report.h.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/common/option_range.h"
#include "limbus/conventions.h"
#include "limbus/disk/correction_estimate.h"
#include "limbus/disk/corrections.h"
#include "limbus/disk/ellipse_fit.h"
#include "limbus/disk/limb_edge_points.h"
#include "limbus/disk/outlier_rules.h"
#include "limbus/disk/result_quality.h"
#include "limbus/disk/segmentation.h"
#include "limbus/geometry/image_metadata.h"
#include "limbus/geometry/reference_ellipse.h"

namespace limbus {

// The admissible range of each numeric option of DiskPipelineOptions, as
// DiskPipelineOptions::Check() and the CLI apply them.
namespace disk_option_ranges {
inline constexpr OptionRange kMinLocalContrast{"min_local_contrast", 0.0, 1.0};
inline constexpr OptionRange kAprioriPointing{"apriori_pointing_rad", 0.0, 0.1, true, false, " rad"};
inline constexpr OptionRange kDistanceUncertainty{"distance_uncertainty_m", 0.0, 1e7, false, false, " m"};
inline constexpr OptionRange kNeighbourhood{"neighbourhood_px", 3.0, 1000.0, false, false, " px"};
inline constexpr OptionRange kFourierTerms{"fourier_terms", 1, 20};
inline constexpr OptionRange kFourierPasses{"fourier_passes", 0, 20};
inline constexpr OptionRange kLimbHeight{"limb_height_m", 0.0, 200e3, false, false, " m"};
inline constexpr OptionRange kLimbBandMargin{"limb_band_margin_m", 0.0, 1e6, false, false, " m"};
inline constexpr OptionRange kSegmentationEpsilon{"segmentation_epsilon", 0.0, 0.5, false, true};
inline constexpr OptionRange kMinCoverageForTilt{"min_coverage_for_tilt_rad", 0.0, 2 * kPi, false, false, " rad"};
inline constexpr OptionRange kAprioriYaw{"apriori_yaw_rad", 0.0, 0.1, true, false, " rad"};
inline constexpr OptionRange kScaleEpsilonSigma{"scale_epsilon_sigma", 0.0, 0.1, true, false};
inline constexpr OptionRange kEdgeRadialSigma{"edge_radial_sigma_px", 0.0, 10.0, false, false, " px"};
inline constexpr OptionRange kLimbHeightPriorMean{"limb_height_prior_mean_m", -10e3, 100e3, false, false, " m"};
inline constexpr OptionRange kLimbHeightPriorSigma{"limb_height_prior_sigma_m", 0.0, 100e3, true, false, " m"};
inline constexpr OptionRange kMaxLimbSolarZenith{"max_limb_solar_zenith_rad", 0.0, kPi, false, false, " rad"};
inline constexpr OptionRange kPolynomialDegree{"polynomial_degree", 1, 5};
inline constexpr OptionRange kMinLitShare{"min_lit_share", 0.0, 1.0};
inline constexpr OptionRange kMinPoints{"min_points", 6, 1e7};
}  // namespace disk_option_ranges

// Each numeric option's range is in disk_option_ranges above.
struct DiskPipelineOptions {
  EdgeMode edge_mode = EdgeMode::kArea;
  LocalLevel local_level = LocalLevel::kVisibleOnly;
  // With local levels, a point whose local disk-space contrast is below this
  // share of the image's (median limb minus median space) is not a limb point
  // (a terminator, a dim cusp): flagged as segmentation.
  double min_local_contrast = 0.5;
  // Area mode: normalise each window by the limb's brightness profile
  // A + B sqrt(depth) (RefineAreaEdges).
  bool limb_profile = true;
  FitMethod fit_method = FitMethod::kGeometric;
  // (16): admissible centre offset R_c = D tan(apriori_pointing_rad);
  // radius range [b_ref (1 - dD/D), a_ref (1 + dD/D)] with dD = distance_uncertainty_m.
  double apriori_pointing_rad = RadFromArcsec(600.0);  // 10 arcmin
  double distance_uncertainty_m = 50e3;
  // (17): neighbourhood radius r_o, in pixels at the limb (converted to
  // metres). The local circle only tells the limb's curvature from
  // noise when its sagitta r_o^2 / 2R is well above the point noise: at GEO
  // with 0.1 px of noise that needs r_o > ~20 px, hence 40.
  double neighbourhood_px = 40.0;
  // (18): Fourier terms L of r(phi), and how many passes.
  int fourier_terms = 4;
  int fourier_passes = 3;
  // (17) and (18) as the paper gives them (a local circle; 3 standard
  // deviations about the mean) instead of limbus's (a local quadratic; 3
  // robust sigmas about the median): outlier_rules.h.
  bool paper_outlier_tests = false;
  // Apparent limb height of the atmosphere, m: the reference
  // ellipse and the limb band are computed for the body raised by it. With
  // estimate kAltitude it compensates the altitude's bias (the limb height is
  // held there); with kLimbHeight, above 0, it is the limb height's prior mean
  // unless limb_height_prior_mean_m says otherwise.
  double limb_height_m = 0.0;
  // Segmentation epsilon (share of pixels); 0: a 2-pixel band along the model limb.
  double segmentation_epsilon = 0.0;
  // Segment only the limb band (segmentation.h): the annulus (16) admits, the
  // centre offset R_c and the radius range, widened by limb_band_margin_m for
  // the atmosphere and by the edge locator's reach (12 px); false: the full
  // frame, as the paper does. Either way the report says which was used.
  bool limb_band = true;
  double limb_band_margin_m = 60e3;  // m, on top of the limb height
  // Below this position-angle coverage, rad, the fit holds the tilt (yaw) at 0.
  double min_coverage_for_tilt_rad = kPi;
  // What the disk's size measures (disk/correction_estimate.h): the altitude
  // (the distance is uncertain) or the apparent limb height (the distance is
  // known, as for a rectified product's fixed projection). A masked edge makes
  // the size a nuisance whatever this says.
  SizeParameter estimate = SizeParameter::kAltitude;
  // Priors of the estimate. Pitch and roll: apriori_pointing_rad is their
  // 3-sigma; the altitude: distance_uncertainty_m is its 3-sigma; the yaw:
  // apriori_yaw_rad is its 3-sigma; epsilon: its 1-sigma,
  // 1e-4 by default: the sensor scale drifts slowly (the paper averages it over
  // a day), and 1e-4 is 0.2 px across a 3712 px disk.
  double apriori_yaw_rad = RadFromArcsec(1800.0);  // 0.5 deg
  double scale_epsilon_sigma = 1e-4;
  // The limb height's prior when it is estimated, m; NaN: the band's default
  // (LimbHeightPrior below).
  // The edge locator's radial bias budget, px at the limb; NaN: the
  // band's default (EdgeRadialSigmaPx below).
  double edge_radial_sigma_px = std::numeric_limits<double>::quiet_NaN();
  double limb_height_prior_mean_m = std::numeric_limits<double>::quiet_NaN();
  double limb_height_prior_sigma_m = std::numeric_limits<double>::quiet_NaN();
  // Visible bands: an edge point whose limb has the Sun further than this from
  // the zenith is a twilight point, not used (flagged segmentation).
  double max_limb_solar_zenith_rad = RadFromDeg(75.0);
  int polynomial_degree = 1;
  double min_lit_share = 0.03;  // visible images less lit than this are "night"
  int min_points = 100;         // kept points needed

  // InputError naming the field, its range and the value, for the first field out of range.
  void Check() const;
};

// The default prior of the apparent limb height (mean, sigma), m, by band.
// Infrared: 10 +- 10 km. An 11 um tangent path turns optically thin near the
// tropopause (10-15 km), so the limb's half-radiance level lies there; on the
// real Himawari-8 B11 segment (tests/data/realdata) the limb's tail ends 2-3 px
// (9-14 km) above the ellipsoid limb the header navigation predicts. Visible:
// 10 +- 20 km, a wider prior: the bright limb of scattered sunlight has no
// measurement here.
std::pair<double, double> LimbHeightPrior(Band band);

// The default radial bias budget of the edge locator, px: 0.01 in infrared,
// 0.05 in visible bands, 0.06 on a textured infrared limb. Measured by the
// Monte Carlo (tests/bench/limbus_disk_monte_carlo): the altitude error beyond
// the noise corresponds to a radial bias of 0.006 px on the simulator's
// infrared limb (case a, 30 images) and about 0.05 px on its 80 %-unlit
// visible crescent (case b); rounded up. On a textured infrared limb (land,
// ocean and cloud along it: TexturedLimb) the edges lie outside
// the limb by a share of the texture the per-point levels do not follow: the
// textured case's altitude came out -1.31 km on average (40 images, SD 1.17
// km), a radial bias of 0.057 px at the limb, and the kept points of four
// renders lay -0.05 to +0.07 px from it. A textured visible limb keeps 0.05
// (the textured crescent's altitude error / sigma is 0.82 with it). Real
// limbs have their own (the atmosphere: --estimate limb-height); the
// residuals' correlation inflates the sigmas for what the points show.
double EdgeRadialSigmaPx(Band band, bool textured_limb);

// The pixels RunDiskPipeline reads from an image of this metadata with these
// options when it segments the limb band: the band that (16) admits with the
// edge locator's reach (LimbBandRegion), per line at most two column spans;
// nullopt when it would segment the full frame whatever the pixels. A reader
// may leave every other pixel 0 (ReadOptions::wanted): the result is the same
// (DiskPipeline.PixelsOutsideTheWantedOnesAreNeverRead) unless the band does
// not hold the limb, when segmentation.region says "full frame" (or the
// pipeline fails) and the image must be read whole.
std::optional<std::vector<LineSpans>> PipelineWantedPixels(const ImageMetadata& metadata,
                                                           const DiskPipelineOptions& options);

struct DiskReport {
  SegmentationSummary segmentation;
  std::vector<EdgePointRecord> points;
  std::map<PointFlag, long long> counts;        // every flag, 0 included
  EllipseFit fit;                               // on the auxiliary plane: ellipse in metres
  ReferenceEllipse reference;                   // with the limb height
  Ellipse fitted_image_px, reference_image_px;  // the estimate's limb (priors included) and the reference's
  Ellipse geometric_fit_image_px;               // the fit's: the ellipse the points' residuals measure from
  // The same three limbs as curves: 720 points each through the nominal
  // geometry (the ellipses above are the closest ellipses to them; the scan's
  // projection bends a limb off an ellipse by up to a pixel over a full disk).
  std::vector<Eigen::Vector2d> estimate_limb_px, geometric_fit_limb_px, reference_limb_px;
  Corrections corrections;      // the estimate's values (the fit's are in `fit`, the paper's beside them)
  CorrectionEstimate estimate;  // every correction with its sigma and status
  EdgeClassification edge;      // the physical limb or a provider's mask
  ResultQuality quality;        // !ok: implausible, exit 3 (the report is still written)
  GeoreferencingPolynomial polynomial;
  ImageOrientation orientation;     // of the stored image (the QA view turns a north-down one)
  long long twilight_points = 0;    // visible bands: edge points set aside on a twilight limb
  double limb_texture_share = 0.0;  // LimbEdgePoints::texture_share (area mode with the profile; else 0)
  std::vector<std::pair<std::string, double>> stage_ms;
  std::vector<Eigen::Vector2d> KeptAux() const;
};

// InputError for an image that does not match the metadata; DiskPipelineError
// when the method cannot handle it (see limbus/common/errors.h).
DiskReport RunDiskPipeline(const cv::Mat& image, const ImageMetadata& metadata,
                           const DiskPipelineOptions& options = {});

std::string ToString(LocalLevel level);  // "never", "visible", "always"
std::vector<std::pair<std::string, LocalLevel>> LocalLevelNames();

}  // namespace limbus
