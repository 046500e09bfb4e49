#include "limbus/disk_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "limbus/conventions.h"
#include "limbus/disk_simulator.h"
#include "limbus/sun.h"
#include "limbus/version.h"

namespace limbus {
namespace {

constexpr std::uint8_t kFlagged = 0, kSpace = 1, kDisk = 2;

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

double PixelValue(const cv::Mat& im, int m, int n) {
  return im.depth() == CV_16U ? static_cast<double>(im.at<std::uint16_t>(n, m)) : static_cast<double>(im.at<std::uint8_t>(n, m));
}

// --- segmentation (1.4) -----------------------------------------------------------

struct Segmentation {
  SegmentationSummary summary;
  cv::Mat labels;  // CV_8U: kFlagged, kSpace, kDisk
  cv::Mat near_boundary;  // CV_8U: 255 within 2 px of both O_k and O_d
  Eigen::Vector2d disk_centroid_px = Eigen::Vector2d::Zero();
};

Segmentation Segment(const cv::Mat& image, const ImageMetadata& meta, const ImagingGeometry& geometry,
                     const BodyEllipsoid& apparent, const DiskPipelineOptions& o) {
  Segmentation seg;
  SegmentationSummary& s = seg.summary;
  const int w = image.cols, h = image.rows;
  // Theoretical space share from the model, on a grid (once per geometry).
  const int step = std::max(1, std::min(w, h) / 512);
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
  if (hits == 0) throw DiskPipelineError(meta.source + ": the model puts no part of the disk in this image (disk out of frame)");
  s.eta_model = 1.0 - static_cast<double>(hits) / static_cast<double>(samples);
  s.lit_share_model = meta.band == Band::kVisible ? static_cast<double>(lit) / static_cast<double>(hits) : 1.0;
  if (meta.band == Band::kVisible && s.lit_share_model < o.min_lit_share) {
    std::ostringstream msg;
    msg << meta.source << ": night image: only " << std::setprecision(3) << 100 * s.lit_share_model
        << " % of the visible disk is lit at " << meta.utc.ToIso8601() << " (need " << 100 * o.min_lit_share << " %)";
    throw DiskPipelineError(msg.str());
  }
  s.eta_used = 1.0 - (1.0 - s.eta_model) * s.lit_share_model;
  const double disk_px = (1.0 - s.eta_model) * w * h;
  const double radius_px = std::sqrt(disk_px / kPi);
  s.epsilon = o.segmentation_epsilon > 0 ? o.segmentation_epsilon : 2.0 * 2 * kPi * radius_px / (static_cast<double>(w) * h);

  // Histogram and the threshold b_P.
  const int bins = image.depth() == CV_16U ? 65536 : 256;
  std::vector<long long> hist(static_cast<size_t>(bins), 0);
  if (image.depth() == CV_16U) {
    for (int n = 0; n < h; ++n) {
      const auto* row = image.ptr<std::uint16_t>(n);
      for (int m = 0; m < w; ++m) ++hist[row[m]];
    }
  } else {
    for (int n = 0; n < h; ++n) {
      const auto* row = image.ptr<std::uint8_t>(n);
      for (int m = 0; m < w; ++m) ++hist[row[m]];
    }
  }
  const double total = static_cast<double>(w) * h;
  const double eta_min = s.eta_used - s.epsilon, eta_max = s.eta_used + s.epsilon;
  long long cum = 0;
  int b_min = 0, b_max = bins - 1;
  bool found_max = false;
  for (int b = 0; b < bins; ++b) {
    // cum = sum over b' < b here.
    if (!found_max && static_cast<double>(cum) / total > eta_max) {
      b_max = b;
      found_max = true;
    }
    cum += hist[static_cast<size_t>(b)];
    if (static_cast<double>(cum) / total < eta_min) b_min = b;  // largest b with sum_{b' <= b} < eta_min
  }
  s.b_min = b_min;
  s.b_max = b_max;
  s.threshold = 0.5 * (b_min + b_max);

  // Binary image and connected components: O_d = the largest foreground
  // component (8-connected), O_k = the background components touching the
  // border (4-connected); the rest is flagged. Done with flood fills on one
  // 8-bit image instead of full-size 32-bit label images: the largest
  // component is found on a 4x subsampled copy, then filled at full size.
  cv::Mat lab;
  cv::compare(image, cv::Scalar(s.threshold), lab, cv::CMP_GT);  // 255 where V > b_P
  constexpr std::uint8_t kForeground = 255, kBackground = 0, kFillDisk = 2, kFillSpace = 1;
  cv::Mat small, small_labels, small_stats, small_centroids;
  cv::resize(lab, small, cv::Size(), 0.25, 0.25, cv::INTER_NEAREST);
  const int small_count = cv::connectedComponentsWithStats(small, small_labels, small_stats, small_centroids, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int k = 1; k < small_count; ++k) {
    const int area = small_stats.at<int>(k, cv::CC_STAT_AREA);
    if (area > best_area) best_area = area, best = k;
  }
  int disk_area = 0;
  if (best > 0) {
    // A full-size seed well inside the best subsampled component: a 4 x 4
    // block that is all foreground (an isolated noisy pixel would not do).
    cv::Point seed(-1, -1), fallback(-1, -1);
    for (int y = 0; y < small.rows && seed.x < 0; ++y) {
      for (int x = 0; x < small.cols && seed.x < 0; ++x) {
        if (small_labels.at<int>(y, x) != best) continue;
        bool full = true;
        for (int dy = 0; dy < 4 && full; ++dy)
          for (int dx = 0; dx < 4 && full; ++dx) {
            const int fx = std::min(w - 1, 4 * x + dx), fy = std::min(h - 1, 4 * y + dy);
            full = lab.at<std::uint8_t>(fy, fx) == kForeground;
          }
        if (full) seed = {4 * x, 4 * y};
        if (fallback.x < 0 && lab.at<std::uint8_t>(std::min(h - 1, 4 * y), std::min(w - 1, 4 * x)) == kForeground)
          fallback = {std::min(w - 1, 4 * x), std::min(h - 1, 4 * y)};
      }
    }
    if (seed.x < 0) seed = fallback;
    if (seed.x >= 0) disk_area = cv::floodFill(lab, seed, cv::Scalar(kFillDisk), nullptr, cv::Scalar(), cv::Scalar(), 8);
  }
  const double expected_lit_px = disk_px * s.lit_share_model;
  if (disk_area < 0.1 * expected_lit_px) {
    std::ostringstream msg;
    msg << meta.source << ": no disk found: the largest bright region has " << disk_area << " px where the model expects about "
        << static_cast<long long>(expected_lit_px) << " (threshold " << s.threshold << ")";
    throw DiskPipelineError(msg.str());
  }
  auto fill_space = [&](int m, int n) {
    if (lab.at<std::uint8_t>(n, m) == kBackground) cv::floodFill(lab, cv::Point(m, n), cv::Scalar(kFillSpace), nullptr, cv::Scalar(), cv::Scalar(), 4);
  };
  for (int m = 0; m < w; ++m) fill_space(m, 0), fill_space(m, h - 1);
  for (int n = 0; n < h; ++n) fill_space(0, n), fill_space(w - 1, n);
  // Anything not filled is flagged; the fills' values are the label values.
  static_assert(kFillDisk == kDisk && kFillSpace == kSpace && kBackground == kFlagged);
  long long flagged = 0, centroid_n = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int n = 0; n < h; ++n) {
    std::uint8_t* row = lab.ptr<std::uint8_t>(n);
    for (int m = 0; m < w; ++m) {
      if (row[m] == kForeground) row[m] = kFlagged;
      if (row[m] == kFlagged) ++flagged;
      if (row[m] == kDisk && (m % 8 == 0) && (n % 8 == 0)) centroid += Eigen::Vector2d(m, n), ++centroid_n;
    }
  }
  seg.labels = lab;
  s.disk_pixels = disk_area;
  s.flagged_pixels = flagged;
  seg.disk_centroid_px = centroid_n > 0 ? Eigen::Vector2d(centroid / static_cast<double>(centroid_n)) : Eigen::Vector2d::Zero();
  std::vector<double> space_values;
  space_values.reserve(4096);

