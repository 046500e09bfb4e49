// limbus/disk_pipeline.h -- the disk method end to end (SPEC 1.4 to 1.8):
// image + nominal metadata -> segmentation (1.4) -> sub-pixel edge points
// (1.5) -> auxiliary plane (1.3) -> outlier rejection (16)-(18) (1.6) ->
// ellipse (1.7) -> corrections, control points and a geo-referencing
// polynomial (1.8). Every edge point is kept with the rule that rejected it.
//
// Corrections mean "add this to the nominal value to get the true one", the
// same meaning as the simulator's truth (limbus/disk_simulator.h). The paper's
// (24), pitch = atan(Xc / D), ignores that the limb cone is seen obliquely: a
// cone of half-angle theta tilted by alpha cuts the plane through the Earth's
// centre in an ellipse centred at D sin 2alpha / (cos 2theta + cos 2alpha),
// 1 / cos^2 theta = 1.023 times D tan alpha at GEO. limbus inverts that exactly
// (and reports the paper's value beside it). Likewise the altitude: the limb's
// auxiliary-plane semi-axes are a(D) / |S.P0(D)| times the nominal distance to
// the plane; limbus solves for D instead of scaling by 0.5 (a/a_d + b/b_d).
// Signs (conventions.h): positive pitch moves the Earth west (Xc < 0), positive
// roll moves it south (Yc < 0), positive yaw tilts the ellipse by +yaw.
#pragma once

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "limbus/ellipse_fit.h"
#include "limbus/metadata.h"

