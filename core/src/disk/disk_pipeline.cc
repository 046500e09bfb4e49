// The orchestrator: runs the stages of SPEC 1.4-1.8 in order and times them.
#include "limbus/disk/disk_pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "limbus/common/enum_names.h"
#include "limbus/common/statistics.h"
#include "limbus/geometry/sun.h"

namespace limbus {
namespace {

class StageTimer {
 public:
  explicit StageTimer(std::vector<std::pair<std::string, double>>* out) : out_(out), last_(Clock::now()) {}
  void Mark(const std::string& stage) {
    const auto now = Clock::now();
    out_->emplace_back(stage, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::vector<std::pair<std::string, double>>* out_;
  Clock::time_point last_;
};

constexpr EnumName<LocalLevel> kLocalLevelNames[] = {
    {"visible", LocalLevel::kVisibleOnly}, {"always", LocalLevel::kAlways}, {"never", LocalLevel::kNever}};

void CheckImage(const cv::Mat& image, const ImageMetadata& meta) {
  if (image.empty()) throw InputError("empty image");
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U))
    throw InputError("the disk pipeline needs an 8- or 16-bit single-channel image");
  if (image.cols != meta.width_px || image.rows != meta.height_px) {
    std::ostringstream msg;
    msg << meta.source << ": the image is " << image.cols << " x " << image.rows << " px but the metadata says "
        << meta.width_px << " x " << meta.height_px << " (fields 'image.width_px', 'image.height_px')";
    throw InputError(msg.str());
  }
  // The segmentation works on a 4x subsampled copy: a smaller image leaves it no pixel.
  if (image.cols < 8 || image.rows < 8)
    throw DiskPipelineError(meta.source + ": the image is " + std::to_string(image.cols) + " x " +
                            std::to_string(image.rows) + " px; the disk method needs at least 8 x 8");
}

// What every stage needs: the nominal geometry and the body the limb belongs to.
struct PipelineContext {
  const cv::Mat& image;
  const ImageMetadata& meta;
  const DiskPipelineOptions& options;
  const ImagingGeometry& geometry;
  BodyEllipsoid apparent;  // raised by the limb height
  Eigen::Vector3d p0;      // satellite in ECEF, m
};

// 1.5: the level, the reference centre, the edge points, and (area mode) the profile refinement.
void EdgePointStage(const PipelineContext& ctx, const Segmentation& seg, DiskReport* report) {
  const DiskPipelineOptions& o = ctx.options;
  EdgePointOptions eo;
  eo.mode = o.edge_mode;
  eo.level = o.edge_mode == EdgeMode::kPaper ? seg.summary.threshold
                                             : 0.5 * (seg.summary.space_level + seg.summary.limb_level);
  if (eo.level == std::floor(eo.level)) eo.level += 0.5;  // never an integer (the paper's remark)
  report->segmentation.edge_level = eo.level;
  // The reference disk centre in pixels (the nominal view of the body centre).
  const ImagingGeometry& g = ctx.geometry;
  eo.centre_px =
      g.sensor().PixelFromViewDirection(g.ecef_from_sensor().transpose() * (-ctx.p0)).value_or(seg.disk_centroid_px);
  eo.local_level = o.edge_mode != EdgeMode::kPaper &&
                   (o.local_level == LocalLevel::kAlways ||
                    (o.local_level == LocalLevel::kVisibleOnly && ctx.meta.band == Band::kVisible));
  eo.min_local_contrast = o.min_local_contrast;
  LimbEdgePoints edges = FindLimbEdgePoints(ctx.image, seg, ctx.meta.scans, eo);
  // One profile for the whole limb in infrared (its brightness does not depend
  // on position angle, and per-sector profiles would add noise with a cos 2phi
  // part that the tilt picks up); per 10 deg in visible bands, where it does.
  if (o.edge_mode == EdgeMode::kArea && o.limb_profile)
    RefineAreaEdges(edges, ctx.image, seg, eo.centre_px, ctx.meta.band == Band::kVisible ? 36 : 1);
  report->limb_texture_share = edges.texture_share;
  report->points = std::move(edges.points);
}

// Cosine of the solar zenith angle where the pixel's ray grazes the body (its
// point nearest the body's centre): how the limb there is lit.
double LimbSunCosine(const PipelineContext& ctx, const Eigen::Vector2d& pixel, const Eigen::Vector3d& sun) {
  const Eigen::Vector3d v = ctx.geometry.ViewDirectionInEcef(pixel).normalized();
  const Eigen::Vector3d tangent = ctx.p0 - ctx.p0.dot(v) * v;
  return ctx.apparent.Normal(tangent).normalized().dot(sun);
}

// 1.3: every point to the auxiliary plane; one the model cannot place is a
// segmentation reject. In visible bands a point where the Sun stands lower
// than max_limb_solar_zenith_rad allows is one too: a twilight limb is lit at
// grazing incidence and its edge lies inside the limb by an amount no model
// here knows (the night Himawari B05/B06 segments of tests/data/realdata).
void AuxPlaneStage(const PipelineContext& ctx, DiskReport* report) {
  const bool visible = ctx.meta.band == Band::kVisible;
  const Eigen::Vector3d sun = visible ? SunDirectionInEcef(ctx.meta.utc) : Eigen::Vector3d::Zero();
  const double min_cos = std::cos(ctx.options.max_limb_solar_zenith_rad);
  long long twilight = 0;
  for (auto& p : report->points) {
    const auto q = ctx.geometry.AuxFromPixel(p.pixel);
    if (q) {
      p.aux_m = *q;
    } else {
      p.flag = PointFlag::kSegmentation;
    }
    if (visible && p.flag == PointFlag::kKept && LimbSunCosine(ctx, p.pixel, sun) < min_cos) {
      p.flag = PointFlag::kSegmentation;
      ++twilight;
    }
  }
  report->twilight_points = twilight;
}

// Pixel size at the limb in metres on the plane: spacing of neighbouring pixels' aux points.
double PixelSizeAtLimb_m(const PipelineContext& ctx, const ReferenceEllipse& ref) {
  const ImagingGeometry& g = ctx.geometry;
  const Eigen::Vector3d limb_point = ref.aux_from_ecef.transpose() * Eigen::Vector3d(ref.semi_major_m, 0, 0);
  const Eigen::Vector2d probe = g.sensor()
                                    .PixelFromViewDirection(g.ecef_from_sensor().transpose() * (limb_point - ctx.p0))
                                    .value_or(Eigen::Vector2d(ctx.meta.width_px / 2.0, ctx.meta.height_px / 2.0));
  const auto q0 = g.AuxFromPixel(probe), q1 = g.AuxFromPixel(probe + Eigen::Vector2d(1, 0));
  return (q0 && q1) ? (*q1 - *q0).norm() : 1.0;
}

// Half-width of the limb band on the auxiliary plane: what (16) admits (the
// centre offset R_c and the radius range) plus the atmosphere's margin and
// 12 px for the edge locator's reach (its profiles look 6 px either side);
// 0 when the band is off.
// Returns (half-width, the range itself: R_c plus the radius range, for the threshold's epsilon).
std::pair<double, double> LimbBandWidths_m(const PipelineContext& ctx, const ReferenceEllipse& ref) {
  const DiskPipelineOptions& o = ctx.options;
  if (!o.limb_band) return {0.0, 0.0};
  const double r_c = ref.S().dot(ctx.p0) * std::tan(o.apriori_pointing_rad);
  const double size = ref.semi_major_m * o.distance_uncertainty_m / ctx.p0.norm();
  return {r_c + size + o.limb_band_margin_m + 12.0 * PixelSizeAtLimb_m(ctx, ref), r_c + size};
}

// 1.6: (16), (17), (18), then the counts; DiskPipelineError with too few kept points.
void OutlierStage(const PipelineContext& ctx, DiskReport* report) {
  const DiskPipelineOptions& o = ctx.options;
  const ReferenceEllipse& ref = report->reference;
  const double r_c = ref.S().dot(ctx.p0) * std::tan(o.apriori_pointing_rad);
  const double rel = o.distance_uncertainty_m / ctx.p0.norm();
  const double r_lo = ref.semi_minor_m * (1 - rel) - r_c, r_hi = ref.semi_major_m * (1 + rel) + r_c;
  // Candidates the segmentation rejected are kept for the record only near the limb.
  std::erase_if(report->points, [&](const EdgePointRecord& p) {
    const double r = p.aux_m.norm();
    return p.flag == PointFlag::kSegmentation && (r < r_lo || r > r_hi);
  });
  RejectByRadius16(report->points, r_lo, r_hi);
  RejectByLocalCircle17(report->points, o.neighbourhood_px * PixelSizeAtLimb_m(ctx, ref), o.robust_statistics,
                        ctx.meta.band == Band::kInfrared);
  RejectByFourier18(report->points, o.fourier_terms, o.fourier_passes, o.robust_statistics);
  for (PointFlag f : kAllPointFlags) report->counts[f] = 0;
  for (const auto& p : report->points) ++report->counts[p.flag];
  const long long kept = report->counts[PointFlag::kKept];
  if (kept < o.min_points) {
    std::ostringstream msg;
    msg << ctx.meta.source << ": too few edge points: " << kept << " kept of " << report->points.size()
        << " found (need " << o.min_points << "); is the disk in the frame and lit?";
    if (report->twilight_points > 0)
      msg << " " << report->twilight_points << " points lie on a twilight limb (the Sun more than "
          << DegFromRad(o.max_limb_solar_zenith_rad)
          << " deg from the zenith there): "
          // A lit disk with no usable limb: the Sun stands behind the satellite
          // (near local noon below it), so every limb point is lit at grazing incidence.
          << (report->segmentation.lit_share_model > 0.5
                  ? "the Sun is behind the satellite and lights the whole limb at grazing incidence"
                  : "night");
    throw DiskPipelineError(msg.str());
  }
}

// 1.7: the ellipse on the kept points, and every point's residual from it.
void EllipseStage(const PipelineContext& ctx, DiskReport* report) {
  EllipseFitOptions fo;
  fo.known_axis_ratio = report->reference.AxisRatio();
  fo.min_coverage_for_tilt_rad = ctx.options.min_coverage_for_tilt_rad;
  report->fit = FitEllipse(report->KeptAux(), ctx.options.fit_method, fo);
  if (!report->fit.ok) throw DiskPipelineError(ctx.meta.source + ": the ellipse fit failed: " + report->fit.message);
  std::vector<Eigen::Vector2d> aux;  // SampsonDistances: the ellipse's frame once, not once a point
  aux.reserve(report->points.size());
  for (const auto& p : report->points) aux.push_back(p.aux_m);
  std::vector<double> residual(aux.size());
  SampsonDistances(report->fit.ellipse, aux, residual.data());
  for (std::size_t i = 0; i < aux.size(); ++i) report->points[i].residual_m = residual[i];
}

std::optional<Ellipse> FitImageEllipse(const std::vector<Eigen::Vector2d>& px) {
  const auto c = FitConicAlgebraic(px);
  return c ? EllipseFromConic(*c) : std::nullopt;
}

// The reference limb in pixels (close to, not exactly, an ellipse).
void ReferenceImageEllipse(const PipelineContext& ctx, DiskReport* report) {
  const ImagingGeometry& g = ctx.geometry;
  std::vector<Eigen::Vector2d> ref_px;
  for (const auto& x : LimbTangencyPoints(ctx.apparent, ctx.p0, 720)) {
    const auto px = g.sensor().PixelFromViewDirection(g.ecef_from_sensor().transpose() * (x - ctx.p0));
    if (px) ref_px.push_back(*px);
  }
  if (const auto re = FitImageEllipse(ref_px)) report->reference_image_px = *re;
}

// The estimate's limb in pixels (720 points of its auxiliary-plane ellipse
// through the nominal geometry: on a short arc a fit to the kept pixels alone
// would extrapolate) and its centre's shift from the reference's.
void EstimateImageEllipse(const PipelineContext& ctx, DiskReport* report) {
  std::vector<Eigen::Vector2d> px;
  for (int k = 0; k < 720; ++k)
    if (const auto p = ctx.geometry.PixelFromAux(report->estimate.ellipse_aux_m.PointAt(k * kPi / 360.0)))
      px.push_back(*p);
  if (const auto fe = FitImageEllipse(px)) report->fitted_image_px = *fe;
  report->corrections.centre_shift_px = (report->fitted_image_px.centre - report->reference_image_px.centre).norm();
}

// The priors of the estimate from the options, the band and the edge.
CorrectionPriors PriorsFor(const PipelineContext& ctx, const DiskReport& report) {
  const EdgeType edge = report.edge.edge;
  const DiskPipelineOptions& o = ctx.options;
  CorrectionPriors p;
  p.pointing_sigma_rad = o.apriori_pointing_rad / 3.0;
  p.yaw_sigma_rad = o.apriori_yaw_rad / 3.0;
  p.altitude_sigma_m = std::max(1.0, o.distance_uncertainty_m / 3.0);
  const auto [mean, sigma] = LimbHeightPrior(ctx.meta.band);
  p.limb_height_mean_m = std::isnan(o.limb_height_prior_mean_m) ? mean : o.limb_height_prior_mean_m;
  p.limb_height_sigma_m = std::isnan(o.limb_height_prior_sigma_m) ? sigma : o.limb_height_prior_sigma_m;
  p.epsilon_sigma = o.scale_epsilon_sigma;
  p.fixed_limb_height_m = o.limb_height_m;
  p.size = edge == EdgeType::kMasked ? SizeParameter::kNuisance : o.estimate;
  const double radial_px = std::isnan(o.edge_radial_sigma_px)
                               ? EdgeRadialSigmaPx(ctx.meta.band, TexturedLimb(report.limb_texture_share))
                               : o.edge_radial_sigma_px;
  p.edge_radial_sigma_m = radial_px * PixelSizeAtLimb_m(ctx, ctx.geometry.reference());
  return p;
}

// The texture term of the priors from the kept points' radial contrast
// (EdgePointRecord): its variance along the limb less the pixel noise's (half
// the variance of differences 4 points apart, where the texture is nearly the
// same and the pixels are others), times kEdgePxPerRelativeLevel; runs as
// long as the contrast's own correlation along the limb (StructureRunLength:
// fractal cloud and land are correlated along the limb over all scales, and the
// autocorrelation's first zero saw only the shortest, 81-205 points on textured
// samples where 256-point blocks give 281-474; the textured Monte Carlo's sigmas
// were too small by 1.35-2.0 over 20 images).
void TexturePriors(const PipelineContext& ctx, const DiskReport& report, CorrectionPriors* p) {
  std::vector<std::pair<double, double>> by_angle;
  for (const auto& e : report.points)
    if (e.flag == PointFlag::kKept && std::isfinite(e.radial_contrast))
      by_angle.emplace_back(AngleOrderKey(e.aux_m.y(), e.aux_m.x()), e.radial_contrast);
  if (by_angle.size() < 50) return;
  SortPairs(by_angle);
  std::vector<double> q;
  q.reserve(by_angle.size());
  for (const auto& [angle, contrast] : by_angle) q.push_back(contrast);
  // Lag 4: past the pixels neighbouring points share, within the texture's scale.
  double s_q = 0.0;  // the robust scale of q itself
  const double texture_var = RobustVarianceAboveNoise(q, 4, &s_q);
  // A texture, not the estimate's own sampling noise: on white noise of
  // variance s^2 the statistic scatters about 0 with a standard error of
  // sqrt(5.44 / N) s^2 (a MAD-based variance has 5.44 s^4 / N of variance,
  // efficiency 0.37; the two it differences are correlated 0.5, which leaves
  // one's worth). Below 3 of those the term is left out: on untextured
  // simulated disks 2 of 8 images had 0.019 and 0.027 s^2 (N = 7750, 8131),
  // and runs of 56-68 points of that noise inflated their sigmas up to 2x;
  // textured ones 0.13-0.31 (IR), 0.09-0.64 (visible crescents).
  const double detectable = 3.0 * std::sqrt(5.44 / static_cast<double>(q.size())) * s_q * s_q;
  if (!(texture_var > detectable)) return;
  p->edge_texture_sigma_m =
      kEdgePxPerRelativeLevel * std::sqrt(texture_var) * PixelSizeAtLimb_m(ctx, ctx.geometry.reference());
  p->edge_texture_run_points = StructureRunLength(q, texture_var, s_q * s_q);
}

// The MAP estimate (disk/correction_estimate.h), started from the fit's corrections.
void EstimateStage(const PipelineContext& ctx, DiskReport* report) {
  report->edge = ClassifyEdge(ctx.image, report->points, report->reference_image_px.centre);
  CorrectionPriors priors = PriorsFor(ctx, *report);
  TexturePriors(ctx, *report, &priors);
  const double pixel_m = PixelSizeAtLimb_m(ctx, ctx.geometry.reference());
  for (const auto& p : report->points)
    if (p.flag == PointFlag::kKept)
      priors.edge_profile_errors.push_back({p.profile_sector, p.profile_sigma_px * pixel_m});
  const Corrections& fit = report->corrections;
  Eigen::Matrix<double, 5, 1> start;
  start << RadFromArcsec(fit.pitch_arcsec), RadFromArcsec(fit.roll_arcsec),
      report->fit.tilt_fixed ? 0.0 : RadFromArcsec(fit.yaw_arcsec),
      priors.size == SizeParameter::kLimbHeight ? priors.limb_height_mean_m : 0.0, 1.0;
  if (std::fabs(start[0]) > ctx.options.apriori_pointing_rad || std::fabs(start[1]) > ctx.options.apriori_pointing_rad)
    start[0] = start[1] = 0.0;  // a fit that ran away is no start
  // Where the arc is too short for the fit's tilt (SPEC 1.7) the estimate still
  // frees the yaw and epsilon with their priors (MAP: they stay at the prior
  // where the arc cannot tell them, status prior), since what the arc does say
  // of them sharpens the rest: on the 1/4 IR disk roll 0.81" and altitude
  // 1.10 km RMS against 1.76" and 2.55 km with them held (100 images, the
  // Monte Carlo's case quarter; error/sigma 1.11, 1.02). Not in the visible:
  // the lit crescent's edge has a systematic error the profile model leaves
  // (case b: pitch bias 1.1"), which a free epsilon takes for an aspect change
  // (pitch error/sigma 1.46 free, 1.03 held).
  const bool hold_shape = report->fit.tilt_fixed && ctx.meta.band == Band::kVisible;
  report->estimate = EstimateCorrections(report->KeptAux(), priors, ctx.meta.body, ctx.p0, start, hold_shape);
  if (!report->estimate.ok)
    throw DiskPipelineError(ctx.meta.source + ": the estimate failed: " + report->estimate.message);
  const auto& v = report->estimate.value;
  report->corrections.pitch_arcsec = v[0];
  report->corrections.roll_arcsec = v[1];
  report->corrections.yaw_arcsec = v[2];
  report->corrections.altitude_m = v[3];
  report->corrections.scale_epsilon = v[4];
}

// The checks of an implausible result (ResultQuality): outside the ranges (16)
// admits, a size no atmosphere gives, edge points that do not lie on an ellipse.
void QualityStage(const PipelineContext& ctx, DiskReport* report) {
  const DiskPipelineOptions& o = ctx.options;
  const CorrectionEstimate& e = report->estimate;
  ResultQuality& q = report->quality;
  char buf[400];
  const double pointing = ArcsecFromRad(o.apriori_pointing_rad);
  for (int k = 0; k < 2; ++k)
    if (std::fabs(e.value[static_cast<size_t>(k)]) > pointing) {
      std::snprintf(buf, sizeof buf, "%s %.1f\" is outside the a-priori pointing range +-%.1f\" (16)",
                    k == 0 ? "pitch" : "roll", e.value[static_cast<size_t>(k)], pointing);
      q.errors.emplace_back(buf);
    }
  if (e.status[3] == ParameterStatus::kEstimated && std::fabs(e.value[3]) > o.distance_uncertainty_m) {
    std::snprintf(buf, sizeof buf, "altitude %.0f m is outside the a-priori distance range +-%.0f m (16)", e.value[3],
                  o.distance_uncertainty_m);
    q.errors.emplace_back(buf);
  }
  if (e.status[5] == ParameterStatus::kEstimated && (e.value[5] < -5e3 || e.value[5] > 60e3)) {
    std::snprintf(buf, sizeof buf, "limb height %.1f km is no atmosphere's (expected -5 to 60 km)", e.value[5] / 1e3);
    q.errors.emplace_back(buf);
  }
  const double pixel_m = PixelSizeAtLimb_m(ctx, report->reference);
  if (e.rms_residual_m > pixel_m) {
    std::snprintf(buf, sizeof buf,
                  "the edge points scatter %.2f px (rms) about the estimate, more than 1 px: the edge is not the "
                  "limb ellipse the method fits",
                  e.rms_residual_m / pixel_m);
    q.errors.emplace_back(buf);
  }
  // The priors against the data: the chi-square the priors add to the free
  // fit's, with the free fit's residual as the noise and N_eff points, against
  // chi-square with 5 degrees of freedom at p = 0.001 (20.5).
  const double fit_rms = std::max(report->fit.rms_residual, 1e-3);
  const double added_chi2 =
      e.effective_points * (e.rms_residual_m * e.rms_residual_m - fit_rms * fit_rms) / (fit_rms * fit_rms);
  if (added_chi2 > 20.5) {
    std::snprintf(buf, sizeof buf,
                  "the priors and the data disagree (chi-square %.1f > 20.5 for 5 parameters, p < 0.001): rms %.0f m "
                  "about the estimate, %.0f m about the free ellipse fit, %.0f independent points",
                  added_chi2, e.rms_residual_m, report->fit.rms_residual, e.effective_points);
    q.errors.emplace_back(buf);
  }
  if (e.effective_points < 0.05 * static_cast<double>(e.points)) {
    std::snprintf(buf, sizeof buf,
                  "residuals correlated along the limb: %lld points count as %.0f independent ones (sigmas "
                  "inflated by %.1f)",
                  e.points, e.effective_points, std::sqrt(static_cast<double>(e.points) / e.effective_points));
    q.warnings.emplace_back(buf);
  }
  if (report->edge.edge == EdgeType::kMasked) {
    std::snprintf(buf, sizeof buf,
                  "edge: masked (%.0f %% of the points step from the fill value within 1 px): a provider's mask is "
                  "drawn on the image grid, not on the Earth, so it measures neither the attitude nor the distance; "
                  "the corrections are their priors and no geo-referencing polynomial is fitted. The mask's centre "
                  "lies %.2f\" +- %.2f\" (pitch), %.2f\" +- %.2f\" (roll) from the navigated disk centre",
                  100.0 * report->edge.masked_share, e.mask_centre_arcsec.x(), e.mask_centre_sigma_arcsec.x(),
                  e.mask_centre_arcsec.y(), e.mask_centre_sigma_arcsec.y());
    q.warnings.emplace_back(buf);
  }
  q.ok = q.errors.empty();
}

// 1.8: the fit's corrections (the start, and the paper's values), the
// estimate with priors, control points (22) from the estimate's ellipse and
// the geo-referencing polynomial (observed pixel -> the pixel its twin on the
// reference ellipse has in the nominal geometry), then the quality checks.
void CorrectionStage(const PipelineContext& ctx, DiskReport* report) {
  const ImagingGeometry& g = ctx.geometry;
  report->corrections =
      ComputeCorrections(report->fit.ellipse, report->fit.tilt_fixed, ctx.p0, report->reference, ctx.apparent);
  ReferenceImageEllipse(ctx, report);
  EstimateStage(ctx, report);
  EstimateImageEllipse(ctx, report);
  const Ellipse& e = report->estimate.ellipse_aux_m;
  // The twins go to the limb of the body the estimate's limb belongs to: raised
  // by the estimated limb height when that is what the size measured.
  const double h = report->estimate.size == SizeParameter::kLimbHeight ? report->estimate.value[5] : 0.0;
  const ReferenceEllipse twin_ref =
      h == 0.0 ? report->reference
               : ReferenceEllipse::Compute(BodyEllipsoid(ctx.meta.body.equatorial_radius_m() + h,
                                                         ctx.meta.body.polar_radius_m() + h, ctx.meta.body.name()),
                                           ctx.p0);
  const TwinOnReference twins(e, twin_ref);
  std::vector<Eigen::Vector2d> from, to;
  for (const auto& p : report->points) {
    if (p.flag != PointFlag::kKept || report->estimate.mask_centre_measured) continue;  // a mask is no limb
    const auto twin_px = g.PixelFromAux(twins(p.aux_m));
    if (!twin_px) continue;
    from.push_back(p.pixel);
    to.push_back(*twin_px);
  }
  report->polynomial = FitGeoreferencingPolynomial(from, to, ctx.options.polynomial_degree);
  QualityStage(ctx, report);
}

PipelineContext MakeContext(const cv::Mat& image, const ImageMetadata& meta, const DiskPipelineOptions& o,
                            const ImagingGeometry& geometry) {
  const double h = o.limb_height_m;
  return {image,
          meta,
          o,
          geometry,
          BodyEllipsoid(meta.body.equatorial_radius_m() + h, meta.body.polar_radius_m() + h,
                        meta.body.name() + (h > 0 ? "+limb" : "")),
          geometry.satellite().position_in_ecef_m};
}

SegmentationOptions SegmentationOptionsFor(const PipelineContext& ctx, const ReferenceEllipse& reference) {
  const DiskPipelineOptions& o = ctx.options;
  const auto [band_half_width_m, limb_range_m] = LimbBandWidths_m(ctx, reference);
  return {o.segmentation_epsilon, o.min_lit_share, band_half_width_m, limb_range_m, o.limb_band_margin_m};
}

}  // namespace

DiskReport RunDiskPipeline(const cv::Mat& image, const ImageMetadata& meta, const DiskPipelineOptions& o) {
  o.Check();
  CheckImage(image, meta);
  DiskReport report;
  StageTimer timer(&report.stage_ms);
  const ImagingGeometry geometry = meta.Geometry();
  const PipelineContext ctx = MakeContext(image, meta, o, geometry);
  report.reference = ReferenceEllipse::Compute(ctx.apparent, ctx.p0);
  const Segmentation seg =
      SegmentDiskAndSpace(image, meta, ctx.geometry, ctx.apparent, SegmentationOptionsFor(ctx, report.reference));
  report.segmentation = seg.summary;
  timer.Mark("segmentation");
  EdgePointStage(ctx, seg, &report);
  timer.Mark("edge_points");
  AuxPlaneStage(ctx, &report);
  timer.Mark("aux_plane");
  OutlierStage(ctx, &report);
  timer.Mark("outliers");
  EllipseStage(ctx, &report);
  timer.Mark("ellipse_fit");
  CorrectionStage(ctx, &report);
  timer.Mark("corrections");
  return report;
}

std::optional<std::vector<LineSpans>> PipelineWantedPixels(const ImageMetadata& meta, const DiskPipelineOptions& o) {
  o.Check();
  const ImagingGeometry geometry = meta.Geometry();
  const cv::Mat no_image;
  const PipelineContext ctx = MakeContext(no_image, meta, o, geometry);
  const ReferenceEllipse reference = ReferenceEllipse::Compute(ctx.apparent, ctx.p0);
  const auto region = LimbBandRegion(meta, geometry, ctx.apparent, SegmentationOptionsFor(ctx, reference));
  if (!region) return std::nullopt;
  std::vector<LineSpans> out(static_cast<std::size_t>(region->height()));
  for (int n = 0; n < region->height(); ++n) {
    LineSpans& line = out[static_cast<std::size_t>(n)];
    line.count = region->SpanCount(n);
    for (int k = 0; k < line.count; ++k)
      line.spans[static_cast<std::size_t>(k)] = {region->SpanAt(n, k).begin, region->SpanAt(n, k).end};
  }
  return out;
}

double EdgeRadialSigmaPx(Band band, bool textured_limb) {
  if (band != Band::kInfrared) return 0.05;
  return textured_limb ? 0.06 : 0.01;
}

std::pair<double, double> LimbHeightPrior(Band band) {
  return band == Band::kInfrared ? std::pair{10e3, 10e3} : std::pair{10e3, 20e3};
}

std::vector<Eigen::Vector2d> DiskReport::KeptAux() const {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points)
    if (p.flag == PointFlag::kKept) out.push_back(p.aux_m);
  return out;
}

void DiskPipelineOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& expected, double value) {
    std::ostringstream msg;
    msg << "disk pipeline option '" << field << "': expected " << expected << ", got " << value;
    throw InputError(msg.str());
  };
  auto in = [&](const char* field, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream range;
      range << "a number in [" << lo << ", " << hi << "]" << unit;
      fail(field, range.str(), v);
    }
  };
  in("min_local_contrast", min_local_contrast, 0.0, 1.0, "");
  if (!(apriori_pointing_rad > 0.0 && apriori_pointing_rad <= 0.1))
    fail("apriori_pointing_rad", "a number in (0, 0.1] rad", apriori_pointing_rad);
  in("distance_uncertainty_m", distance_uncertainty_m, 0.0, 1e7, " m");
  in("neighbourhood_px", neighbourhood_px, 3.0, 1000.0, " px");
  in("fourier_terms", fourier_terms, 1, 20, "");
  in("fourier_passes", fourier_passes, 0, 20, "");
  in("limb_height_m", limb_height_m, 0.0, 200e3, " m");
  in("limb_band_margin_m", limb_band_margin_m, 0.0, 1e6, " m");
  if (!(segmentation_epsilon >= 0.0 && segmentation_epsilon < 0.5))
    fail("segmentation_epsilon", "a share in [0, 0.5)", segmentation_epsilon);
  in("min_coverage_for_tilt_rad", min_coverage_for_tilt_rad, 0.0, 2 * kPi, " rad");
  if (!(apriori_yaw_rad > 0.0 && apriori_yaw_rad <= 0.1))
    fail("apriori_yaw_rad", "a number in (0, 0.1] rad", apriori_yaw_rad);
  if (!(scale_epsilon_sigma > 0.0 && scale_epsilon_sigma <= 0.1))
    fail("scale_epsilon_sigma", "a number in (0, 0.1]", scale_epsilon_sigma);
  if (!std::isnan(edge_radial_sigma_px)) in("edge_radial_sigma_px", edge_radial_sigma_px, 0.0, 10.0, " px");
  if (!std::isnan(limb_height_prior_mean_m))
    in("limb_height_prior_mean_m", limb_height_prior_mean_m, -10e3, 100e3, " m");
  if (!std::isnan(limb_height_prior_sigma_m) &&
      !(limb_height_prior_sigma_m > 0.0 && limb_height_prior_sigma_m <= 100e3))
    fail("limb_height_prior_sigma_m", "a number in (0, 100000] m", limb_height_prior_sigma_m);
  if (estimate == SizeParameter::kNuisance) fail("estimate", "altitude or limb-height", 0);
  in("max_limb_solar_zenith_rad", max_limb_solar_zenith_rad, 0.0, kPi, " rad");
  in("polynomial_degree", polynomial_degree, 1, 5, "");
  in("min_lit_share", min_lit_share, 0.0, 1.0, "");
  in("min_points", min_points, 6, 1e7, "");
}

std::string ToString(LocalLevel level) { return NameOf(kLocalLevelNames, level); }
std::vector<std::pair<std::string, LocalLevel>> LocalLevelNames() { return NamesOf(kLocalLevelNames); }

}  // namespace limbus