  // Levels: space (O_k pixels 3 px outside the disk) and the disk at the limb
  // (O_d pixels 3 px inside), sampled along rows and columns at the boundary.
  std::vector<double> limb_values;
  auto sample_boundary = [&](int m, int n, int dm, int dn) {
    // (m, n) in O_d next to (m + dm, n + dn) in O_k.
    const int mi = m - 2 * dm, ni = n - 2 * dn, mo = m + 3 * dm, no = n + 3 * dn;
    if (mi < 0 || ni < 0 || mi >= w || ni >= h || mo < 0 || no < 0 || mo >= w || no >= h) return;
    if (seg.labels.at<std::uint8_t>(ni, mi) == kDisk) limb_values.push_back(PixelValue(image, mi, ni));
    if (seg.labels.at<std::uint8_t>(no, mo) == kSpace) space_values.push_back(PixelValue(image, mo, no));
  };
  for (int n = 0; n < h; ++n) {
    const std::uint8_t* row = seg.labels.ptr<std::uint8_t>(n);
    for (int m = 0; m + 1 < w; ++m) {
      if (row[m] == kDisk && row[m + 1] == kSpace) sample_boundary(m, n, 1, 0);
      if (row[m] == kSpace && row[m + 1] == kDisk) sample_boundary(m + 1, n, -1, 0);
      if (n + 1 < h) {
        const std::uint8_t below = seg.labels.at<std::uint8_t>(n + 1, m);
        if (row[m] == kDisk && below == kSpace) sample_boundary(m, n, 0, 1);
        if (row[m] == kSpace && below == kDisk) sample_boundary(m, n + 1, 0, -1);
      }
    }
  }
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  s.space_level = median(space_values);
  s.limb_level = median(limb_values);
  // Pixels within 2 px (chessboard) of a disk-space boundary: a 5 x 5 square
  // painted around each boundary pixel (cheaper than two full-image dilations).
  seg.near_boundary = cv::Mat::zeros(h, w, CV_8U);
  auto paint = [&](int m, int n) {
    for (int y = std::max(0, n - 2); y <= std::min(h - 1, n + 2); ++y) {
      std::uint8_t* row = seg.near_boundary.ptr<std::uint8_t>(y);
      for (int x = std::max(0, m - 2); x <= std::min(w - 1, m + 2); ++x) row[x] = 255;
    }
  };
  for (int n = 0; n < h; ++n) {
    const std::uint8_t* row = seg.labels.ptr<std::uint8_t>(n);
    const std::uint8_t* below = n + 1 < h ? seg.labels.ptr<std::uint8_t>(n + 1) : nullptr;
    for (int m = 0; m < w; ++m) {
      const std::uint8_t v = row[m];
      if (v == kFlagged) continue;
      if (m + 1 < w && row[m + 1] != kFlagged && row[m + 1] != v) paint(m, n), paint(m + 1, n);
      if (below && below[m] != kFlagged && below[m] != v) paint(m, n), paint(m, n + 1);
    }
  }
  return seg;
}

// --- edge points (1.5) ---------------------------------------------------------------

// The pixels an area-mode point was measured from, for the profile refinement.
struct AreaWindow {
  int m = 0, n = 0, dm = 0, dn = 0, first = 0, last = 1;
  bool inside_low = true;  // the disk is toward the lower index
};

std::vector<EdgePointRecord> FindEdgePoints(const cv::Mat& image, const Segmentation& seg, const ScanStructure& scans,
                                            EdgeMode mode, double level, bool local_level, const Eigen::Vector2d& centre_px,
                                            double contrast_share, std::vector<AreaWindow>* windows) {
  std::vector<EdgePointRecord> out;
  const int w = image.cols, h = image.rows;
  const cv::Mat& lab = seg.labels;
  if (mode == EdgeMode::kMarchingSquares || mode == EdgeMode::kArea) {
    const cv::Mat& band = seg.near_boundary;
    const double min_contrast = contrast_share * (seg.summary.limb_level - seg.summary.space_level);
    for (int n = 0; n < h; ++n) {
      const std::uint8_t* band_row = band.ptr<std::uint8_t>(n);
      for (int m = 0; m < w; ++m) {
        if (!band_row[m]) continue;
        const double v = PixelValue(image, m, n);
        const std::uint8_t l = lab.at<std::uint8_t>(n, m);
        // Right neighbour and lower neighbour (same scan only).
        for (int dir = 0; dir < 2; ++dir) {
          const int m2 = m + (dir == 0), n2 = n + (dir == 1);
          if (m2 >= w || n2 >= h || !band.at<std::uint8_t>(n2, m2)) continue;
          if (dir == 1 && scans.ScanOfLine(n) != scans.ScanOfLine(n2)) continue;
          const double v2 = PixelValue(image, m2, n2);
          double lv = level, lv_in = 0.0, lv_out = 0.0;
          bool limb_like = true;
          if (local_level) {
            // The level halfway between space and the disk 3-5 px either side along the radius.
            const Eigen::Vector2d mid(0.5 * (m + m2), 0.5 * (n + n2));
            const Eigen::Vector2d u = (mid - centre_px).normalized();
            double in_sum = 0, out_sum = 0;
            int ni = 0, no = 0;
            for (int k = 3; k <= 5; ++k) {
              const int mi = static_cast<int>(std::lround(mid.x() - k * u.x())), nn = static_cast<int>(std::lround(mid.y() - k * u.y()));
              const int mo = static_cast<int>(std::lround(mid.x() + k * u.x())), no_ = static_cast<int>(std::lround(mid.y() + k * u.y()));
              if (mi >= 0 && nn >= 0 && mi < w && nn < h && lab.at<std::uint8_t>(nn, mi) == kDisk) in_sum += PixelValue(image, mi, nn), ++ni;
              if (mo >= 0 && no_ >= 0 && mo < w && no_ < h && lab.at<std::uint8_t>(no_, mo) == kSpace) out_sum += PixelValue(image, mo, no_), ++no;
            }
            // A limb has the disk inside and space outside along the radius, with
            // contrast; a terminator (night inside) or a dim cusp does not.
            limb_like = ni >= 2 && no >= 2 && (in_sum / ni - out_sum / no) >= min_contrast;
            if (limb_like) {
              lv_in = in_sum / ni;
              lv_out = out_sum / no;
              lv = 0.5 * (lv_in + lv_out);
            }
          }
          if ((v - lv) * (v2 - lv) >= 0.0) continue;
          const std::uint8_t l2 = lab.at<std::uint8_t>(n2, m2);
          const double t = (lv - v) / (v2 - v);
          EdgePointRecord p;
          p.pixel = {m + t * (m2 - m), n + t * (n2 - n)};
          if (mode == EdgeMode::kArea) {
            // Only pairs within 45 deg of the radius: there the transition
            // spans at most two pixels along the pair.
            const Eigen::Vector2d step(m2 - m, n2 - n);
            const Eigen::Vector2d radial = (p.pixel - centre_px).normalized();
            if (std::abs(step.dot(radial)) < std::sqrt(0.5)) continue;
            double l_in = local_level && limb_like ? lv_in : seg.summary.limb_level;
            double l_out = local_level && limb_like ? lv_out : seg.summary.space_level;
            // The window: the pair and one more pixel each side when usable.
            auto usable = [&](int mm, int nn) {
              return mm >= 0 && nn >= 0 && mm < w && nn < h && lab.at<std::uint8_t>(nn, mm) != kFlagged &&
                     (step.y() == 0 || scans.ScanOfLine(nn) == scans.ScanOfLine(n));
            };
            int first = 0, last = 1;
            if (usable(m - (m2 - m), n - (n2 - n))) first = -1;
            if (usable(m2 + (m2 - m), n2 + (n2 - n))) last = 2;
            // Levels from the two pixels just beyond the window on each side
            // (closer than the radial samples, so a brightness gradient at a lit
            // limb biases less), when usable.
            if (local_level && limb_like) {
              double in2 = 0, out2 = 0;
              int ci = 0, co = 0;
              const bool inside_low = v > v2;
              for (int k = 1; k <= 2; ++k) {
                const int ki = inside_low ? first - k : last + k, ko = inside_low ? last + k : first - k;
                const int mi = m + ki * (m2 - m), ni_ = n + ki * (n2 - n), mo = m + ko * (m2 - m), no_ = n + ko * (n2 - n);
                if (usable(mi, ni_) && lab.at<std::uint8_t>(ni_, mi) == kDisk) in2 += PixelValue(image, mi, ni_), ++ci;
                if (usable(mo, no_) && lab.at<std::uint8_t>(no_, mo) == kSpace) out2 += PixelValue(image, mo, no_), ++co;
              }
              if (ci > 0 && co > 0 && in2 / ci - out2 / co >= min_contrast) l_in = in2 / ci, l_out = out2 / co;
            }
            if (!(l_in - l_out > 0)) continue;
            double sum = 0.0;
            for (int k = first; k <= last; ++k)
              sum += (PixelValue(image, m + k * (m2 - m), n + k * (n2 - n)) - l_out) / (l_in - l_out);
            // Inside (bright) toward the lower index: the edge lies sum pixels past the window's start.
            const double along = v > v2 ? first - 0.5 + sum : last + 0.5 - sum;
            if (along < first - 0.5 || along > last + 0.5) continue;
            p.pixel = Eigen::Vector2d(m, n) + along * step;
            if (windows) windows->push_back({m, n, m2 - m, n2 - n, first, last, v > v2});
          }
          p.flag = (l == kFlagged || l2 == kFlagged || !limb_like) ? PointFlag::kSegmentation : PointFlag::kKept;
          if (mode == EdgeMode::kMarchingSquares && windows) windows->push_back({});
          out.push_back(p);
        }
      }
    }
    return out;
  }
  // Paper mode: the bilinear surface (2) of each tetrad, stepping one
  // coordinate by 0.1 and solving for the other (the step at 1.0 is the
  // neighbour's 0.0, so it is left to the neighbour).
  for (int n = 0; n + 1 < h; ++n) {
    if (scans.ScanOfLine(n) != scans.ScanOfLine(n + 1)) continue;
    for (int m = 0; m + 1 < w; ++m) {
      const std::uint8_t l11 = lab.at<std::uint8_t>(n, m), l21 = lab.at<std::uint8_t>(n, m + 1),
                         l12 = lab.at<std::uint8_t>(n + 1, m), l22 = lab.at<std::uint8_t>(n + 1, m + 1);
      const bool any_space = l11 == kSpace || l21 == kSpace || l12 == kSpace || l22 == kSpace;
      const bool any_disk = l11 == kDisk || l21 == kDisk || l12 == kDisk || l22 == kDisk;
      const bool any_flagged = l11 == kFlagged || l21 == kFlagged || l12 == kFlagged || l22 == kFlagged;
      if (!(any_disk && (any_space || any_flagged))) continue;
      const double b11 = PixelValue(image, m, n), b21 = PixelValue(image, m + 1, n), b12 = PixelValue(image, m, n + 1),
                   b22 = PixelValue(image, m + 1, n + 1);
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
  return out;
}

// The radiance just inside a limb is lower than a few pixels further in
// (limb darkening in infrared, the Sun's angle in visible bands): near the
// limb both follow L(d) = A + B sqrt(d) at depth d, since the view or Sun
// angle of the surface changes as sqrt(d). Normalising the window by the
// level measured pixels deeper biases the edge. This pass fits A and B per
// sector of position angle from the medians of pixels 2 to 6 px inside, takes
// the space level from pixels 2 to 6 px outside, and redoes each window's sum
// with the level each pixel's covered part really has.
void RefineAreaEdges(std::vector<EdgePointRecord>& pts, const std::vector<AreaWindow>& windows, const cv::Mat& image,
                     const cv::Mat& labels, const Eigen::Vector2d& centre_px, int bins) {
  const int w = image.cols, h = image.rows;
  const int kBins = bins;
  auto bin_of = [&](const Eigen::Vector2d& p) {
    const double a = std::atan2(p.y() - centre_px.y(), p.x() - centre_px.x());
    return std::clamp(static_cast<int>((a + kPi) / (2 * kPi) * kBins), 0, kBins - 1);
  };
  auto sample = [&](const Eigen::Vector2d& q, std::uint8_t want, double* v) {
    const int m = static_cast<int>(std::lround(q.x())), n = static_cast<int>(std::lround(q.y()));
    if (m < 0 || n < 0 || m >= w || n >= h || labels.at<std::uint8_t>(n, m) != want) return false;
    *v = PixelValue(image, m, n);
    return true;
  };
  // Samples per bin: inside at depths 2..6, outside at 2..6.
  std::vector<std::array<std::vector<double>, 5>> inside(kBins);
  std::vector<std::vector<double>> outside(kBins);
  for (size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].flag != PointFlag::kKept || (windows[i].dm == 0 && windows[i].dn == 0)) continue;
    const Eigen::Vector2d u = (pts[i].pixel - centre_px).normalized();
    const int b = bin_of(pts[i].pixel);
    for (int d = 2; d <= 6; ++d) {
      double v = 0;
      if (sample(pts[i].pixel - d * u, kDisk, &v)) inside[static_cast<size_t>(b)][static_cast<size_t>(d - 2)].push_back(v);
      if (sample(pts[i].pixel + d * u, kSpace, &v)) outside[static_cast<size_t>(b)].push_back(v);
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> a_coef(kBins, std::nan("")), b_coef(kBins, std::nan("")), out_level(kBins, std::nan(""));
  for (int b = 0; b < kBins; ++b) {
    // Least squares of the five medians on sqrt(depth).
    double s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int d = 2; d <= 6; ++d) {
      const auto& v = inside[static_cast<size_t>(b)][static_cast<size_t>(d - 2)];
      if (v.size() < 3) continue;
      const double x = std::sqrt(static_cast<double>(d)), y = median(v);
      s1 += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    if (s1 >= 3 && outside[static_cast<size_t>(b)].size() >= 5) {
      const double det = s1 * sxx - sx * sx;
      b_coef[static_cast<size_t>(b)] = (s1 * sxy - sx * sy) / det;
      a_coef[static_cast<size_t>(b)] = (sy - b_coef[static_cast<size_t>(b)] * sx) / s1;
      out_level[static_cast<size_t>(b)] = median(outside[static_cast<size_t>(b)]);
    }
  }
  // Mean of A + B sqrt(t) over the depths [t0, t1] a pixel's covered part spans.
  auto mean_level = [](double a, double b, double t0, double t1) {
    t0 = std::max(0.0, t0);
    if (t1 <= t0 + 1e-9) return a + b * std::sqrt(std::max(0.0, t0));
    return a + b * (2.0 / 3.0) * (std::pow(t1, 1.5) - std::pow(t0, 1.5)) / (t1 - t0);
  };
  for (size_t i = 0; i < pts.size(); ++i) {
    const AreaWindow& win = windows[i];
    if (pts[i].flag != PointFlag::kKept || (win.dm == 0 && win.dn == 0)) continue;
    const int b = bin_of(pts[i].pixel);
    const double a = a_coef[static_cast<size_t>(b)], bb = b_coef[static_cast<size_t>(b)], lo = out_level[static_cast<size_t>(b)];
    if (!std::isfinite(a) || !std::isfinite(bb) || !std::isfinite(lo)) continue;
    const Eigen::Vector2d step(win.dm, win.dn);
    const Eigen::Vector2d u = (pts[i].pixel - centre_px).normalized();
    const double half = 0.5 * (std::abs(u.x()) + std::abs(u.y()));  // half the pixel's extent along u
    Eigen::Vector2d edge = pts[i].pixel;
    for (int iteration = 0; iteration < 2; ++iteration) {
      double sum = 0.0;
      bool ok = true;
      for (int k = win.first; k <= win.last; ++k) {
        const Eigen::Vector2d x(win.m + k * win.dm, win.n + k * win.dn);
        const double depth = (edge - x).dot(u);  // > 0: the pixel centre is inside
        const double l_in = mean_level(a, bb, depth - half, depth + half);
        if (!(l_in - lo > 0)) {
          ok = false;
          break;
        }
        sum += (PixelValue(image, static_cast<int>(x.x()), static_cast<int>(x.y())) - lo) / (l_in - lo);
      }
      if (!ok) break;
      const double along = win.inside_low ? win.first - 0.5 + sum : win.last + 0.5 - sum;
      if (along < win.first - 0.5 || along > win.last + 0.5) break;
      edge = Eigen::Vector2d(win.m, win.n) + along * step;
    }
    pts[i].pixel = edge;
  }
}

// --- outlier rejection (1.6) ------------------------------------------------------------

// Median and 1.4826 x the median absolute deviation: the centre and sigma of
// the clean part of a sample that outliers cannot inflate.
void RobustCentreAndScale(std::vector<double> v, double* centre, double* scale) {
  if (v.empty()) return;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  *centre = *mid;
  for (double& x : v) x = std::abs(x - *centre);
  std::nth_element(v.begin(), mid, v.end());
  *scale = 1.4826 * *mid;
}

}  // namespace

void RejectByRadius16(std::vector<EdgePointRecord>& pts, double r_lo, double r_hi) {
  for (auto& p : pts) {
    if (p.flag != PointFlag::kKept) continue;
    const double r = p.aux_m.norm();
    if (r < r_lo || r > r_hi) p.flag = PointFlag::kRadius16;
  }
}

void RejectByLocalCircle17(std::vector<EdgePointRecord>& pts, double r_o, bool robust) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].flag == PointFlag::kKept) idx.push_back(i);
  if (idx.size() < 10) return;
  std::vector<double> angle(pts.size());
  for (size_t i : idx) angle[i] = std::atan2(pts[i].aux_m.y(), pts[i].aux_m.x());
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return angle[a] < angle[b]; });
  const size_t n = idx.size();
  std::vector<double> g(n, std::nan("")), radius(n, std::nan(""));
  // Neighbours lie within r_o along the curve: search a window of position
  // angle around each point (three copies of the sorted angles handle the
  // wrap), then keep those within r_o.
  double mean_r = 0.0;
  for (size_t i : idx) mean_r += pts[i].aux_m.norm();
  mean_r /= static_cast<double>(n);
  const double window = std::min(kPi, 1.5 * r_o / mean_r);
  std::vector<double> ang3(3 * n);
  for (size_t k = 0; k < n; ++k) {
    ang3[k] = angle[idx[k]] - 2 * kPi;
    ang3[k + n] = angle[idx[k]];
    ang3[k + 2 * n] = angle[idx[k]] + 2 * kPi;
  }
  auto at = [&](size_t k) -> const Eigen::Vector2d& { return pts[idx[k % n]].aux_m; };
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& c = at(i);
    const double a0 = ang3[i + n];
    while (ang3[lo] < a0 - window) ++lo;
    if (hi < lo) hi = lo;
    while (hi < 3 * n && ang3[hi] <= a0 + window) ++hi;
    // Circle x^2 + y^2 + a x + b y + c = 0 in coordinates local to the point, scaled by r_o.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t k = lo; k < hi; ++k) {
      if ((at(k) - c).squaredNorm() >= r_o * r_o) continue;
      ++count;
      const Eigen::Vector2d q = (at(k) - c) / r_o;
      const Eigen::Vector3d row(q.x(), q.y(), 1.0);
      ata += row * row.transpose();
      atb -= row * q.squaredNorm();
    }
    if (count < 5) continue;
    const Eigen::Vector3d sol = ata.ldlt().solve(atb);
    if (!sol.allFinite()) continue;
    const Eigen::Vector2d centre_local = -0.5 * sol.head<2>();
    const double r2 = centre_local.squaredNorm() - sol[2];
    if (!(r2 > 0)) continue;
    const Eigen::Vector2d local_centre = c + r_o * centre_local;
    radius[i] = r_o * std::sqrt(r2);
    // The paper's G: cosine between the directions to (0, 0) and to the local centre.
    const Eigen::Vector2d u = -c, v = local_centre - c;
    g[i] = u.dot(v) / (u.norm() * v.norm());
  }
  auto stats = [](const std::vector<double>& v, double* mean, double* sd) {
    double s = 0, s2 = 0;
    int k = 0;
    for (double x : v)
      if (std::isfinite(x)) s += x, s2 += x * x, ++k;
    *mean = k ? s / k : 0;
    *sd = k > 1 ? std::sqrt(std::max(0.0, s2 / k - *mean * *mean)) : 0;
  };
  double g_mean = 0, g_sd = 0, r_mean = 0, r_sd = 0;
  stats(g, &g_mean, &g_sd);
  stats(radius, &r_mean, &r_sd);
  if (robust) {
    std::vector<double> gf, rf;
    for (size_t i = 0; i < n; ++i)
      if (std::isfinite(g[i])) gf.push_back(g[i]), rf.push_back(radius[i]);
    RobustCentreAndScale(gf, &g_mean, &g_sd);
    RobustCentreAndScale(rf, &r_mean, &r_sd);
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(g[i])) continue;
    if (std::abs(g[i] - g_mean) > 3 * g_sd || std::abs(radius[i] - r_mean) > 3 * r_sd) pts[idx[i]].flag = PointFlag::kLocalCircle17;
  }
}