namespace limbus {

// The method cannot handle this image (no disk, disk out of frame, night, too
// few points). The CLI exits with status 3.
class DiskPipelineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EdgeMode {
  kPaper,           // (2)-(3): bilinear surface of each tetrad, steps of 0.1, at the threshold level
  kMarchingSquares, // level crossings on the tetrads' sides, at the midpoint between space and limb
  // Along each pair within 45 deg of the radius, the summed normalised values
  // of the pair and one pixel each side: the edge of a box-filtered step,
  // exact where linear interpolation errs by up to 0.09 px.
  kArea,
};
std::string ToString(EdgeMode mode);

enum class PointFlag : std::uint8_t {
  kKept = 0,
  kSegmentation = 1,  // the tetrad touches a region that is neither space nor the disk
  kRadius16 = 2,      // outside the admissible radius range (16)
  kLocalCircle17 = 3, // local circle direction or radius is anomalous (17)
  kFourier18 = 4,     // far from the low-order Fourier fit of r(phi) (18)
};
std::string ToString(PointFlag flag);

// Marching squares: one global level, or a level per point halfway between
// the space and disk values 3-5 px either side along the radius (for lit
// limbs whose brightness varies, as in visible bands).
enum class LocalLevel { kNever, kVisibleOnly, kAlways };

struct DiskPipelineOptions {
  EdgeMode edge_mode = EdgeMode::kArea;
  LocalLevel local_level = LocalLevel::kVisibleOnly;
  // With local levels, a point whose local disk-space contrast is below this
  // share of the image's (median limb minus median space) is not a limb point
  // (a terminator, a dim cusp): flagged as segmentation.
  double min_local_contrast = 0.5;
  // Area mode: normalise each window by the limb's brightness profile
  // A + B sqrt(depth), fitted per 10 deg of position angle (see the source).
  bool limb_profile = true;
  FitMethod fit_method = FitMethod::kGeometric;
  // (16): admissible centre offset R_c = D tan(apriori_pointing_rad); radius
  // range [b_ref (1 - dD/D), a_ref (1 + dD/D)] with dD = distance_uncertainty_m.
  double apriori_pointing_rad = 600.0 / 206264.80624709636;  // 10 arcmin
  double distance_uncertainty_m = 50e3;
  // (17): neighbourhood radius r_o, in pixels at the limb (converted to metres).
  // The local circle only tells the limb's curvature from noise when its
  // sagitta r_o^2 / 2R is well above the point noise: at GEO with 0.1 px of
  // noise that needs r_o > ~20 px, hence 40.
  double neighbourhood_px = 40.0;
  // (18): Fourier terms L of r(phi), and how many passes.
  int fourier_terms = 4;
  int fourier_passes = 3;
  // The 3-sigma tests of (17) and (18) about the median with sigma = 1.4826 MAD
  // (true), or, as in the paper, about the mean with the standard deviation,
  // which the outliers themselves inflate (false).
  bool robust_statistics = true;
  // Apparent limb height of the atmosphere: the reference ellipse is computed
  // for the body raised by it (compensates the altitude bias).
  double limb_height_m = 0.0;
  // Segmentation epsilon (share of pixels); <= 0: a 2-pixel band along the model limb.
  double segmentation_epsilon = 0.0;
  double min_coverage_for_tilt_rad = 3.14159265358979323846;
  int polynomial_degree = 1;
  double min_lit_share = 0.03;  // visible images less lit than this are "night"
  int min_points = 100;
};

struct SegmentationSummary {
  double eta_model = 0.0;      // theoretical space share eta_k
  double eta_used = 0.0;       // after the lit-share correction (visible)
  double lit_share_model = 1.0;
  double epsilon = 0.0;
  double b_min = 0.0, b_max = 0.0, threshold = 0.0;  // b_P = (b_min + b_max) / 2
  double space_level = 0.0, limb_level = 0.0;        // medians: space, disk pixels at the limb
  double edge_level = 0.0;                           // b_n used for the edge points
  long long disk_pixels = 0;                         // area of O_d
  long long flagged_pixels = 0;                      // neither O_k nor O_d
};

struct EdgePointRecord {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d aux_m = Eigen::Vector2d::Zero();
  PointFlag flag = PointFlag::kKept;
  double residual_m = 0.0;  // signed distance from the fitted ellipse (> 0 outside)
};

struct Corrections {
  double pitch_arcsec = 0.0, roll_arcsec = 0.0, yaw_arcsec = 0.0, altitude_m = 0.0, scale_epsilon = 1.0;
  // The paper's (24) and scale factor, for comparison.
  double pitch_paper_arcsec = 0.0, roll_paper_arcsec = 0.0, altitude_paper_m = 0.0;
  double centre_shift_px = 0.0;  // |fitted - reference| image centres
};

struct GeoreferencingPolynomial {
  int degree = 1;
  int rank = 0, unknowns = 0;  // points on one conic leave degree >= 2 rank-deficient
  Eigen::MatrixXd coefficients;  // unknowns x 2 (column, line), monomials of normalised (m, n)
  Eigen::Vector2d origin_px = Eigen::Vector2d::Zero();
  double scale_px = 1.0;
  double rms_px = 0.0, max_px = 0.0;
  std::vector<std::pair<int, int>> exponents;  // (i, j) of m^i n^j per row
  Eigen::Vector2d Apply(const Eigen::Vector2d& pixel) const;
};

struct DiskReport {
  SegmentationSummary segmentation;
  std::vector<EdgePointRecord> points;
  std::map<PointFlag, long long> counts;
  EllipseFit fit;
  ReferenceEllipse reference;   // with the limb height
  Ellipse fitted_image_px, reference_image_px;
  Corrections corrections;
  GeoreferencingPolynomial polynomial;
  std::vector<std::pair<std::string, double>> stage_ms;
  std::vector<Eigen::Vector2d> KeptAux() const;
};

// The stages, for tests and tools; RunDiskPipeline calls them in order.
// (16): flags kept points whose radius |(X, Y)| is outside [r_lo, r_hi].
void RejectByRadius16(std::vector<EdgePointRecord>& points, double r_lo_m, double r_hi_m);
// (17): local circle through the neighbours within r_o; 3-sigma on the
// direction cosine G and on the local radius R (robust: median and MAD).
void RejectByLocalCircle17(std::vector<EdgePointRecord>& points, double r_o_m, bool robust = true);
// (18): residuals from an L-term Fourier series of r(phi); 3-sigma, repeated
// up to `passes` times while it rejects anything.
void RejectByFourier18(std::vector<EdgePointRecord>& points, int terms, int passes, bool robust = true);
// (24) and the altitude and scale corrections from an auxiliary-plane ellipse,
// exact for the oblique limb cone (see the header's first paragraph).
Corrections ComputeCorrections(const Ellipse& fitted_aux_m, bool tilt_fixed, const Eigen::Vector3d& satellite_in_ecef_m,
                               const ReferenceEllipse& reference, const BodyEllipsoid& apparent_body);

DiskReport RunDiskPipeline(const cv::Mat& image, const ImageMetadata& metadata, const DiskPipelineOptions& options = {});

// Reads an 8- or 16-bit grey image (colour is converted); InputError otherwise.
cv::Mat ReadGreyImage(const std::filesystem::path& path);

std::string DiskReportToJson(const DiskReport& report, const ImageMetadata& metadata, const DiskPipelineOptions& options,
                             const std::string& image_path, const std::string& points_path = "");
void WritePointsCsv(const DiskReport& report, const std::filesystem::path& path);

}  // namespace limbus
