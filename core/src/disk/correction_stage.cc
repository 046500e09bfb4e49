// SPEC 1.8 of the disk pipeline: the corrections from the fit, the MAP
// estimate with its priors, control points (22) and the geo-referencing
// polynomial, and the checks of an implausible result.
#include <cmath>
#include <cstdio>

#include "disk/pipeline_stages.h"
#include "limbus/common/statistics.h"

namespace limbus {
namespace internal {
namespace {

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
  report->reference_limb_px = std::move(ref_px);
}

// An auxiliary-plane ellipse in pixels: 720 of its points through the
// nominal geometry, fitted with an ellipse (on a short arc a fit to the kept
// pixels alone would extrapolate).
std::optional<Ellipse> ImageEllipseOfAux(const PipelineContext& ctx, const Ellipse& aux_m,
                                         std::vector<Eigen::Vector2d>* curve) {
  std::vector<Eigen::Vector2d>& px = *curve;
  px.clear();
  for (int k = 0; k < 720; ++k)
    if (const auto p = ctx.geometry.PixelFromAux(aux_m.PointAt(k * kPi / 360.0))) px.push_back(*p);
  return FitImageEllipse(px);
}

// The estimate's limb and the geometric fit's in pixels, and the estimate's
// centre's shift from the reference's.
void EstimateImageEllipse(const PipelineContext& ctx, DiskReport* report) {
  if (const auto fe = ImageEllipseOfAux(ctx, report->estimate.ellipse_aux_m, &report->estimate_limb_px))
    report->fitted_image_px = *fe;
  if (const auto ge = ImageEllipseOfAux(ctx, report->fit.ellipse, &report->geometric_fit_limb_px))
    report->geometric_fit_image_px = *ge;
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
  // Where the size measures the limb height, a compensation given for it
  // (limb_height_m) is what the analyst expects it to be: the prior's mean.
  const double given_mean = !std::isnan(o.limb_height_prior_mean_m) ? o.limb_height_prior_mean_m
                            : o.estimate == SizeParameter::kLimbHeight && o.limb_height_m > 0.0 ? o.limb_height_m
                                                                                                : mean;
  p.limb_height_mean_m = given_mean;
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

}  // namespace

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
      h == 0.0 ? report->reference : ReferenceEllipse::Compute(ctx.meta.body.Raised(h), ctx.p0);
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

}  // namespace internal

double EdgeRadialSigmaPx(Band band, bool textured_limb) {
  if (band != Band::kInfrared) return 0.05;
  return textured_limb ? 0.06 : 0.01;
}

std::pair<double, double> LimbHeightPrior(Band band) {
  return band == Band::kInfrared ? std::pair{10e3, 10e3} : std::pair{10e3, 20e3};
}

}  // namespace limbus
