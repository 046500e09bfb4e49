// The orchestrator: runs the stages of SPEC 1.4-1.8 in order and times them.
#include "limbus/disk/disk_pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "disk/pipeline_stages.h"
#include "limbus/common/statistics.h"
#include "limbus/geometry/sun.h"

namespace limbus {

namespace internal {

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

}  // namespace internal

namespace {

using internal::PipelineContext;
using internal::PixelSizeAtLimb_m;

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

// Half-width of the limb band on the auxiliary plane: what (16) admits (the
// centre offset R_c and the radius range) plus the atmosphere's margin and
// 12 px for the edge locator's reach (its profiles look 6 px either side);
// 0 when the band is off.
// Returns (half-width, the range itself: R_c plus the radius range, for the threshold's epsilon).
std::pair<double, double> LimbBandWidths_m(const PipelineContext& ctx, const ReferenceEllipse& ref,
                                           bool even_when_off = false) {
  const DiskPipelineOptions& o = ctx.options;
  if (!o.limb_band && !even_when_off) return {0.0, 0.0};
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
  const double r_o = o.neighbourhood_px * PixelSizeAtLimb_m(ctx, ref);
  if (o.paper_outlier_tests)
    RejectByLocalCircle17(report->points, r_o);
  else
    RejectByLocalShape17(report->points, r_o, ctx.meta.band == Band::kInfrared);
  RejectByFourier18(report->points, o.fourier_terms, o.fourier_passes, !o.paper_outlier_tests);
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

PipelineContext MakeContext(const cv::Mat& image, const ImageMetadata& meta, const DiskPipelineOptions& o,
                            const ImagingGeometry& geometry) {
  return {image, meta, o, geometry, meta.body.Raised(o.limb_height_m), geometry.satellite().position_in_ecef_m};
}

SegmentationOptions SegmentationOptionsFor(const PipelineContext& ctx, const ReferenceEllipse& reference) {
  const DiskPipelineOptions& o = ctx.options;
  const auto [band_half_width_m, limb_range_m] = LimbBandWidths_m(ctx, reference);
  return {o.segmentation_epsilon, o.min_lit_share, band_half_width_m, limb_range_m, o.limb_band_margin_m};
}

// A segment or window wholly inside the disk or in space has no limb to
// measure: said so, rather than "too few edge points". The nominal limb, with
// the band (16) admits about it, must come into the frame.
void CheckLimbInFrame(const PipelineContext& ctx, const ReferenceEllipse& reference) {
  const ImagingGeometry& g = ctx.geometry;
  const double margin_px = LimbBandWidths_m(ctx, reference, true).first / PixelSizeAtLimb_m(ctx, reference);
  for (const auto& x : LimbTangencyPoints(ctx.apparent, ctx.p0, 720)) {
    const auto px = g.sensor().PixelFromViewDirection(g.ecef_from_sensor().transpose() * (x - ctx.p0));
    if (px && px->x() > -margin_px && px->y() > -margin_px && px->x() < ctx.meta.width_px + margin_px &&
        px->y() < ctx.meta.height_px + margin_px)
      return;
  }
  const bool sees_disk = g.GeodeticFromPixel({ctx.meta.width_px / 2.0, ctx.meta.height_px / 2.0}).has_value();
  std::ostringstream msg;
  msg << ctx.meta.source << ": no limb in this image: the nominal limb, with the " << std::lround(margin_px)
      << " px about it that (16) admits, passes nowhere through its " << ctx.meta.width_px << " x "
      << ctx.meta.height_px << " pixels, which "
      << (sees_disk ? "lie inside the disk (a segment or window with no limb)" : "look at space (disk out of frame)");
  throw DiskPipelineError(msg.str());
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
  report.orientation = OrientationOf(meta);
  CheckLimbInFrame(ctx, report.reference);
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
  internal::CorrectionStage(ctx, &report);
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

std::vector<Eigen::Vector2d> DiskReport::KeptAux() const {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points)
    if (p.flag == PointFlag::kKept) out.push_back(p.aux_m);
  return out;
}

}  // namespace limbus
