#include "limbus/disk/segmentation.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "kernels/prefetch.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/geometry/reference_ellipse.h"
#include "limbus/geometry/sun.h"

namespace limbus {

// ---- PixelRegion -------------------------------------------------------------

PixelRegion PixelRegion::FullFrame(int width, int height) {
  PixelRegion r;
  r.width_ = width, r.height_ = height, r.full_frame_ = true;
  r.lines_.assign(static_cast<std::size_t>(height), Line{0, width - 1, 0, -1});
  r.BuildSpans();
  return r;
}

PixelRegion PixelRegion::Band(int width, int height, std::vector<Line> lines) {
  PixelRegion r;
  r.width_ = width, r.height_ = height, r.full_frame_ = false;
  r.lines_ = std::move(lines);
  r.lines_.resize(static_cast<std::size_t>(height));
  r.BuildSpans();
  return r;
}

void PixelRegion::BuildSpans() {
  spans_.assign(static_cast<std::size_t>(height_), {});
  span_count_.assign(static_cast<std::size_t>(height_), 0);
  std::size_t offset = 0;
  for (int n = 0; n < height_; ++n) {
    const Line& l = lines_[static_cast<std::size_t>(n)];
    const int lo = std::max(0, l.outer_lo), hi = std::min(width_ - 1, l.outer_hi);
    auto add = [&](int a, int b) {  // inclusive [a, b]
      if (b < a) return;
      auto& count = span_count_[static_cast<std::size_t>(n)];
      spans_[static_cast<std::size_t>(n)][count] = {a, b + 1, offset};
      offset += static_cast<std::size_t>(b - a + 1);
      ++count;
    };
    if (l.inner_hi < l.inner_lo || l.inner_hi < lo || l.inner_lo > hi) {
      add(lo, hi);
    } else {
      add(lo, std::min(hi, l.inner_lo - 1));
      add(std::max(lo, l.inner_hi + 1), hi);
    }
  }
  size_ = offset;
}

bool PixelRegion::BeyondOuter(int m, int n) const {
  if (m < 0 || n < 0 || m >= width_ || n >= height_ || Index(m, n) >= 0) return false;
  const Line& l = lines_[static_cast<std::size_t>(n)];
  return m < l.outer_lo || m > l.outer_hi;
}

bool PixelRegion::WithinInner(int m, int n) const {
  if (m < 0 || n < 0 || m >= width_ || n >= height_ || Index(m, n) >= 0) return false;
  const Line& l = lines_[static_cast<std::size_t>(n)];
  return m >= l.inner_lo && m <= l.inner_hi;
}

namespace {

// ---- the model: space share, lit share, epsilon ----------------------------------

// The disk-wide lit share and eta_k of the full frame from the nominal geometry,
// sampled on a grid of `step` px.
void ModelFullFrame(const ImageMetadata& meta, const ImagingGeometry& geometry, const BodyEllipsoid& apparent, int step,
                    double* eta, double* lit_share) {
  const int w = meta.width_px, h = meta.height_px;
  const Eigen::Vector3d p0 = geometry.satellite().position_in_ecef_m;
  const Eigen::Vector3d sun = SunDirectionInEcef(meta.utc);
  long long samples = 0, hits = 0, lit = 0;
  for (int n = step / 2; n < h; n += step) {
    for (int m = step / 2; m < w; m += step) {
      ++samples;
      const Eigen::Vector3d d = geometry.ViewDirectionInEcef(Eigen::Vector2d(m, n));
      const auto l = apparent.IntersectRay(p0, d);
      if (!l) continue;
      ++hits;
      if (meta.band == Band::kVisible && apparent.Normal(p0 + *l * d).dot(sun) > 0.0) ++lit;
    }
  }
  if (hits == 0)
    throw DiskPipelineError(meta.source + ": the model puts no part of the disk in this image (disk out of frame)");
  *eta = 1.0 - static_cast<double>(hits) / static_cast<double>(samples);
  *lit_share = meta.band == Band::kVisible ? static_cast<double>(lit) / static_cast<double>(hits) : 1.0;
}

void CheckNight(const ImageMetadata& meta, const SegmentationOptions& o, double lit_share) {
  if (meta.band == Band::kVisible && lit_share < o.min_lit_share) {
    std::ostringstream msg;
    msg << meta.source << ": night image: only " << std::setprecision(3) << 100 * lit_share
        << " % of the visible disk is lit at " << meta.utc.ToIso8601() << " (need " << 100 * o.min_lit_share << " %)";
    throw DiskPipelineError(msg.str());
  }
}

// The paper's frame: eta_k, the lit share and epsilon from the nominal geometry.
void ModelSpaceShare(const ImageMetadata& meta, const ImagingGeometry& geometry, const BodyEllipsoid& apparent,
                     const SegmentationOptions& o, SegmentationSummary* s) {
  const int w = meta.width_px, h = meta.height_px;
  ModelFullFrame(meta, geometry, apparent, std::max(1, std::min(w, h) / 512), &s->eta_model, &s->lit_share_model);
  CheckNight(meta, o, s->lit_share_model);
  s->eta_used = 1.0 - (1.0 - s->eta_model) * s->lit_share_model;
  const double disk_px = (1.0 - s->eta_model) * w * h;
  const double radius_px = std::sqrt(disk_px / kPi);
  s->epsilon = o.epsilon > 0 ? o.epsilon : 2.0 * 2 * kPi * radius_px / (static_cast<double>(w) * h);
}

// ---- the limb band -----------------------------------------------------------

// The cosine and sine of the polygons' vertex angles 2 pi k / vertices (the
// same for each of LimbBand's five polygons).
std::vector<Eigen::Vector2d> VertexDirections(int vertices) {
  std::vector<Eigen::Vector2d> out(static_cast<std::size_t>(vertices));
  for (int k = 0; k < vertices; ++k) {
    const double t = 2 * kPi * k / vertices;
    out[static_cast<std::size_t>(k)] = {std::cos(t), std::sin(t)};
  }
  return out;
}

// The nominal limb ellipse of the auxiliary plane grown by `offset_m` on both
// axes, through the nominal geometry into pixels, at the vertex directions;
// nullopt if a vertex has no pixel.
std::optional<std::vector<Eigen::Vector2d>> LimbPolygon(const ImagingGeometry& g, const ReferenceEllipse& ref,
                                                        double offset_m,
                                                        const std::vector<Eigen::Vector2d>& directions) {
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(directions.size());
  for (const Eigen::Vector2d& cs : directions) {
    const auto px = g.PixelFromAux({(ref.semi_major_m + offset_m) * cs.x(), (ref.semi_minor_m + offset_m) * cs.y()});
    if (!px || !px->allFinite()) return std::nullopt;
    poly.push_back(*px);
  }
  return poly;
}

// Per image line, the columns whose centres a closed convex polygon covers
// ([lo, hi], hi < lo when none).
std::vector<std::pair<int, int>> ScanPolygon(const std::vector<Eigen::Vector2d>& poly, int height) {
  std::vector<double> lo(static_cast<std::size_t>(height), std::numeric_limits<double>::infinity()),
      hi(static_cast<std::size_t>(height), -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    const double y0 = std::min(p.y(), q.y()), y1 = std::max(p.y(), q.y());
    const int n0 = std::max(0, static_cast<int>(std::ceil(y0))),
              n1 = std::min(height - 1, static_cast<int>(std::floor(y1)));
    for (int n = n0; n <= n1; ++n) {
      const double x = q.y() == p.y() ? p.x() : p.x() + (n - p.y()) / (q.y() - p.y()) * (q.x() - p.x());
      auto& l = lo[static_cast<std::size_t>(n)];
      auto& u = hi[static_cast<std::size_t>(n)];
      l = std::min({l, x, q.y() == p.y() ? q.x() : x});
      u = std::max({u, x, q.y() == p.y() ? q.x() : x});
    }
  }
  std::vector<std::pair<int, int>> out(static_cast<std::size_t>(height), {0, -1});
  for (std::size_t n = 0; n < out.size(); ++n) {
    if (!(hi[n] >= lo[n])) continue;
    const double a = std::max(-1.0, std::ceil(lo[n])), b = std::min(4.0e6, std::floor(hi[n]));
    out[n] = {static_cast<int>(a), static_cast<int>(b)};
  }
  return out;
}

struct BandGeometry {
  PixelRegion region;
  std::vector<std::pair<int, int>> model;  // per line: columns inside the model limb
  double half_width_px = 0.0;
  double limb_length_px = 0.0;  // of the model limb inside the frame
  // Per line: columns inside the limb moved in by (16)'s range (surely disk),
  // and inside the limb moved out by the range and the atmosphere margin
  // (outside them surely space); empty when the polygons cannot be drawn.
  std::vector<std::pair<int, int>> sure_disk, not_sure_space;
};

// The band, or nullopt with `why` when it cannot be drawn.
std::optional<BandGeometry> LimbBand(const ImageMetadata& meta, const ImagingGeometry& g, const BodyEllipsoid& apparent,
                                     const SegmentationOptions& opt, std::string* why) {
  const double half_width_m = opt.band_half_width_m;
  constexpr int kVertices = 1024;  // about 11 px apart on a SEVIRI disk: 0.01 px of chord error
  const ReferenceEllipse ref = ReferenceEllipse::Compute(apparent, g.satellite().position_in_ecef_m);
  const std::vector<Eigen::Vector2d> directions = VertexDirections(kVertices);
  const auto model = LimbPolygon(g, ref, 0.0, directions);
  const auto outer = LimbPolygon(g, ref, half_width_m, directions);
  const bool has_inner = ref.semi_minor_m - half_width_m > 0.1 * ref.semi_minor_m;
  const auto inner = has_inner ? LimbPolygon(g, ref, -half_width_m, directions) : std::nullopt;
  if (!model || !outer || (has_inner && !inner)) {
    *why = "the band about the model limb has no pixels in this geometry";
    return std::nullopt;
  }
  const int w = meta.width_px, h = meta.height_px;
  const auto o = ScanPolygon(*outer, h), m = ScanPolygon(*model, h);
  const auto in =
      inner ? ScanPolygon(*inner, h) : std::vector<std::pair<int, int>>(static_cast<std::size_t>(h), {0, -1});
  std::vector<PixelRegion::Line> lines(static_cast<std::size_t>(h));
  for (std::size_t n = 0; n < lines.size(); ++n) lines[n] = {o[n].first, o[n].second, in[n].first, in[n].second};
  BandGeometry b{PixelRegion::Band(w, h, std::move(lines)), m, ((*outer)[0] - (*model)[0]).norm(), 0.0, {}, {}};
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector2d& p = (*model)[i];
    const Eigen::Vector2d& q = (*model)[(i + 1) % model->size()];
    const Eigen::Vector2d mid = 0.5 * (p + q);
    if (mid.x() >= -0.5 && mid.y() >= -0.5 && mid.x() <= w - 0.5 && mid.y() <= h - 0.5)
      b.limb_length_px += (q - p).norm();
  }
  if (b.region.size() == 0 || b.limb_length_px <= 0.0) {
    *why = "the model limb does not cross the frame";
    return std::nullopt;
  }
  const double range_m = opt.limb_position_range_m;
  const auto disk = ref.semi_minor_m - range_m > 0 ? LimbPolygon(g, ref, -range_m, directions) : std::nullopt;
  const auto space = LimbPolygon(g, ref, range_m + opt.atmosphere_margin_m, directions);
  if (disk && space && range_m + opt.atmosphere_margin_m < half_width_m) {
    b.sure_disk = ScanPolygon(*disk, h);
    b.not_sure_space = ScanPolygon(*space, h);
  }
  return b;
}

// eta_k, the lit share and epsilon of the band's pixels.
void ModelBandShare(const ImageMetadata& meta, const ImagingGeometry& g, const BodyEllipsoid& apparent,
                    const BandGeometry& band, const SegmentationOptions& o, SegmentationSummary* s) {
  // The night check is about the whole disk: a coarse grid of the frame (in
  // the visible only; an infrared disk is all "lit", and the band exists, so the
  // model has a disk in the frame).
  s->lit_share_model = 1.0;
  if (meta.band == Band::kVisible) {
    double eta_frame = 0.0;
    ModelFullFrame(meta, g, apparent, std::max(1, std::min(meta.width_px, meta.height_px) / 128), &eta_frame,
                   &s->lit_share_model);
    CheckNight(meta, o, s->lit_share_model);
  }
  const PixelRegion& r = band.region;
  long long inside = 0;
  for (int n = 0; n < r.height(); ++n)
    for (int k = 0; k < r.SpanCount(n); ++k) {
      const auto& sp = r.SpanAt(n, k);
      const auto& [lo, hi] = band.model[static_cast<std::size_t>(n)];
      inside += std::max(0, std::min(sp.end - 1, hi) - std::max(sp.begin, lo) + 1);
    }
  const double total = static_cast<double>(r.size());
  s->eta_model = 1.0 - static_cast<double>(inside) / total;
  double lit_band = 1.0;
  if (meta.band == Band::kVisible) {
    // The band's own lit share: its disk pixels on a 3 px grid.
    const Eigen::Vector3d p0 = g.satellite().position_in_ecef_m, sun = SunDirectionInEcef(meta.utc);
    long long hits = 0, lit = 0;
    for (int n = 1; n < r.height(); n += 3)
      for (int k = 0; k < r.SpanCount(n); ++k)
        for (int m = r.SpanAt(n, k).begin + 1; m < r.SpanAt(n, k).end; m += 3) {
          const Eigen::Vector3d d = g.ViewDirectionInEcef(Eigen::Vector2d(m, n));
          const auto l = apparent.IntersectRay(p0, d);
          if (!l) continue;
          ++hits;
          lit += apparent.Normal(p0 + *l * d).dot(sun) > 0.0;
        }
    lit_band = hits > 0 ? static_cast<double>(lit) / static_cast<double>(hits) : 0.0;
  }
  s->eta_used = 1.0 - (1.0 - s->eta_model) * lit_band;
  // The pixels the limb may sweep: +-range about the model limb, on either side
  // at most the share there is (the quantiles stay inside the histogram).
  const double range_px = band.half_width_px * o.limb_position_range_m / o.band_half_width_m;
  const double swept = 2.0 * std::max(1.0, range_px) * band.limb_length_px / total;
  s->epsilon = o.epsilon > 0 ? o.epsilon : std::min(swept, 0.9 * std::min(s->eta_used, 1.0 - s->eta_used));
}

// ---- threshold -----------------------------------------------------------------

// Per line: columns of the surely-disk pixels, and columns outside which they are surely space.
struct SurePixels {
  const std::vector<std::pair<int, int>>& disk;
  const std::vector<std::pair<int, int>>& not_space;
};

// The value histograms of a region's pixels, from one pass over them: all of
// them, and with `sure` the surely-space and surely-disk ones apart (the rest
// are neither). One pass, not one per histogram: the counts are the cost (2.3 ns
// a pixel on a 16-bit band of 1.45 M pixels).
struct RegionHistograms {
  std::vector<std::uint32_t> space, disk, rest;  // all = space + disk + rest
  long long n_space = 0, n_disk = 0;
  long long All(std::size_t b) const {  // the pixels of value b
    return static_cast<long long>(rest[b]) + (space.empty() ? 0 : static_cast<long long>(space[b]) + disk[b]);
  }
};

// How many lines ahead the passes over the band ask for its pixels (PrefetchSpans).
constexpr int kPrefetchLines = 4;

template <typename T>
void CountRegion(const cv::Mat& image, const PixelRegion& r, const SurePixels* sure, RegionHistograms* h) {
  // Columns [a, b) of a row into a histogram.
  auto count = [](const T* row, int a, int b, std::vector<std::uint32_t>& hist) {
    for (int m = a; m < b; ++m) ++hist[row[m]];
    return static_cast<long long>(std::max(0, b - a));
  };
  for (int n = 0; n < r.height(); ++n) {
    kernels::PrefetchSpans(image, r, n + kPrefetchLines);
    const T* row = image.ptr<T>(n);
    for (int k = 0; k < r.SpanCount(n); ++k) {
      const auto& sp = r.SpanAt(n, k);
      if (!sure) {
        count(row, sp.begin, sp.end, h->rest);
        continue;
      }
      const auto [dlo, dhi] = sure->disk[static_cast<std::size_t>(n)];
      const auto [slo, shi] = sure->not_space[static_cast<std::size_t>(n)];
      if (shi < slo) {  // no disk on this line: all of the span is surely space
        h->n_space += count(row, sp.begin, sp.end, h->space);
        continue;
      }
      // [begin, s0) space, [s0, d0) rest, [d0, d1) disk, [d1, s1) rest, [s1, end) space.
      const int s0 = std::clamp(slo, sp.begin, sp.end), s1 = std::clamp(shi + 1, s0, sp.end);
      const int d0 = dhi < dlo ? s1 : std::clamp(dlo, s0, s1), d1 = dhi < dlo ? s1 : std::clamp(dhi + 1, d0, s1);
      h->n_space += count(row, sp.begin, s0, h->space) + count(row, s1, sp.end, h->space);
      count(row, s0, d0, h->rest);
      h->n_disk += count(row, d0, d1, h->disk);
      count(row, d1, s1, h->rest);
    }
  }
}

RegionHistograms CountRegion(const cv::Mat& image, const PixelRegion& r, const SurePixels* sure) {
  const std::size_t bins = image.depth() == CV_16U ? 65536 : 256;
  RegionHistograms h;
  h.rest.assign(bins, 0);
  if (sure) h.space.assign(bins, 0), h.disk.assign(bins, 0);
  if (image.depth() == CV_16U) {
    CountRegion<std::uint16_t>(image, r, sure, &h);
  } else {
    CountRegion<std::uint8_t>(image, r, sure, &h);
  }
  return h;
}

// b_min is the largest value below which fewer than eta - epsilon of the
// region's pixels lie, b_max the first above which more than eta + epsilon do.
// The shares' tests are made on the counts (FirstCountWhere: the first count
// whose share passes each), not by a division a bin, and the scan stops where
// neither bound can change: the same bins (segmentation 3.71-3.75 -> 3.62-3.65
// ms in BM_DiskPipeline_Default on the SEVIRI-like sample's 16-bit band).
void HistogramThreshold(const RegionHistograms& hist, double total, SegmentationSummary* s) {
  const int bins = static_cast<int>(hist.rest.size());
  const double eta_min = s->eta_used - s->epsilon, eta_max = s->eta_used + s->epsilon;
  const auto n = static_cast<long long>(total);
  // cum / total > eta_max exactly when cum >= above_max; cum / total < eta_min when cum < not_below_min.
  // (A NaN eta_max passes no count: n + 1 without a search; a NaN eta_min every one.)
  const long long above_max =
      std::isnan(eta_max) ? n + 1 : FirstCountWhere(n, total, eta_max, [&](double share) { return share > eta_max; });
  const long long not_below_min = FirstCountWhere(n, total, eta_min, [&](double share) { return !(share < eta_min); });
  long long cum = 0;
  int b_min = 0, b_max = bins - 1;
  bool found_max = false;
  for (int b = 0; b < bins; ++b) {
    // cum = sum over b' < b here.
    if (!found_max && cum >= above_max) {
      b_max = b;
      found_max = true;
    }
    cum += hist.All(static_cast<std::size_t>(b));
    if (cum < not_below_min) {
      b_min = b;  // largest b with sum_{b' <= b} < eta_min
    } else if (found_max) {
      break;  // cum only grows: neither bound changes in the bins after (of 65536, most)
    }
  }
  s->b_min = b_min;
  s->b_max = b_max;
  s->threshold = 0.5 * (b_min + b_max);
}

// b_min, b_max and b_P from the band's surely-space and surely-disk pixels
// (see the header), in place of the share bracket's when that one's b_P
// (already in `s`) lies above the 2nd percentile of the surely-disk pixels;
// false, leaving `s` alone, when it does not, when either set has too few
// pixels, or when the two overlap (an unlit disk in a visible band looks like
// space).
bool SurePixelThreshold(const RegionHistograms& h, SegmentationSummary* s) {
  constexpr long long kMinPixels = 200;
  if (h.n_space < kMinPixels || h.n_disk < kMinPixels) return false;
  auto quantile = [&](const std::vector<std::uint32_t>& hist, long long total, double q) {
    long long cum = 0;
    for (std::size_t b = 0; b < hist.size(); ++b) {
      cum += hist[b];
      if (static_cast<double>(cum) >= q * static_cast<double>(total)) return static_cast<double>(b);
    }
    return static_cast<double>(hist.size() - 1);
  };
  // Percentiles, not extremes: impulse pixels (0 or full scale) and stars are
  // rarer than 1 % of either set in any image the method can handle.
  const double space_high = quantile(h.space, h.n_space, 0.99), disk_low = quantile(h.disk, h.n_disk, 0.02);
  if (!(disk_low > space_high + 1.0) || s->threshold < disk_low) return false;
  s->b_min = space_high;
  s->b_max = disk_low;
  // A quarter of the way, not half: the limb itself is dimmer than the surely-
  // disk pixels further in (limb darkening; a cold polar limb: Himawari-8 B11's
  // south limb rises to 30-40 counts where those pixels' 2nd percentile is 83,
  // and halfway would make its last pixels space).
  s->threshold = space_high + 0.25 * (disk_low - space_high);
  s->threshold_source = "sure pixels";
  return true;
}

// ---- O_d and O_k: connected components of runs -------------------------------

// A run of bright (> b_P) or dark pixels along one span of one line, [a, b).
struct Run {
  int n = 0, a = 0, b = 0;
  bool bright = false;
  std::size_t offset = 0;  // storage index of column a
};

struct RunComponents {
  std::vector<Run> runs;
  std::vector<std::size_t> line_begin;  // runs of line n: [line_begin[n], line_begin[n + 1])
  std::vector<int> parent;
  int Find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  }
  void Union(int i, int j) {
    i = Find(i), j = Find(j);
    if (i != j) parent[static_cast<std::size_t>(std::max(i, j))] = std::min(i, j);
  }
};