void RejectByFourier18(std::vector<EdgePointRecord>& pts, int terms, int passes, bool robust) {
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<size_t> idx;
    for (size_t i = 0; i < pts.size(); ++i)
      if (pts[i].flag == PointFlag::kKept) idx.push_back(i);
    const int cols = 2 * terms + 1;
    if (static_cast<int>(idx.size()) <= 2 * cols) return;
    Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(cols, cols);
    Eigen::VectorXd atb = Eigen::VectorXd::Zero(cols);
    std::vector<double> phi(idx.size()), r(idx.size());
    auto basis = [&](double a) {
      Eigen::VectorXd row(cols);
      row[0] = 1.0;
      for (int k = 1; k <= terms; ++k) row[2 * k - 1] = std::cos(k * a), row[2 * k] = std::sin(k * a);
      return row;
    };
    for (size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector2d& p = pts[idx[k]].aux_m;
      phi[k] = std::atan2(p.y(), p.x());
      r[k] = p.norm();
      const Eigen::VectorXd row = basis(phi[k]);
      ata += row * row.transpose();
      atb += row * r[k];
    }
    const Eigen::VectorXd coef = ata.ldlt().solve(atb);
    std::vector<double> d(idx.size());
    double s = 0, s2 = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      d[k] = r[k] - basis(phi[k]).dot(coef);
      s += d[k];
      s2 += d[k] * d[k];
    }
    double mean = s / static_cast<double>(idx.size());
    double sd = std::sqrt(std::max(0.0, s2 / static_cast<double>(idx.size()) - mean * mean));
    if (robust) RobustCentreAndScale(d, &mean, &sd);
    int rejected = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      if (std::abs(d[k] - mean) > 3 * sd) {
        pts[idx[k]].flag = PointFlag::kFourier18;
        ++rejected;
      }
    }
    if (rejected == 0) return;
  }
}

