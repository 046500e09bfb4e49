#include "limbus/disk/limb_edge_points.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "kernels/prefetch.h"
#include "limbus/common/enum_names.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"

namespace limbus {
namespace {

// A pixel pair (m, n) -> (m2, n2) near the boundary whose values straddle the level.
struct LevelCrossing {
  int m = 0, n = 0, m2 = 0, n2 = 0;
  double v = 0, v2 = 0;
  double level = 0, level_in = 0, level_out = 0;  // level_in/out: the local disk and space levels
  bool limb_like = true;                          // local levels: disk inside, space outside, with contrast
  std::uint8_t label = kFlaggedPixel, label2 = kFlaggedPixel;
};

// The level halfway between space and the disk 3-5 px either side of the
// pair's midpoint along the radius. A limb has the disk inside and space
// outside along the radius, with contrast; a terminator (night inside) or a
// dim cusp does not, and is not limb-like.
void LocalLevels(const cv::Mat& image, const Segmentation& seg, const Eigen::Vector2d& mid,
                 const Eigen::Vector2d& centre_px, double min_contrast, LevelCrossing* c) {
  const int w = image.cols, h = image.rows;
  const Eigen::Vector2d u = (mid - centre_px).normalized();
  double in_sum = 0, out_sum = 0;
  int ni = 0, no = 0;
  for (int k = 3; k <= 5; ++k) {
    const int mi = NearestPixelIndex(mid.x() - k * u.x()), nn = NearestPixelIndex(mid.y() - k * u.y());
    const int mo = NearestPixelIndex(mid.x() + k * u.x()), no_ = NearestPixelIndex(mid.y() + k * u.y());
    if (mi >= 0 && nn >= 0 && mi < w && nn < h && seg.Label(mi, nn) == kDiskPixel)
      in_sum += PixelValue(image, mi, nn), ++ni;
    if (mo >= 0 && no_ >= 0 && mo < w && no_ < h && seg.Label(mo, no_) == kSpacePixel)
      out_sum += PixelValue(image, mo, no_), ++no;
  }
  c->limb_like = ni >= 2 && no >= 2 && (in_sum / ni - out_sum / no) >= min_contrast;
  if (c->limb_like) {
    c->level_in = in_sum / ni;
    c->level_out = out_sum / no;
    c->level = 0.5 * (c->level_in + c->level_out);
  }
}

// The first of labels[j, width) with the near-boundary bit (`near`) or without
// it, width if none: eight at a time.
int FirstWith(const std::uint8_t* labels, int j, int width, bool near) {
  constexpr std::uint64_t kBits = 0x8080808080808080ULL;
  static_assert(Segmentation::kNearBoundaryBit == 0x80);
  for (std::uint64_t word; j + 8 <= width; j += 8) {
    std::memcpy(&word, labels + j, 8);
    if (const std::uint64_t hit = (near ? word : ~word) & kBits; hit != 0) {
      if constexpr (std::endian::native == std::endian::little) return j + __builtin_ctzll(hit) / 8;
      break;
    }
  }
  while (j < width && ((labels[j] & Segmentation::kNearBoundaryBit) != 0) != near) ++j;
  return j;
}

// Calls `on_crossing` for each right and lower neighbour pair (same scan only)
// inside the near-boundary band whose values straddle the level, in line
// order and along each line, the right pair first. Each run of labels near the
// boundary is found eight labels at a time (FirstWith), and within it the
// right neighbour is near but for the last pixel's: faster than a test of the
// label and a branch on it a pixel, which finds the same pairs.
template <typename T, typename OnCrossing>
void ForEachLevelCrossingOf(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                            const EdgePointOptions& o, OnCrossing&& on_crossing) {
  const int w = image.cols, h = image.rows;
  const PixelRegion& region = seg.region;
  const double min_contrast = o.min_local_contrast * (seg.summary.limb_level - seg.summary.space_level);
  for (int n = 0; n < h; ++n) {
    // LocalLevels and AreaEdge look up to 5 px along the radius: 8 lines on.
    kernels::PrefetchSpans(image, region, n + 8);
    // The lower neighbours' line, once a line: whether it is in the same scan
    // (a division), and its spans, searched as PixelRegion::Index searches them
    // but without the frame checks the line already passed (seg.NearBoundary
    // here instead was slower).
    const bool below_in_scan = n + 1 < h && scans.ScanOfLine(n) == scans.ScanOfLine(n + 1);
    const int below_spans = below_in_scan ? region.SpanCount(n + 1) : 0;
    auto near_below = [&](int m) {
      for (int j = 0; j < below_spans; ++j) {
        const auto& sp = region.SpanAt(n + 1, j);
        if (m >= sp.begin && m < sp.end)
          return (seg.labels[sp.offset + static_cast<std::size_t>(m - sp.begin)] & Segmentation::kNearBoundaryBit) != 0;
      }
      return false;
    };
    for (int k = 0; k < region.SpanCount(n); ++k) {
      const auto& span = region.SpanAt(n, k);
      const std::uint8_t* span_labels = seg.labels.data() + span.offset;  // column span.begin first
      const int width = span.end - span.begin;
      const T* row = image.ptr<T>(n);
      const T* row_below = n + 1 < h ? image.ptr<T>(n + 1) : row;
      for (int j = 0; j < width;) {
        j = FirstWith(span_labels, j, width, true);  // a run of labels near the boundary: [j, j_end)
        if (j >= width) break;
        const int j_end = FirstWith(span_labels, j + 1, width, false);
        // Its last pixel's right neighbour is near only beyond the span (the next label is not near).
        const bool last_right_near = j_end == width && span.end < w && seg.NearBoundary(span.end, n);
        for (; j < j_end; ++j) {
          const int m = span.begin + j;
          const std::uint8_t here = span_labels[j];
          const double v = row[m];
          auto pair = [&](int m2, int n2, double v2) {
            // With the global level, most pairs (5 in 6) do not straddle it: tested before the crossing is made.
            if (!o.local_level && (v - o.level) * (v2 - o.level) >= 0.0) return;
            LevelCrossing c;
            c.m = m, c.n = n, c.m2 = m2, c.n2 = n2, c.v = v, c.v2 = v2, c.level = o.level;
            if (o.local_level)
              LocalLevels(image, seg, Eigen::Vector2d(0.5 * (m + m2), 0.5 * (n + n2)), o.centre_px, min_contrast, &c);
            if ((c.v - c.level) * (c.v2 - c.level) >= 0.0) return;
            c.label = static_cast<std::uint8_t>(here & ~Segmentation::kNearBoundaryBit);
            c.label2 = seg.Label(m2, n2);
            on_crossing(c);
          };
          if (j + 1 < j_end || last_right_near) pair(m + 1, n, row[m + 1]);
          if (near_below(m)) pair(m, n + 1, row_below[m]);
        }
      }
    }
  }
}

template <typename OnCrossing>
void ForEachLevelCrossing(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                          const EdgePointOptions& o, OnCrossing&& on_crossing) {
  if (image.depth() == CV_16U) {
    ForEachLevelCrossingOf<std::uint16_t>(image, seg, scans, o, on_crossing);
  } else {
    ForEachLevelCrossingOf<std::uint8_t>(image, seg, scans, o, on_crossing);
  }
}

PointFlag CrossingFlag(const LevelCrossing& c) {
  return (c.label == kFlaggedPixel || c.label2 == kFlaggedPixel || !c.limb_like) ? PointFlag::kSegmentation
                                                                                 : PointFlag::kKept;
}

Eigen::Vector2d LinearCrossing(const LevelCrossing& c) {
  const double t = (c.level - c.v) / (c.v2 - c.v);
  return {c.m + t * (c.m2 - c.m), c.n + t * (c.n2 - c.n)};
}

std::vector<EdgePointRecord> MarchingSquaresEdgePoints(const cv::Mat& image, const Segmentation& seg,
                                                       const ScanStructure& scans, const EdgePointOptions& o) {
  std::vector<EdgePointRecord> out;
  ForEachLevelCrossing(image, seg, scans, o, [&](const LevelCrossing& c) {
    EdgePointRecord p;
    p.pixel = LinearCrossing(c);
    p.flag = CrossingFlag(c);
    out.push_back(p);
  });
  return out;
}

// Area mode for one crossing: the window is the pair and one more pixel each
// side when usable; the edge lies `sum` pixels past the window's bright end.
// False when the pair is not within 45 deg of the radius (there the
// transition spans at most two pixels along the pair) or the sum is not an edge.
bool AreaEdge(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans, const EdgePointOptions& o,
              const LevelCrossing& c, Eigen::Vector2d* edge, AreaWindow* window) {
  const int w = image.cols, h = image.rows, m = c.m, n = c.n, dm = c.m2 - c.m, dn = c.n2 - c.n;
  const Eigen::Vector2d step(dm, dn);
  const Eigen::Vector2d radial = (LinearCrossing(c) - o.centre_px).normalized();
  if (std::abs(step.dot(radial)) < std::sqrt(0.5)) return false;
  const bool local = o.local_level && c.limb_like;
  double l_in = local ? c.level_in : seg.summary.limb_level;
  double l_out = local ? c.level_out : seg.summary.space_level;
  auto usable = [&](int mm, int nn) {
    return mm >= 0 && nn >= 0 && mm < w && nn < h && seg.Label(mm, nn) != kFlaggedPixel &&
           (step.y() == 0 || scans.ScanOfLine(nn) == scans.ScanOfLine(n));
  };
  int first = 0, last = 1;
  if (usable(m - dm, n - dn)) first = -1;
  if (usable(c.m2 + dm, c.n2 + dn)) last = 2;
  const bool inside_low = c.v > c.v2;
  // Levels from the two pixels just beyond the window on each side (closer
  // than the radial samples, so a brightness gradient at a lit limb biases
  // less), when usable.
  if (local) {
    const double min_contrast = o.min_local_contrast * (seg.summary.limb_level - seg.summary.space_level);
    double in2 = 0, out2 = 0;
    int ci = 0, co = 0;
    for (int k = 1; k <= 2; ++k) {
      const int ki = inside_low ? first - k : last + k, ko = inside_low ? last + k : first - k;
      const int mi = m + ki * dm, ni_ = n + ki * dn, mo = m + ko * dm, no_ = n + ko * dn;
      if (usable(mi, ni_) && seg.Label(mi, ni_) == kDiskPixel) in2 += PixelValue(image, mi, ni_), ++ci;
      if (usable(mo, no_) && seg.Label(mo, no_) == kSpacePixel) out2 += PixelValue(image, mo, no_), ++co;
    }
    if (ci > 0 && co > 0 && in2 / ci - out2 / co >= min_contrast) l_in = in2 / ci, l_out = out2 / co;
  }
  if (!(l_in - l_out > 0)) return false;
  double sum = 0.0;
  for (int k = first; k <= last; ++k) sum += (PixelValue(image, m + k * dm, n + k * dn) - l_out) / (l_in - l_out);
  const double along = inside_low ? first - 0.5 + sum : last + 0.5 - sum;
  if (along < first - 0.5 || along > last + 0.5) return false;
  *edge = Eigen::Vector2d(m, n) + along * step;
  *window = {m, n, dm, dn, first, last, inside_low};
  return true;
}

LimbEdgePoints AreaEdgePoints(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                              const EdgePointOptions& o) {
  LimbEdgePoints out;
  ForEachLevelCrossing(image, seg, scans, o, [&](const LevelCrossing& c) {
    EdgePointRecord p;
    AreaWindow window;
    if (!AreaEdge(image, seg, scans, o, c, &p.pixel, &window)) return;
    p.flag = CrossingFlag(c);
    out.points.push_back(p);
    out.windows.push_back(window);
  });
  return out;
}

// Paper mode: the bilinear surface (2) of each tetrad, stepping one
// coordinate by 0.1 and solving for the other (the step at 1.0 is the
// neighbour's 0.0, so it is left to the neighbour).
std::vector<EdgePointRecord> PaperEdgePoints(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                                             double level) {
  std::vector<EdgePointRecord> out;
  const int w = image.cols, h = image.rows;
  const PixelRegion& region = seg.region;
  for (int n = 0; n + 1 < h; ++n) {
    if (scans.ScanOfLine(n) != scans.ScanOfLine(n + 1)) continue;
    for (int span = 0; span < region.SpanCount(n); ++span) {
      for (int m = region.SpanAt(n, span).begin; m < region.SpanAt(n, span).end && m + 1 < w; ++m) {
        const std::uint8_t labels[4] = {seg.Label(m, n), seg.Label(m + 1, n), seg.Label(m, n + 1),
                                        seg.Label(m + 1, n + 1)};
        auto any = [&](std::uint8_t want) { return std::find(labels, labels + 4, want) != labels + 4; };
        const bool any_space = any(kSpacePixel), any_disk = any(kDiskPixel), any_flagged = any(kFlaggedPixel);
        if (!(any_disk && (any_space || any_flagged))) continue;
        const double b11 = PixelValue(image, m, n), b21 = PixelValue(image, m + 1, n),
                     b12 = PixelValue(image, m, n + 1), b22 = PixelValue(image, m + 1, n + 1);
        const double lo = std::min({b11, b21, b12, b22}), hi = std::max({b11, b21, b12, b22});
        if (!(level > lo && level < hi)) continue;
        const PointFlag flag = (any_flagged || !any_space) ? PointFlag::kSegmentation : PointFlag::kKept;
        const double cross = b11 + b22 - b12 - b21;
        for (int k = 0; k < 10; ++k) {
          const double s = 0.1 * k;
          // Step dm = s, solve for dn.
          const double den_n = (b12 - b11) + cross * s;
          if (den_n != 0.0) {
            const double dn = (level - b11 - (b21 - b11) * s) / den_n;
            if (dn >= 0.0 && dn < 1.0) out.push_back({{m + s, n + dn}, Eigen::Vector2d::Zero(), flag, 0.0});
          }
          // Step dn = s, solve for dm.
          const double den_m = (b21 - b11) + cross * s;
          if (den_m != 0.0) {
            const double dm = (level - b11 - (b12 - b11) * s) / den_m;
            if (dm >= 0.0 && dm < 1.0) out.push_back({{m + dm, n + s}, Eigen::Vector2d::Zero(), flag, 0.0});
          }
        }
      }
    }
  }
  return out;
}

// A sector's disk brightness at depth t px inside the limb, A + B sqrt(t), its
// space level (NaN where the sector has too few samples), and the 1-sigma of
// the edges it gives from the sampling error of its fit (FitSectorProfile).
struct LimbProfile {
  double a = std::nan(""), b = std::nan(""), space = std::nan("");
  double edge_sigma_px = 0.0, edge_sigma_scaled_px = 0.0;  // level from the sector's samples / each point's own
  bool Usable() const { return std::isfinite(a) && std::isfinite(b) && std::isfinite(space); }
  double Level(double t) const { return a + b * std::sqrt(t); }
  // The mean level over the depths [t0, t1] a pixel's covered part spans.
  double MeanLevel(double t0, double t1) const {
    t0 = std::max(0.0, t0);
    if (t1 <= t0 + 1e-9) return Level(t0);
    return a + b * (2.0 / 3.0) * (t1 * std::sqrt(t1) - t0 * std::sqrt(t0)) / (t1 - t0);  // t^1.5 without pow
  }
  // The same profile with its contrast to space scaled by k.
  LimbProfile Scaled(double k) const { return {space + k * (a - space), k * b, space, 0.0, 0.0}; }
};

// The position angle of p about the centre, and its sector (of `sectors`
// equal ones from -pi): taken once a point, for the profiles, the refinement
// and the order along the limb.
double PositionAngle(const Eigen::Vector2d& p, const Eigen::Vector2d& centre_px) {
  return std::atan2(p.y() - centre_px.y(), p.x() - centre_px.x());
}
int SectorOfAngle(double angle, int sectors) {
  return std::clamp(static_cast<int>((angle + kPi) / (2 * kPi) * sectors), 0, sectors - 1);
}

constexpr int kProfileDepths = 5;  // samples 2..6 px inside
using DepthSamples = std::array<double, kProfileDepths>;

// The standard error of a median of n samples of robust spread s.
double MedianStandardError(double s, std::size_t n) { return 1.2533 * s / std::sqrt(static_cast<double>(n)); }

// One sector's profile from its points' samples inside (2..6 px) and outside.
// The shape is the median over the points of each one's brightness at a
// depth over its own mean of the five, so that the texture along the limb
// (land, ocean, cloud) cancels point by point; the level is the median of
// those means. The median of the raw values at each depth would not do: a
// textured limb's brightness is bimodal (clear, cloudy) and that median
// slides between the modes as their shares change a little with depth (a
// textured SEVIRI-like infrared sample: 23335 at 2 px to 18046 at 6 px where
// the means fall by 4 %, a slope of the wrong sign that put its edge points
// 0.34 px inside the limb). The edge sigmas: the medians' sampling errors
// through the least-squares line to 1 px deep (the edge pixels' mean depth),
// relative to the contrast there, times kEdgePxPerRelativeLevel; with each
// point's own scale (taken 2-4 px deep) only the shape from 3 px to 1 px
// counts, without it the level's error too. The points of a sector share it:
// with ~30 points a sector (an eighth-resolution disk) it is as large as
// their mean's noise.
LimbProfile FitSectorProfile(const std::vector<DepthSamples>& inside, std::vector<double> outside) {
  LimbProfile out;
  if (inside.size() < 3 || outside.size() < 5) return out;
  const double space = Median(std::move(outside));
  std::vector<double> levels;
  std::array<std::vector<double>, kProfileDepths> shape;
  for (const auto& in : inside) {
    double level = -space;
    for (double v : in) level += v / kProfileDepths;
    if (!(level > 0)) continue;
    levels.push_back(level);
    for (size_t k = 0; k < kProfileDepths; ++k) shape[k].push_back((in[k] - space) / level);
  }
  if (levels.size() < 3) return out;
  const std::size_t n = levels.size();
  const CentreAndScale level = RobustCentreAndScale(levels, {});
  // Least squares of the shape's medians m_k on x_k = sqrt(depth_k); the
  // fitted shape at x is sum_k w_k(x) m_k with w_k(x) = 1/K + (x - xbar)(x_k - xbar)/Sxx.
  std::array<double, kProfileDepths> x{}, m{}, se{};
  double xbar = 0.0;
  for (size_t k = 0; k < kProfileDepths; ++k) {
    x[k] = std::sqrt(static_cast<double>(k + 2));
    const CentreAndScale c = RobustCentreAndScale(shape[k], {});
    m[k] = c.centre, se[k] = MedianStandardError(c.scale, n);
    xbar += x[k] / kProfileDepths;
  }
  double sxx = 0.0, sxm = 0.0, mbar = 0.0;
  for (size_t k = 0; k < kProfileDepths; ++k) {
    sxx += (x[k] - xbar) * (x[k] - xbar), sxm += (x[k] - xbar) * m[k];
    mbar += m[k] / kProfileDepths;
  }
  const double slope = sxm / sxx, at_edge = mbar + slope * (1.0 - xbar);
  out.space = space;
  out.b = level.centre * slope;
  out.a = space + level.centre * (mbar - slope * xbar);
  double var_edge = 0.0, var_edge_from_3px = 0.0;
  for (size_t k = 0; k < kProfileDepths; ++k) {
    const double w1 = 1.0 / kProfileDepths + (1.0 - xbar) * (x[k] - xbar) / sxx;
    const double w13 = (1.0 - std::sqrt(3.0)) * (x[k] - xbar) / sxx;
    var_edge += w1 * w1 * se[k] * se[k], var_edge_from_3px += w13 * w13 * se[k] * se[k];
  }
  if (at_edge > 0.0) {
    const double level_rel = MedianStandardError(level.scale, n) / level.centre;
    out.edge_sigma_px = kEdgePxPerRelativeLevel * std::sqrt(var_edge / (at_edge * at_edge) + level_rel * level_rel);
    out.edge_sigma_scaled_px = kEdgePxPerRelativeLevel * std::sqrt(var_edge_from_3px) / at_edge;
  }
  return out;
}

// A point's disk pixels on its radius 2, 3 and 4 px inside (LocalProfileScale
// takes them from FitLimbProfiles, which samples them first).
struct RadialSamples {
  Eigen::Vector2d u = Eigen::Vector2d::Zero();  // the unit radius at the point
  std::array<int, 3> m{}, n{};                  // the pixels
  std::array<double, 3> value{};
  std::array<bool, 3> disk{};  // a disk pixel in the frame (value set)
};

// The profile of each sector from the pixels 2..6 px inside its points and
// its space level from those 2..6 px outside (FitSectorProfile).
// `sector_of[i]`: point i's sector, for the kept points; `radial[i]`: their
// samples 2..4 px inside.
std::vector<LimbProfile> FitLimbProfiles(const LimbEdgePoints& edges, const std::vector<int>& sector_of,
                                         const cv::Mat& image, const Segmentation& seg,
                                         const Eigen::Vector2d& centre_px, int sectors,
                                         std::vector<RadialSamples>* radial) {
  const int w = image.cols, h = image.rows;
  auto sample = [&](const Eigen::Vector2d& q, std::uint8_t want, double* v, int* m_out = nullptr,
                    int* n_out = nullptr) {
    const int m = NearestPixelIndex(q.x()), n = NearestPixelIndex(q.y());
    if (m_out) *m_out = m, *n_out = n;
    if (m < 0 || n < 0 || m >= w || n >= h || seg.Label(m, n) != want) return false;
    *v = PixelValue(image, m, n);
    return true;
  };
  radial->assign(edges.points.size(), {});
  std::vector<std::vector<DepthSamples>> inside(static_cast<size_t>(sectors));
  std::vector<std::vector<double>> outside(static_cast<size_t>(sectors));
  // No prefetch: the points come in scan order and their samples lie on lines
  // the points before them touched (asking for the next points' ten samples
  // ahead cost more than it saved).
  for (size_t i = 0; i < edges.points.size(); ++i) {
    const EdgePointRecord& p = edges.points[i];
    if (p.flag != PointFlag::kKept) continue;
    const Eigen::Vector2d u = (p.pixel - centre_px).normalized();
    const auto b = static_cast<size_t>(sector_of[i]);
    DepthSamples in{};
    RadialSamples& r = (*radial)[i];
    r.u = u;
    bool all_inside = true;
    for (int d = 2; d < 2 + kProfileDepths; ++d) {
      double v = 0;
      const auto k = static_cast<size_t>(d - 2);
      if (k < r.value.size()) {  // each of these, for LocalProfileScale
        r.disk[k] = sample(p.pixel - d * u, kDiskPixel, &r.value[k], &r.m[k], &r.n[k]);
        in[k] = r.value[k];
        all_inside = all_inside && r.disk[k];
      } else {
        all_inside = all_inside && sample(p.pixel - d * u, kDiskPixel, &in[k]);
      }
      if (sample(p.pixel + d * u, kSpacePixel, &v)) outside[b].push_back(v);
    }
    if (all_inside) inside[b].push_back(in);
  }
  std::vector<LimbProfile> out;
  out.reserve(static_cast<size_t>(sectors));
  for (size_t b = 0; b < static_cast<size_t>(sectors); ++b)
    out.push_back(FitSectorProfile(inside[b], std::move(outside[b])));
  return out;
}

// The ratio of this point's disk brightness to its sector's profile: the
// median over depths 2-4 px of (value - space) / (profile - space), from the
// pixels on its own radius (the nearest a limb's texture lets be sampled
// without the edge pixel: at SEVIRI scale 250-400 km of ground from the
// tangent point), as FitLimbProfiles sampled them. 1 where fewer than two of
// them are disk pixels.
// `radial_contrast`: the ratio at 2 px minus that at 4 px (EdgePointRecord).
double LocalProfileScale(const Eigen::Vector2d& edge, const RadialSamples& samples, const LimbProfile& profile,
                         double* radial_contrast) {
  const Eigen::Vector2d& u = samples.u;
  std::array<double, 3> ratios{};
  std::array<bool, 3> have{};
  int count = 0;
  for (size_t k = 0; k < samples.value.size(); ++k) {
    if (!samples.disk[k]) continue;
    const double level = profile.Level((edge - Eigen::Vector2d(samples.m[k], samples.n[k])).dot(u)),
                 space = profile.space;
    if (!(level - space > 0)) continue;
    have[k] = true;
    ratios[static_cast<size_t>(count++)] = (samples.value[k] - space) / (level - space);
  }
  *radial_contrast = count == 3 || (have[0] && have[2]) ? ratios[0] - ratios[static_cast<size_t>(count - 1)]
                                                        : std::numeric_limits<double>::quiet_NaN();
  if (count < 2) return 1.0;
  const double r0 = ratios[0], r1 = ratios[1];
  const double k = count == 3 ? std::max(std::min(r0, r1), std::min(std::max(r0, r1), ratios[2])) : 0.5 * (r0 + r1);
  return std::clamp(k, 0.25, 4.0);
}

// The relative brightness variation along the limb that is texture, not
// pixel noise: the robust spread of the points' scales (in position-angle
// order) less half that of differences 4 points apart (past the pixels
// neighbours share, within the texture's scale). Untextured simulated disks:
// 0-0.005; textured: 0.18-0.53; Himawari-8 B11's real limb: 0.44.
double LimbTextureShare(const std::vector<std::pair<double, size_t>>& order, const std::vector<double>& scale) {
  if (order.size() < 50) return 0.0;
  std::vector<double> k;
  k.reserve(order.size());
  for (const auto& [angle, i] : order) k.push_back(scale[i]);
  return std::sqrt(RobustVarianceAboveNoise(k, 4));
}

// Two passes of the window sum with each pixel's profile level at its depth.
Eigen::Vector2d RefineOneEdge(const Eigen::Vector2d& start, const AreaWindow& win, const cv::Mat& image,
                              const Eigen::Vector2d& centre_px, const LimbProfile& profile) {
  const Eigen::Vector2d step(win.dm, win.dn);
  const Eigen::Vector2d u = (start - centre_px).normalized();
  const double half = 0.5 * (std::abs(u.x()) + std::abs(u.y()));  // half the pixel's extent along u
  Eigen::Vector2d edge = start;
  for (int iteration = 0; iteration < 2; ++iteration) {
    double sum = 0.0;
    for (int k = win.first; k <= win.last; ++k) {
      const Eigen::Vector2d x(win.m + k * win.dm, win.n + k * win.dn);
      const double depth = (edge - x).dot(u);  // > 0: the pixel centre is inside
      const double l_in = profile.MeanLevel(depth - half, depth + half), space = profile.space;
      if (!(l_in - space > 0)) return edge;
      sum += (PixelValue(image, static_cast<int>(x.x()), static_cast<int>(x.y())) - space) / (l_in - space);
    }
    const double along = win.inside_low ? win.first - 0.5 + sum : win.last + 0.5 - sum;
    if (along < win.first - 0.5 || along > win.last + 0.5) return edge;
    edge = Eigen::Vector2d(win.m, win.n) + along * step;
  }
  return edge;
}

constexpr EnumName<EdgeMode> kEdgeModeNames[] = {
    {"paper", EdgeMode::kPaper}, {"marching-squares", EdgeMode::kMarchingSquares}, {"area", EdgeMode::kArea}};
constexpr EnumName<PointFlag> kPointFlagNames[] = {{"kept", PointFlag::kKept},
                                                   {"segmentation", PointFlag::kSegmentation},
                                                   {"radius16", PointFlag::kRadius16},
                                                   {"circle17", PointFlag::kLocalCircle17},
                                                   {"fourier18", PointFlag::kFourier18}};

}  // namespace

LimbEdgePoints FindLimbEdgePoints(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                                  const EdgePointOptions& o) {
  switch (o.mode) {
    case EdgeMode::kPaper:
      return {PaperEdgePoints(image, seg, scans, o.level), {}};
    case EdgeMode::kMarchingSquares:
      return {MarchingSquaresEdgePoints(image, seg, scans, o), {}};
    case EdgeMode::kArea:
      return AreaEdgePoints(image, seg, scans, o);
  }
  return {};
}

void RefineAreaEdges(LimbEdgePoints& edges, const cv::Mat& image, const Segmentation& seg,
                     const Eigen::Vector2d& centre_px, int sectors) {
  // The position angle orders the points along the limb and gives their
  // sectors; with one sector the order is all it is for, and AngleOrderKey gives it.
  std::vector<double> angle(edges.points.size(), 0.0);
  std::vector<int> sector_of(edges.points.size(), -1);
  for (size_t i = 0; i < edges.points.size(); ++i)
    if (edges.points[i].flag == PointFlag::kKept) {
      const Eigen::Vector2d d = edges.points[i].pixel - centre_px;
      angle[i] = sectors == 1 ? AngleOrderKey(d.y(), d.x()) : PositionAngle(edges.points[i].pixel, centre_px);
      sector_of[i] = sectors == 1 ? 0 : SectorOfAngle(angle[i], sectors);
    }
  std::vector<RadialSamples> radial;
  const std::vector<LimbProfile> profiles = FitLimbProfiles(edges, sector_of, image, seg, centre_px, sectors, &radial);
  std::vector<std::pair<double, size_t>> order;  // (position angle, point) of the points refined
  std::vector<double> scale(edges.points.size(), 1.0);
  // The refinement asks for the pixels of the point 16 on ahead (PrefetchSpans says why).
  constexpr size_t kAhead = 16;
  for (size_t i = 0; i < edges.points.size(); ++i) {
    EdgePointRecord& p = edges.points[i];
    if (p.flag != PointFlag::kKept) continue;
    const int sector = sector_of[i];
    const LimbProfile& profile = profiles[static_cast<size_t>(sector)];
    if (!profile.Usable()) continue;
    p.profile_sector = sector;
    scale[i] = LocalProfileScale(p.pixel, radial[i], profile, &p.radial_contrast);
    order.emplace_back(angle[i], i);
  }
  SortPairs(order);
  edges.texture_share = LimbTextureShare(order, scale);
  const bool textured = TexturedLimb(edges.texture_share);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k + kAhead < order.size()) {  // RefineOneEdge's window
      const AreaWindow& win = edges.windows[order[k + kAhead].second];
      for (int j = win.first; j <= win.last; ++j) kernels::PrefetchPixel(image, win.m + j * win.dm, win.n + j * win.dn);
    }
    const size_t i = order[k].second;
    EdgePointRecord& p = edges.points[i];
    const LimbProfile& profile = profiles[static_cast<size_t>(p.profile_sector)];
    // The sector's profile scaled to this point's own brightness (land, ocean, cloud along the limb).
    p.pixel = RefineOneEdge(p.pixel, edges.windows[i], image, centre_px, profile.Scaled(textured ? scale[i] : 1.0));
    p.profile_sigma_px = textured ? profile.edge_sigma_scaled_px : profile.edge_sigma_px;
  }
}

bool TexturedLimb(double texture_share) { return texture_share > 0.02; }

std::string ToString(EdgeMode mode) { return NameOf(kEdgeModeNames, mode); }
std::string ToString(PointFlag flag) { return NameOf(kPointFlagNames, flag); }
std::optional<EdgeMode> EdgeModeFromString(const std::string& name) { return ValueOf(kEdgeModeNames, name); }
std::optional<PointFlag> PointFlagFromString(const std::string& name) { return ValueOf(kPointFlagNames, name); }
std::vector<std::pair<std::string, EdgeMode>> EdgeModeNames() { return NamesOf(kEdgeModeNames); }

}  // namespace limbus