// The first column from m on of mask[0, w) that is not `side` (w if none):
// eight at a time, the first byte that differs from the XOR's lowest set bit
// (the limb's noise makes runs of a few pixels, where a byte loop stepped and
// branched on each).
int RunEnd(const std::uint8_t* mask, int m, int w, std::uint8_t side) {
  const std::uint64_t same = side ? 0x0101010101010101ULL : 0;
  for (std::uint64_t word; m + 8 <= w; m += 8) {
    std::memcpy(&word, mask + m, 8);
    if (const std::uint64_t differ = word ^ same; differ != 0) {
      if constexpr (std::endian::native == std::endian::little) return m + __builtin_ctzll(differ) / 8;
      break;
    }
  }
  while (m < w && mask[m] == side) ++m;
  return m;
}

template <typename T>
void AppendRuns(const cv::Mat& image, const PixelRegion& region, double threshold, RunComponents* rc) {
  // Integer values: v > threshold exactly when v > floor(threshold) (clamped to
  // the type's range, where the comparison does not change).
  const int t = static_cast<int>(std::clamp(std::floor(threshold), -1.0, 70000.0));
  // Each span is thresholded into a mask first (a loop the compiler
  // vectorises), and the runs are read off the mask eight pixels at a time where
  // it does not change: runs are hundreds of pixels long, and one test and branch
  // a pixel took 2.5 ns.
  std::vector<std::uint8_t> mask;
  rc->runs.reserve(8 * static_cast<std::size_t>(region.height()));  // a band line holds about 8 (28 600 on SEVIRI's)
  for (int n = 0; n < region.height(); ++n) {
    rc->line_begin[static_cast<std::size_t>(n)] = rc->runs.size();
    kernels::PrefetchSpans(image, region, n + kPrefetchLines);
    const T* row = image.ptr<T>(n);
    for (int k = 0; k < region.SpanCount(n); ++k) {
      const auto& sp = region.SpanAt(n, k);
      const int w = sp.end - sp.begin;
      mask.resize(static_cast<std::size_t>(w));
      const T* values = row + sp.begin;
      for (int j = 0; j < w; ++j) mask[static_cast<std::size_t>(j)] = static_cast<int>(values[j]) > t;
      auto add = [&](int a, int b, bool bright) {  // mask columns [a, b)
        rc->runs.push_back({n, sp.begin + a, sp.begin + b, bright, sp.offset + static_cast<std::size_t>(a)});
      };
      int a = 0;
      std::uint8_t side = mask[0];
      for (int m = 1;;) {
        m = RunEnd(mask.data(), m, w, side);
        if (m >= w) break;
        add(a, m, side != 0);
        a = m, side = mask[static_cast<std::size_t>(m)];
      }
      add(a, w, side != 0);
    }
  }
  rc->line_begin[static_cast<std::size_t>(region.height())] = rc->runs.size();
}