namespace {

// --- corrections (1.8) ---------------------------------------------------------------

// Tilt alpha of a cone of half-angle theta whose cut with the plane at
// distance d has its centre at x: x = d sin 2a / (cos 2theta + cos 2a).
double ConeTiltFromCentre(double x, double d, double theta) {
  const double phase = std::atan2(x, d);
  return 0.5 * (phase + std::asin(std::clamp(x * std::cos(2 * theta) / std::hypot(d, x), -1.0, 1.0)));
}

// Distance D of the satellite (along its nominal direction) at which the limb's
// angular semi-axis equals `angular` (semi-axis over the distance to plane (6)).
double DistanceFromAngularSemiAxis(const BodyEllipsoid& body, const Eigen::Vector3d& p0_nominal, double angular, bool major) {
  auto g = [&](double dist) {
    const Eigen::Vector3d p = p0_nominal.normalized() * dist;
    const ReferenceEllipse r = ReferenceEllipse::Compute(body, p);
    return (major ? r.semi_major_m : r.semi_minor_m) / r.S().dot(p);
  };
  double lo = 1.0001 * body.equatorial_radius_m(), hi = 100.0 * p0_nominal.norm();
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > angular ? lo : hi) = mid;  // g decreases with distance
  }
  return 0.5 * (lo + hi);
}

}  // namespace

Corrections ComputeCorrections(const Ellipse& e, bool tilt_fixed, const Eigen::Vector3d& p0, const ReferenceEllipse& ref,
                               const BodyEllipsoid& apparent) {
  Corrections c;
  const double plane_distance_m = ref.S().dot(p0);
  const double theta_x = std::atan(ref.semi_major_m / plane_distance_m), theta_y = std::atan(ref.semi_minor_m / plane_distance_m);
  c.pitch_arcsec = ArcsecFromRad(-ConeTiltFromCentre(e.centre.x(), plane_distance_m, theta_x));
  c.roll_arcsec = ArcsecFromRad(-ConeTiltFromCentre(e.centre.y(), plane_distance_m, theta_y));
  c.yaw_arcsec = ArcsecFromRad(tilt_fixed ? 0.0 : e.tilt_rad);
  c.pitch_paper_arcsec = ArcsecFromRad(-std::atan(e.centre.x() / p0.norm()));
  c.roll_paper_arcsec = ArcsecFromRad(-std::atan(e.centre.y() / p0.norm()));
  const double d_major = DistanceFromAngularSemiAxis(apparent, p0, e.semi_major / plane_distance_m, true);
  const double d_minor = DistanceFromAngularSemiAxis(apparent, p0, e.semi_minor / plane_distance_m, false);
  c.altitude_m = 0.5 * (d_major + d_minor) - p0.norm();
  c.altitude_paper_m = p0.norm() * (0.5 * (ref.semi_major_m / e.semi_major + ref.semi_minor_m / e.semi_minor) - 1.0);
  c.scale_epsilon = (e.semi_major / e.semi_minor) / ref.AxisRatio();
  return c;
}