// Runs of every line, joined across lines: bright runs 8-connected, dark 4-connected.
RunComponents ConnectRuns(const cv::Mat& image, const PixelRegion& region, double threshold) {
  RunComponents rc;
  rc.line_begin.assign(static_cast<std::size_t>(region.height()) + 1, 0);
  if (image.depth() == CV_16U) {
    AppendRuns<std::uint16_t>(image, region, threshold, &rc);
  } else {
    AppendRuns<std::uint8_t>(image, region, threshold, &rc);
  }
  rc.parent.resize(rc.runs.size());
  for (std::size_t i = 0; i < rc.parent.size(); ++i) rc.parent[i] = static_cast<int>(i);
  for (int n = 0; n + 1 < region.height(); ++n) {
    std::size_t j0 = rc.line_begin[static_cast<std::size_t>(n) + 1];
    const std::size_t j_end = rc.line_begin[static_cast<std::size_t>(n) + 2];
    for (std::size_t i = rc.line_begin[static_cast<std::size_t>(n)]; i < rc.line_begin[static_cast<std::size_t>(n) + 1];
         ++i) {
      const Run& r = rc.runs[i];
      while (j0 < j_end && rc.runs[j0].b < r.a) ++j0;  // runs ending before r's 8-neighbourhood
      for (std::size_t j = j0; j < j_end && rc.runs[j].a <= r.b; ++j) {
        const Run& q = rc.runs[j];
        if (q.bright != r.bright) continue;
        const bool touch = r.bright ? (r.a <= q.b && q.a <= r.b) : (r.a < q.b && q.a < r.b);
        if (touch) rc.Union(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  return rc;
}

// Does a run reach the band's inner edge (bright, 8-neighbours) or space
// beyond its outer edge or the frame's border (dark, 4-neighbours)?
bool RunReachesInner(const PixelRegion& region, const Run& r) {
  if (region.WithinInner(r.a - 1, r.n) || region.WithinInner(r.b, r.n)) return true;
  for (int dn : {-1, 1}) {
    const int n = r.n + dn;
    if (n < 0 || n >= region.height()) continue;
    const auto& l = region.LineAt(n);
    const int lo = std::max({0, l.inner_lo, r.a - 1}), hi = std::min({region.width() - 1, l.inner_hi, r.b});
    if (lo <= hi) return true;
  }
  return false;
}

bool RunReachesSpace(const PixelRegion& region, const Run& r) {
  if (r.a == 0 || r.b == region.width() || r.n == 0 || r.n == region.height() - 1) return true;
  if (region.BeyondOuter(r.a - 1, r.n) || region.BeyondOuter(r.b, r.n)) return true;
  for (int dn : {-1, 1}) {
    const auto& l = region.LineAt(r.n + dn);
    if (r.a < l.outer_lo || r.b - 1 > l.outer_hi) return true;
  }
  return false;
}

// (m, n) in one of O_d and O_k, (m2, n2) its right or lower neighbour in the other.
struct BoundaryPair {
  int m = 0, n = 0, m2 = 0, n2 = 0;
  bool first_disk = false;  // (m, n) in O_d, (m2, n2) in O_k; or the other way
};

// The boundary from the labelled runs: where two runs of a span meet, and where
// runs of consecutive lines overlap.
std::vector<BoundaryPair> BoundaryPairs(const RunComponents& rc, const std::vector<std::uint8_t>& run_label,
                                        int height) {
  std::vector<BoundaryPair> out;
  auto differ = [&](std::size_t i, std::size_t j) {
    const std::uint8_t a = run_label[i], b = run_label[j];
    return a != kFlaggedPixel && b != kFlaggedPixel && a != b;
  };
  for (int n = 0; n < height; ++n) {
    const std::size_t begin = rc.line_begin[static_cast<std::size_t>(n)],
                      end = rc.line_begin[static_cast<std::size_t>(n) + 1];
    for (std::size_t i = begin; i + 1 < end; ++i)
      if (rc.runs[i].b == rc.runs[i + 1].a && differ(i, i + 1))
        out.push_back({rc.runs[i].b - 1, n, rc.runs[i].b, n, run_label[i] == kDiskPixel});
    if (n + 1 >= height) continue;
    std::size_t j0 = end;
    const std::size_t j_end = rc.line_begin[static_cast<std::size_t>(n) + 2];
    for (std::size_t i = begin; i < end; ++i) {
      const Run& r = rc.runs[i];
      while (j0 < j_end && rc.runs[j0].b <= r.a) ++j0;
      for (std::size_t j = j0; j < j_end && rc.runs[j].a < r.b; ++j) {
        if (!differ(i, j)) continue;
        for (int c = std::max(r.a, rc.runs[j].a); c < std::min(r.b, rc.runs[j].b); ++c)
          out.push_back({c, n, c, n + 1, run_label[i] == kDiskPixel});
      }
    }
  }
  return out;
}

// Labels from the components: O_d, O_k, flagged; the area and centroid of O_d;
// the boundary between them.
std::vector<BoundaryPair> LabelRegion(const cv::Mat& image, const ImageMetadata& meta, Segmentation* seg) {
  SegmentationSummary& s = seg->summary;
  const PixelRegion& region = seg->region;
  RunComponents rc = ConnectRuns(image, region, s.threshold);
  const std::size_t count = rc.runs.size();
  std::vector<long long> area(count, 0);
  std::vector<char> inner(count, 0), space(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    const Run& r = rc.runs[i];
    const auto root = static_cast<std::size_t>(rc.Find(static_cast<int>(i)));
    area[root] += r.b - r.a;
    if (r.bright && !region.full_frame() && !inner[root]) inner[root] = RunReachesInner(region, r);
    if (!r.bright && !space[root]) space[root] = RunReachesSpace(region, r);
  }
  // O_d: in a band, every bright component reaching the inner edge (they join
  // through the disk); in the full frame, or when none does, the largest.
  std::vector<char> disk(count, 0);
  long long disk_area = 0;
  std::size_t largest = count;
  for (std::size_t i = 0; i < count; ++i) {
    if (!rc.runs[i].bright || static_cast<std::size_t>(rc.Find(static_cast<int>(i))) != i) continue;
    if (inner[i]) disk[i] = 1, disk_area += area[i];
    if (largest == count || area[i] > area[largest]) largest = i;
  }
  if (disk_area == 0 && largest < count) disk[largest] = 1, disk_area = area[largest];
  const double expected_lit_px = (1.0 - s.eta_model) * static_cast<double>(region.size()) * s.lit_share_model;
  if (static_cast<double>(disk_area) < 0.1 * expected_lit_px) {
    std::ostringstream msg;
    msg << meta.source << ": no disk found: the largest bright region has " << disk_area
        << " px where the model expects about " << static_cast<long long>(expected_lit_px) << " (threshold "
        << s.threshold << ")";
    throw DiskPipelineError(msg.str());
  }
  seg->labels.resize(region.size());
  std::vector<std::uint8_t> run_label(count);
  long long flagged = 0, centroid_n = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const Run& r = rc.runs[i];
    const auto root = static_cast<std::size_t>(rc.Find(static_cast<int>(i)));
    const std::uint8_t label =
        r.bright ? (disk[root] ? kDiskPixel : kFlaggedPixel) : (space[root] ? kSpacePixel : kFlaggedPixel);
    run_label[i] = label;
    std::fill_n(seg->labels.begin() + static_cast<std::ptrdiff_t>(r.offset), r.b - r.a, label);
    if (label == kFlaggedPixel) flagged += r.b - r.a;
    if (label == kDiskPixel && r.n % 8 == 0)
      for (int m = (r.a + 7) / 8 * 8; m < r.b; m += 8) centroid += Eigen::Vector2d(m, r.n), ++centroid_n;
  }
  s.disk_pixels = disk_area;
  s.flagged_pixels = flagged;
  seg->disk_centroid_px =
      centroid_n > 0 ? Eigen::Vector2d(centroid / static_cast<double>(centroid_n)) : Eigen::Vector2d::Zero();
  return BoundaryPairs(rc, run_label, region.height());
}

// Levels: space (O_k pixels 3 px outside the disk) and the disk at the limb
// (O_d pixels 2 px inside), sampled along lines and columns at the boundary;
// 0 where there is no such pixel. Then the near-boundary flags: within 2 px
// (chessboard) of a boundary pixel.
void BoundaryLevelsAndBand(const cv::Mat& image, const std::vector<BoundaryPair>& pairs, Segmentation* seg) {
  std::vector<double> space_values, limb_values;
  space_values.reserve(pairs.size()), limb_values.reserve(pairs.size());
  // The pixels 2 px inside and 3 px outside a pair, (mi, ni) and (mo, no).
  auto samples = [&](const BoundaryPair& p) {
    const auto [m, n, m2, n2, first_disk] = p;
    const int md = first_disk ? m : m2, nd = first_disk ? n : n2;                    // the disk pixel
    const int dm = first_disk ? m2 - m : m - m2, dn = first_disk ? n2 - n : n - n2;  // toward space
    return std::array<int, 4>{md - 2 * dm, nd - 2 * dn, md + 3 * dm, nd + 3 * dn};
  };
  // Those of the pair kAhead on asked for ahead (in line order; the
  // pixels are no longer in the nearer caches, see PrefetchSpans).
  constexpr std::size_t kAhead = 16;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (i + kAhead < pairs.size()) {
      const auto [mi, ni, mo, no] = samples(pairs[i + kAhead]);
      kernels::PrefetchPixel(image, mi, ni), kernels::PrefetchPixel(image, mo, no);
    }
    const auto [mi, ni, mo, no] = samples(pairs[i]);
    const long long in = seg->region.Index(mi, ni), out = seg->region.Index(mo, no);
    if (in < 0 || out < 0) continue;
    auto label = [&](long long at) {
      return seg->labels[static_cast<std::size_t>(at)] & ~Segmentation::kNearBoundaryBit;
    };
    if (label(in) == kDiskPixel) limb_values.push_back(PixelValue(image, mi, ni));
    if (label(out) == kSpacePixel) space_values.push_back(PixelValue(image, mo, no));
  }
  seg->summary.space_level = space_values.empty() ? 0.0 : Median(std::move(space_values));
  seg->summary.limb_level = limb_values.empty() ? 0.0 : Median(std::move(limb_values));
  // The square of 5 x 5 px about either pixel of a pair: 6 x 5 or 5 x 6 about
  // the pair, a line at a time (the columns a span holds are consecutive labels).
  // Pairs of the same lines whose squares touch are one rectangle (BoundaryPairs
  // gives a line's pairs along it: the runs where the limb lies along the lines).
  const PixelRegion& r = seg->region;
  auto mark = [&](int x0, int x1, int n, int n2) {  // columns [x0 - 2, x1 + 2], lines [n - 2, n2 + 2]
    for (int y = std::max(0, n - 2); y <= std::min(r.height() - 1, n2 + 2); ++y)
      for (int k = 0; k < r.SpanCount(y); ++k) {
        const auto& sp = r.SpanAt(y, k);
        const int a = std::max(sp.begin, x0 - 2), b = std::min(sp.end, x1 + 3);
        for (int x = a; x < b; ++x)
          seg->labels[sp.offset + static_cast<std::size_t>(x - sp.begin)] |= Segmentation::kNearBoundaryBit;
      }
  };
  for (std::size_t i = 0; i < pairs.size();) {
    const BoundaryPair& p = pairs[i];
    int x1 = p.m2;
    std::size_t j = i + 1;
    for (; j < pairs.size() && pairs[j].n == p.n && pairs[j].n2 == p.n2 && pairs[j].m >= p.m && pairs[j].m <= x1 + 1;
         ++j)
      x1 = std::max(x1, pairs[j].m2);
    mark(p.m, x1, p.n, p.n2);
    i = j;
  }
}

// Boundary pixels within `reach` px of the band's edge (not the frame's): the
// limb found is where the band was cut, not where the band put it.
long long BoundaryAtBandEdge(const PixelRegion& r, const std::vector<BoundaryPair>& pairs, int reach) {
  long long near = 0;
  for (const auto& p : pairs) {
    for (const auto& [dm, dn] : {std::pair{reach, 0}, {-reach, 0}, {0, reach}, {0, -reach}}) {
      const int x = p.m + dm, y = p.n + dn;
      if (x >= 0 && y >= 0 && x < r.width() && y < r.height() && r.Index(x, y) < 0) {
        ++near;
        break;
      }
    }
  }
  return near;
}

// `at_band_edge`: how many boundary pairs lie within `reach` px of the band's
// edge, and of how many (left alone when null).
// `sure`: the band's surely-space and surely-disk pixels, whose threshold
// replaces the share bracket's when that one would make more than 2 % of the
// surely-disk pixels space (SurePixelThreshold).
Segmentation SegmentRegion(const cv::Mat& image, const ImageMetadata& meta, PixelRegion region,
                           const SegmentationSummary& model, const SurePixels* sure = nullptr,
                           std::pair<long long, long long>* at_band_edge = nullptr, int reach = 8) {
  Segmentation seg;
  seg.summary = model;
  seg.region = std::move(region);
  seg.summary.region_pixels = static_cast<long long>(seg.region.size());
  const bool use_sure = sure && !sure->disk.empty();
  const RegionHistograms hist = CountRegion(image, seg.region, use_sure ? sure : nullptr);
  HistogramThreshold(hist, static_cast<double>(seg.region.size()), &seg.summary);
  if (use_sure) SurePixelThreshold(hist, &seg.summary);
  const std::vector<BoundaryPair> pairs = LabelRegion(image, meta, &seg);
  BoundaryLevelsAndBand(image, pairs, &seg);
  if (at_band_edge)
    *at_band_edge = {BoundaryAtBandEdge(seg.region, pairs, reach), static_cast<long long>(pairs.size())};
  return seg;
}

// The band's segmentation, or nullopt with `why` (then the full frame is used).
std::optional<Segmentation> SegmentBand(const cv::Mat& image, const ImageMetadata& meta, const ImagingGeometry& g,
                                        const BodyEllipsoid& apparent, const SegmentationOptions& o, std::string* why) {
  auto band = LimbBand(meta, g, apparent, o, why);
  if (!band) return std::nullopt;
  SegmentationSummary model;
  ModelBandShare(meta, g, apparent, *band, o, &model);  // a night image is refused here, band or not
  model.region = "limb band";
  model.band_half_width_px = band->half_width_px;
  try {
    // The edge locator looks up to 6 px either side of the boundary.
    std::pair<long long, long long> at_edge;
    const SurePixels sure{band->sure_disk, band->not_sure_space};
    Segmentation seg = SegmentRegion(image, meta, std::move(band->region), model, &sure, &at_edge, 8);
    const auto [near, boundary] = at_edge;
    if (near > std::max<long long>(5, boundary / 200)) {
      std::ostringstream msg;
      msg << near << " of the " << boundary << " boundary pixels found lie within 8 px of the edge of the +-"
          << std::fixed << std::setprecision(0) << band->half_width_px
          << " px limb band (pointing or distance off by more than their a-priori uncertainties?)";
      *why = msg.str();
      return std::nullopt;
    }
    return seg;
  } catch (const DiskPipelineError& e) {
    *why = std::string("no disk in the limb band (") + e.what() + ")";
    return std::nullopt;
  }
}

}  // namespace

std::optional<PixelRegion> LimbBandRegion(const ImageMetadata& meta, const ImagingGeometry& geometry,
                                          const BodyEllipsoid& apparent, const SegmentationOptions& options) {
  if (!(options.band_half_width_m > 0.0)) return std::nullopt;
  std::string why;
  auto band = LimbBand(meta, geometry, apparent, options, &why);
  if (!band) return std::nullopt;
  return std::move(band->region);
}

Segmentation SegmentDiskAndSpace(const cv::Mat& image, const ImageMetadata& meta, const ImagingGeometry& geometry,
                                 const BodyEllipsoid& apparent, const SegmentationOptions& options) {
  std::string why;
  if (options.band_half_width_m > 0.0) {
    if (auto seg = SegmentBand(image, meta, geometry, apparent, options, &why)) return std::move(*seg);
  }
  SegmentationSummary model;
  ModelSpaceShare(meta, geometry, apparent, options, &model);
  model.region = "full frame";
  if (!why.empty()) model.region_note = "limb band not used: " + why;
  return SegmentRegion(image, meta, PixelRegion::FullFrame(image.cols, image.rows), model);
}

}  // namespace limbus