namespace {

Eigen::Vector2d TwinOnReference(const Eigen::Vector2d& p, const Ellipse& fitted, const ReferenceEllipse& ref) {
  // (22): undo the fitted centre and tilt, rescale each axis to the reference.
  const double c = std::cos(fitted.tilt_rad), s = std::sin(fitted.tilt_rad);
  const Eigen::Vector2d d = p - fitted.centre;
  return {(d.x() * c + d.y() * s) * ref.semi_major_m / fitted.semi_major,
          (d.y() * c - d.x() * s) * ref.semi_minor_m / fitted.semi_minor};
}

GeoreferencingPolynomial FitPolynomial(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to, int degree) {
  GeoreferencingPolynomial poly;
  poly.degree = degree;
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) poly.exponents.emplace_back(total - j, j);
  poly.unknowns = static_cast<int>(poly.exponents.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : from) mean += p;
  mean /= static_cast<double>(from.size());
  double spread = 0;
  for (const auto& p : from) spread = std::max(spread, (p - mean).cwiseAbs().maxCoeff());
  poly.origin_px = mean;
  poly.scale_px = spread > 0 ? spread : 1.0;
  Eigen::MatrixXd a(static_cast<int>(from.size()), poly.unknowns), b(static_cast<int>(from.size()), 2);
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector2d q = (from[i] - mean) / poly.scale_px;
    for (int k = 0; k < poly.unknowns; ++k)
      a(static_cast<int>(i), k) = std::pow(q.x(), poly.exponents[static_cast<size_t>(k)].first) * std::pow(q.y(), poly.exponents[static_cast<size_t>(k)].second);
    b.row(static_cast<int>(i)) = to[i].transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-10);
  poly.rank = static_cast<int>(svd.rank());
  poly.coefficients = svd.solve(b);  // minimum-norm where rank-deficient
  double sum = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const double e = (poly.Apply(from[i]) - to[i]).norm();
    sum += e * e;
    poly.max_px = std::max(poly.max_px, e);
  }
  poly.rms_px = std::sqrt(sum / static_cast<double>(from.size()));
  return poly;
}

std::optional<Ellipse> FitImageEllipse(const std::vector<Eigen::Vector2d>& px) {
  const auto c = FitConicAlgebraic(px);
  return c ? EllipseFromConic(*c) : std::nullopt;
}

}  // namespace

std::string ToString(EdgeMode mode) {
  switch (mode) {
    case EdgeMode::kPaper: return "paper";
    case EdgeMode::kMarchingSquares: return "marching-squares";
    case EdgeMode::kArea: return "area";
  }
  return "unknown";
}

std::string ToString(PointFlag flag) {
  switch (flag) {
    case PointFlag::kKept: return "kept";
    case PointFlag::kSegmentation: return "segmentation";
    case PointFlag::kRadius16: return "radius16";
    case PointFlag::kLocalCircle17: return "circle17";
    case PointFlag::kFourier18: return "fourier18";
  }
  return "unknown";
}

Eigen::Vector2d GeoreferencingPolynomial::Apply(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d q = (pixel - origin_px) / scale_px;
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (int k = 0; k < unknowns; ++k) {
    const double basis = std::pow(q.x(), exponents[static_cast<size_t>(k)].first) * std::pow(q.y(), exponents[static_cast<size_t>(k)].second);
    out += basis * coefficients.row(k).transpose();
  }
  return out;
}

std::vector<Eigen::Vector2d> DiskReport::KeptAux() const {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : points)
    if (p.flag == PointFlag::kKept) out.push_back(p.aux_m);
  return out;
}

cv::Mat ReadGreyImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such image file");
  cv::Mat im = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (im.empty()) throw InputError(path.string() + ": cannot read the image (expected an 8- or 16-bit PNG or TIFF)");
  if (im.channels() == 3 || im.channels() == 4) cv::cvtColor(im, im, im.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  if (im.depth() != CV_8U && im.depth() != CV_16U)
    throw InputError(path.string() + ": unsupported pixel type (expected 8- or 16-bit unsigned grey)");
  return im;
}

DiskReport RunDiskPipeline(const cv::Mat& image, const ImageMetadata& meta, const DiskPipelineOptions& o) {
  if (image.empty()) throw InputError("empty image");
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U))
    throw InputError("the disk pipeline needs an 8- or 16-bit single-channel image");
  if (image.cols != meta.width_px || image.rows != meta.height_px) {
    std::ostringstream msg;
    msg << meta.source << ": the image is " << image.cols << " x " << image.rows << " px but the metadata says "
        << meta.width_px << " x " << meta.height_px << " (fields 'image.width_px', 'image.height_px')";
    throw InputError(msg.str());
  }
  DiskReport report;
  StageTimer timer(&report.stage_ms);
  const ImagingGeometry geometry = meta.Geometry();
  const BodyEllipsoid apparent(meta.body.equatorial_radius_m() + o.limb_height_m, meta.body.polar_radius_m() + o.limb_height_m,
                               meta.body.name() + (o.limb_height_m > 0 ? "+limb" : ""));
  const Eigen::Vector3d p0 = geometry.satellite().position_in_ecef_m;
  report.reference = ReferenceEllipse::Compute(apparent, p0);
  const ReferenceEllipse& ref = report.reference;
  const double plane_distance_m = ref.S().dot(p0);  // satellite to plane (6)

  // 1. Segmentation.
  const Segmentation seg = Segment(image, meta, geometry, apparent, o);
  report.segmentation = seg.summary;
  timer.Mark("segmentation");

  // 2. Edge points.
  double level = o.edge_mode == EdgeMode::kPaper ? seg.summary.threshold
                                                : 0.5 * (seg.summary.space_level + seg.summary.limb_level);
  if (level == std::floor(level)) level += 0.5;  // never an integer (the paper's remark)
  report.segmentation.edge_level = level;
  // The reference disk centre in pixels (the nominal view of the body centre).
  const Eigen::Vector2d centre_px = geometry.sensor().PixelFromViewDirection(geometry.ecef_from_sensor().transpose() * (-p0))
                                        .value_or(seg.disk_centroid_px);
  const bool local_level = o.edge_mode != EdgeMode::kPaper &&
                           (o.local_level == LocalLevel::kAlways || (o.local_level == LocalLevel::kVisibleOnly && meta.band == Band::kVisible));
  std::vector<AreaWindow> windows;
  report.points = FindEdgePoints(image, seg, meta.scans, o.edge_mode, level, local_level, centre_px, o.min_local_contrast,
                                 o.edge_mode == EdgeMode::kPaper ? nullptr : &windows);
  // One profile for the whole limb in infrared (its brightness does not depend
  // on position angle, and per-sector profiles would add noise with a cos 2phi
  // part that the tilt picks up); per 10 deg in visible bands, where it does.
  if (o.edge_mode == EdgeMode::kArea && o.limb_profile)
    RefineAreaEdges(report.points, windows, image, seg.labels, centre_px, meta.band == Band::kVisible ? 36 : 1);
  timer.Mark("edge_points");

  // 3. Auxiliary plane.
  for (auto& p : report.points) {
    const auto q = geometry.AuxFromPixel(p.pixel);
    if (q) {
      p.aux_m = *q;
    } else {
      p.flag = PointFlag::kSegmentation;
    }
  }
  timer.Mark("aux_plane");

  // 4. Outliers: (16), (17), (18).
  const double r_c = plane_distance_m * std::tan(o.apriori_pointing_rad);
  const double rel = o.distance_uncertainty_m / p0.norm();
  const double r_lo = ref.semi_minor_m * (1 - rel) - r_c, r_hi = ref.semi_major_m * (1 + rel) + r_c;
  // Candidates the segmentation rejected are kept for the record only near the limb.
  std::erase_if(report.points, [&](const EdgePointRecord& p) {
    const double r = p.aux_m.norm();
    return p.flag == PointFlag::kSegmentation && (r < r_lo || r > r_hi);
  });
  RejectByRadius16(report.points, r_lo, r_hi);
  // Pixel size at the limb in metres on the plane: spacing of neighbouring pixels' aux points.
  const Eigen::Vector2d probe = geometry.sensor().PixelFromViewDirection(geometry.ecef_from_sensor().transpose() *
                                                                         (ref.aux_from_ecef.transpose() * Eigen::Vector3d(ref.semi_major_m, 0, 0) - p0))
                                    .value_or(Eigen::Vector2d(meta.width_px / 2.0, meta.height_px / 2.0));
  const auto q0 = geometry.AuxFromPixel(probe), q1 = geometry.AuxFromPixel(probe + Eigen::Vector2d(1, 0));
  const double pixel_m = (q0 && q1) ? (*q1 - *q0).norm() : 1.0;
  RejectByLocalCircle17(report.points, o.neighbourhood_px * pixel_m, o.robust_statistics);
  RejectByFourier18(report.points, o.fourier_terms, o.fourier_passes, o.robust_statistics);
  timer.Mark("outliers");
  for (PointFlag f : {PointFlag::kKept, PointFlag::kSegmentation, PointFlag::kRadius16, PointFlag::kLocalCircle17, PointFlag::kFourier18})
    report.counts[f] = 0;
  for (const auto& p : report.points) ++report.counts[p.flag];
  const long long kept = report.counts[PointFlag::kKept];
  if (kept < o.min_points) {
    std::ostringstream msg;
    msg << meta.source << ": too few edge points: " << kept << " kept of " << report.points.size() << " found (need "
        << o.min_points << "); is the disk in the frame and lit?";
    throw DiskPipelineError(msg.str());
  }

  // 5. Ellipse.
  EllipseFitOptions fo;
  fo.known_axis_ratio = ref.AxisRatio();
  fo.min_coverage_for_tilt_rad = o.min_coverage_for_tilt_rad;
  const std::vector<Eigen::Vector2d> kept_aux = report.KeptAux();
  report.fit = FitEllipse(kept_aux, o.fit_method, fo);
  if (!report.fit.ok) throw DiskPipelineError(meta.source + ": the ellipse fit failed: " + report.fit.message);
  const Ellipse& e = report.fit.ellipse;
  for (auto& p : report.points) p.residual_m = SampsonDistance(e, p.aux_m);
  timer.Mark("ellipse_fit");

  // 6. Corrections.
  report.corrections = ComputeCorrections(e, report.fit.tilt_fixed, p0, ref, apparent);
  Corrections& c = report.corrections;

  // Control points (22) and the geo-referencing polynomial: observed pixel ->
  // the pixel its twin on the reference ellipse has in the nominal geometry.
  std::vector<Eigen::Vector2d> from, to, kept_px;
  for (const auto& p : report.points) {
    if (p.flag != PointFlag::kKept) continue;
    kept_px.push_back(p.pixel);
    const auto twin_px = geometry.PixelFromAux(TwinOnReference(p.aux_m, e, ref));
    if (!twin_px) continue;
    from.push_back(p.pixel);
    to.push_back(*twin_px);
  }
  report.polynomial = FitPolynomial(from, to, o.polynomial_degree);
  // Image-space ellipses (the limb in pixels is close to, not exactly, an ellipse).
  if (const auto fe = FitImageEllipse(kept_px)) report.fitted_image_px = *fe;
  std::vector<Eigen::Vector2d> ref_px;
  for (const auto& x : LimbTangencyPoints(apparent, p0, 720)) {
    const auto px = geometry.sensor().PixelFromViewDirection(geometry.ecef_from_sensor().transpose() * (x - p0));
    if (px) ref_px.push_back(*px);
  }
  if (const auto re = FitImageEllipse(ref_px)) report.reference_image_px = *re;
  c.centre_shift_px = (report.fitted_image_px.centre - report.reference_image_px.centre).norm();
  timer.Mark("corrections");
  return report;
}

namespace {
nlohmann::ordered_json EllipseJson(const Ellipse& e, const std::string& unit) {
  return {{"centre_" + unit, {e.centre.x(), e.centre.y()}}, {"semi_major_" + unit, e.semi_major},
          {"semi_minor_" + unit, e.semi_minor}, {"tilt_deg", DegFromRad(e.tilt_rad)}};
}
}  // namespace

std::string DiskReportToJson(const DiskReport& r, const ImageMetadata& meta, const DiskPipelineOptions& o, const std::string& image_path,
                             const std::string& points_path) {
  nlohmann::ordered_json j;
  j["format"] = "limbus-disk-report";
  j["version"] = 1;
  j["limbus_version"] = Version();
  j["image"] = image_path;
  j["metadata"] = meta.source;
  if (!points_path.empty()) j["points_file"] = points_path;
  j["options"] = {{"edge_mode", ToString(o.edge_mode)},
                  {"fit_method", ToString(o.fit_method)},
                  {"apriori_pointing_arcsec", ArcsecFromRad(o.apriori_pointing_rad)},
                  {"distance_uncertainty_m", o.distance_uncertainty_m},
                  {"neighbourhood_px", o.neighbourhood_px},
                  {"fourier_terms", o.fourier_terms},
                  {"limb_height_m", o.limb_height_m},
                  {"polynomial_degree", o.polynomial_degree}};
  const auto& s = r.segmentation;
  j["segmentation"] = {{"eta_model", s.eta_model}, {"eta_used", s.eta_used}, {"lit_share_model", s.lit_share_model},
                       {"epsilon", s.epsilon}, {"b_min", s.b_min}, {"b_max", s.b_max}, {"threshold", s.threshold},
                       {"space_level", s.space_level}, {"limb_level", s.limb_level}, {"edge_level", s.edge_level},
                       {"disk_pixels", s.disk_pixels}, {"flagged_pixels", s.flagged_pixels}};
  nlohmann::ordered_json counts;
  counts["found"] = r.points.size();
  for (PointFlag f : {PointFlag::kKept, PointFlag::kSegmentation, PointFlag::kRadius16, PointFlag::kLocalCircle17, PointFlag::kFourier18})
    counts[ToString(f)] = r.counts.count(f) ? r.counts.at(f) : 0;
  j["points"] = counts;
  nlohmann::ordered_json fit;
  fit["method"] = ToString(r.fit.method);
  fit["ellipse_aux"] = EllipseJson(r.fit.ellipse, "m");
  fit["rms_residual_m"] = r.fit.rms_residual;
  fit["tilt_fixed"] = r.fit.tilt_fixed;
  fit["coverage_deg"] = DegFromRad(r.fit.coverage_rad);
  if (!r.fit.message.empty()) fit["note"] = r.fit.message;
  if (r.fit.covariance) {
    const auto& cov = *r.fit.covariance;
    fit["sigma"] = {{"centre_x_m", std::sqrt(cov(0, 0))}, {"centre_y_m", std::sqrt(cov(1, 1))},
                    {"semi_major_m", std::sqrt(cov(2, 2))}, {"semi_minor_m", std::sqrt(cov(3, 3))},
                    {"tilt_arcsec", ArcsecFromRad(std::sqrt(cov(4, 4)))}};
  }
  j["fit"] = fit;
  j["fitted_ellipse_aux"] = EllipseJson(r.fit.ellipse, "m");
  j["reference_ellipse_aux"] = EllipseJson(Ellipse{Eigen::Vector2d::Zero(), r.reference.semi_major_m, r.reference.semi_minor_m, 0.0}, "m");
  j["fitted_ellipse_image"] = EllipseJson(r.fitted_image_px, "px");
  j["reference_ellipse_image"] = EllipseJson(r.reference_image_px, "px");
  const auto& c = r.corrections;
  j["corrections"] = {{"pitch_arcsec", c.pitch_arcsec}, {"roll_arcsec", c.roll_arcsec}, {"yaw_arcsec", c.yaw_arcsec},
                      {"altitude_m", c.altitude_m}, {"scale_epsilon", c.scale_epsilon}};
  j["paper_corrections"] = {{"pitch_arcsec", c.pitch_paper_arcsec}, {"roll_arcsec", c.roll_paper_arcsec},
                            {"altitude_m", c.altitude_paper_m}};
  j["centre_shift_px"] = c.centre_shift_px;
  const auto& p = r.polynomial;
  nlohmann::ordered_json terms = nlohmann::ordered_json::array();
  for (int k = 0; k < p.unknowns; ++k)
    terms.push_back({{"i", p.exponents[static_cast<size_t>(k)].first}, {"j", p.exponents[static_cast<size_t>(k)].second},
                     {"column", p.coefficients(k, 0)}, {"line", p.coefficients(k, 1)}});
  j["polynomial"] = {{"degree", p.degree}, {"unknowns", p.unknowns}, {"rank", p.rank},
                     {"origin_px", {p.origin_px.x(), p.origin_px.y()}}, {"scale_px", p.scale_px},
                     {"maps", "observed (column, line) -> reference (column, line); monomials of ((m, n) - origin) / scale"},
                     {"terms", terms}, {"residual_rms_px", p.rms_px}, {"residual_max_px", p.max_px}};
  nlohmann::ordered_json timing;
  double total = 0;
  for (const auto& [stage, ms] : r.stage_ms) timing[stage] = ms, total += ms;
  timing["total"] = total;
  j["time_ms"] = timing;
  return j.dump(2) + "\n";
}

void WritePointsCsv(const DiskReport& r, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write the points file");
  out << "column,line,aux_x_m,aux_y_m,flag,residual_m\n" << std::setprecision(10);
  for (const auto& p : r.points)
    out << p.pixel.x() << ',' << p.pixel.y() << ',' << p.aux_m.x() << ',' << p.aux_m.y() << ',' << ToString(p.flag) << ','
        << p.residual_m << '\n';
  if (!out) throw InputError(path.string() + ": writing the points file failed");
}

}  // namespace limbus
