#include "limbus/landmarks/shoreline_chips.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include <Eigen/Dense>

#include "landmarks/normal_table.h"
#include "limbus/common/errors.h"
#include "limbus/geometry/sun.h"

namespace limbus {

namespace {

void CheckRange(const char* name, double value, double lo, double hi, bool open_lo = false) {
  const bool ok = std::isfinite(value) && (open_lo ? value > lo : value >= lo) && value <= hi;
  if (!ok)
    throw InputError(std::string("landmarks: ") + name + " must be in " + (open_lo ? "(" : "[") + std::to_string(lo) +
                     ", " + std::to_string(hi) + "], got " + std::to_string(value));
}

// A coast in pixels, resampled every pixel along its length, with the
// longitude/latitude of each sample.
struct PixelRun {
  std::vector<Eigen::Vector2d> px, lon_lat_deg;
  bool closed = false;
  int level = 1;
};

// The shoreline's visible, in-image stretches as pixel runs (a run breaks
// where a vertex is hidden, off the sensor, off the image or a jump away).
void ProjectShoreline(const Shoreline& shore, const ImagingGeometry& geometry, const ImageMetadata& meta,
                      double margin_px, std::vector<PixelRun>* runs) {
  std::vector<Eigen::Vector2d> px, ll;
  const auto flush = [&](bool closed) {
    if (px.size() >= 2) {
      PixelRun run;
      run.closed = closed;
      run.level = shore.level;
      run.px.push_back(px.front());
      run.lon_lat_deg.push_back(ll.front());
      // Samples 1 px apart as the crow flies (a divider walked along the
      // coast): wiggles under a pixel, which the image averages, are cut
      // across instead of followed.
      for (size_t i = 1; i < px.size(); ++i) {
        const Eigen::Vector2d d = px[i] - px[i - 1];
        const double dd = d.squaredNorm();
        if (dd == 0.0) continue;
        for (double t_from = 0.0;;) {
          const Eigen::Vector2d f = px[i - 1] - run.px.back();
          const double b = f.dot(d), c = f.squaredNorm() - 1.0, disc = b * b - dd * c;
          if (disc < 0.0) break;
          const double t = (-b + std::sqrt(disc)) / dd;  // where the walk leaves the unit circle
          if (t < t_from || t > 1.0) break;
          run.px.push_back(px[i - 1] + t * d);
          run.lon_lat_deg.push_back(ll[i - 1] + t * (ll[i] - ll[i - 1]));
          t_from = t;
        }
      }
      if (run.px.size() >= 2) runs->push_back(std::move(run));
    }
    px.clear();
    ll.clear();
  };
  bool broken = false;
  for (const Eigen::Vector2d& v : shore.lon_lat_deg) {
    const PixelLookup look = geometry.PixelFromGeodetic({RadFromDeg(v.x()), RadFromDeg(v.y()), 0.0});
    const Eigen::Vector2d& p = look.pixel;
    const bool inside = look.visibility == Visibility::kVisible && p.x() >= -margin_px && p.y() >= -margin_px &&
                        p.x() <= meta.width_px - 1 + margin_px && p.y() <= meta.height_px - 1 + margin_px;
    if (!inside || (!px.empty() && (p - px.back()).norm() > 20.0)) {
      broken = true;
      flush(false);
      if (!inside) continue;
    }
    px.push_back(p);
    ll.push_back(v);
  }
  flush(shore.closed && !broken);
}

// A chip's coast as segments, each kept as its start, unit tangent and
// length: the distance searches need no division or root per segment.
class Segments {
 public:
  Segments(const std::vector<Eigen::Vector2d>& poly, bool closed) : closed_(closed) {
    for (size_t j = 0; j + 1 < poly.size(); ++j) {
      const Eigen::Vector2d e = poly[j + 1] - poly[j];
      const double len = e.norm();
      start_.push_back(poly[j]);
      tangent_.push_back(len > 0 ? Eigen::Vector2d(e / len) : Eigen::Vector2d(1, 0));
      length_.push_back(len);
    }
  }
  int size() const { return static_cast<int>(start_.size()); }
  bool closed() const { return closed_; }
  Eigen::Vector2d Lo(int j) const { return start_[Index(j)].cwiseMin(End(j)); }
  Eigen::Vector2d Hi(int j) const { return start_[Index(j)].cwiseMax(End(j)); }
  // The offset of q from segment j's nearest point; returns its squared length.
  double Offset(int j, const Eigen::Vector2d& q, Eigen::Vector2d* off) const {
    const size_t k = Index(j);
    const Eigen::Vector2d rel = q - start_[k];
    *off = rel - std::clamp(rel.dot(tangent_[k]), 0.0, length_[k]) * tangent_[k];
    return off->squaredNorm();
  }
  // +1 when an offset from segment j lies on its left (the side of the normal (-t_y, t_x)), else -1.
  double Side(int j, const Eigen::Vector2d& off) const {
    const Eigen::Vector2d& t = tangent_[Index(j)];
    return t.x() * off.y() - t.y() * off.x() >= 0.0 ? 1.0 : -1.0;
  }
  Eigen::Vector2d Normal(int j) const { return {-tangent_[Index(j)].y(), tangent_[Index(j)].x()}; }

 private:
  size_t Index(int j) const { return static_cast<size_t>(j); }
  Eigen::Vector2d End(int j) const { return start_[Index(j)] + length_[Index(j)] * tangent_[Index(j)]; }
  std::vector<Eigen::Vector2d> start_, tangent_;
  std::vector<double> length_;
  bool closed_ = false;
};

// The nearest point of segments [first, last) to q (indices taken modulo
// the segment count for a closed coast): signed distance (positive on the
// left of the run), the unit gradient of the distance, and the segment.
struct Nearest {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  int segment = -1;
};

Nearest NearestOnPolyline(const Segments& segs, const Eigen::Vector2d& q, int first, int last) {
  const int segments = segs.size();
  if (!segs.closed()) first = std::max(first, 0), last = std::min(last, segments);
  if (segs.closed() && last - first >= segments) first = 0, last = segments;
  Nearest best;
  double best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_off, off;
  for (int i = first; i < last; ++i) {
    const int j = segs.closed() ? ((i % segments) + segments) % segments : i;
    const double d2 = segs.Offset(j, q, &off);
    if (d2 < best_d2) best_d2 = d2, best.segment = j, best_off = off;
  }
  if (best.segment < 0) return best;
  const double side = segs.Side(best.segment, best_off);
  best.distance = side * std::sqrt(best_d2);
  best.gradient = best_d2 > 1e-18 ? Eigen::Vector2d(side * best_off / std::sqrt(best_d2)) : segs.Normal(best.segment);
  return best;
}

// The signed distance to a chip's coast and the nearest segment at each whole
// pixel of a box around it: exact within `exact_reach` of the coast (each
// segment rasterised over its own neighbourhood); farther out only the side
// of a near segment (distance +-infinity, no segment), the segment handed
// on from the exact band outwards. The coarse search's step of 1 px blur is
// flat there (Phi(4.5) = 1 - 3e-6).
struct DistanceField {
  Eigen::Vector2i lo = Eigen::Vector2i::Zero();
  int w = 0, h = 0;
  std::vector<double> distance;
  std::vector<int> segment;

  DistanceField(const Segments& coast, double exact_reach, double reach, int depth) {
    Eigen::Vector2d bl = coast.Lo(0), bh = coast.Hi(0);
    for (int j = 1; j < coast.size(); ++j) bl = bl.cwiseMin(coast.Lo(j)), bh = bh.cwiseMax(coast.Hi(j));
    lo = Eigen::Vector2i(static_cast<int>(std::floor(bl.x() - reach)), static_cast<int>(std::floor(bl.y() - reach)));
    w = static_cast<int>(std::ceil(bh.x() + reach)) - lo.x() + 1;
    h = static_cast<int>(std::ceil(bh.y() + reach)) - lo.y() + 1;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    distance.assign(static_cast<size_t>(w) * h, kInf);
    segment.assign(static_cast<size_t>(w) * h, -1);
    std::vector<double> d2(distance.size(), kInf);
    Eigen::Vector2d off;
    for (int j = 0; j < coast.size(); ++j) {
      const Eigen::Vector2d a = coast.Lo(j), b = coast.Hi(j);
      for (int y = std::max(0, static_cast<int>(std::ceil(a.y() - exact_reach)) - lo.y());
           y <= std::min(h - 1, static_cast<int>(std::floor(b.y() + exact_reach)) - lo.y()); ++y)
        for (int x = std::max(0, static_cast<int>(std::ceil(a.x() - exact_reach)) - lo.x());
             x <= std::min(w - 1, static_cast<int>(std::floor(b.x() + exact_reach)) - lo.x()); ++x) {
          const size_t at = static_cast<size_t>(y) * w + x;
          const double dd = coast.Offset(j, Eigen::Vector2d(lo.x() + x, lo.y() + y), &off);
          if (dd < d2[at]) {
            d2[at] = dd;
            segment[at] = j;
            distance[at] = coast.Side(j, off);  // the root once, below
          }
        }
    }
    for (size_t at = 0; at < d2.size(); ++at)
      if (d2[at] <= exact_reach * exact_reach) distance[at] *= std::sqrt(d2[at]);
    SpreadSides(coast, d2, exact_reach * exact_reach, depth);
  }
  size_t At(const Eigen::Vector2i& p) const { return static_cast<size_t>(p.y() - lo.y()) * w + (p.x() - lo.x()); }

 private:
  // Cells farther than the exact reach from every segment that looked at them
  // may have another nearest segment: each takes the segment of the exact
  // band's cell it is reached from (breadth first, 4-connected, up to
  // `depth` steps) and the side of that segment's line, which beyond an end
  // of the coast continues it. Cells not reached stay +infinity.
  void SpreadSides(const Segments& coast, const std::vector<double>& d2, double exact_reach2, int depth) {
    std::vector<int> label(segment);
    std::vector<Eigen::Vector2i> queue;  // (x, y) in the box
    queue.reserve(distance.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t at = static_cast<size_t>(y) * w + x;
        if (d2[at] <= exact_reach2)
          queue.emplace_back(x, y);
        else
          label[at] = -1, segment[at] = -1;
      }
    Eigen::Vector2d off;
    size_t head = 0;
    for (int step = 0; step < depth && head < queue.size(); ++step) {
      for (const size_t layer_end = queue.size(); head < layer_end; ++head) {
        const Eigen::Vector2i c = queue[head];
        const int from = label[static_cast<size_t>(c.y()) * w + c.x()];
        const auto visit = [&](int xx, int yy) {
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) return;
          const size_t n = static_cast<size_t>(yy) * w + xx;
          if (label[n] >= 0) return;
          label[n] = from;
          coast.Offset(from, Eigen::Vector2d(lo.x() + xx, lo.y() + yy), &off);
          distance[n] = coast.Side(from, off) * std::numeric_limits<double>::infinity();
          queue.emplace_back(xx, yy);
        };
        visit(c.x() - 1, c.y()), visit(c.x() + 1, c.y()), visit(c.x(), c.y() - 1), visit(c.x(), c.y() + 1);
      }
    }
    for (size_t at = 0; at < label.size(); ++at)
      if (label[at] < 0) distance[at] = std::numeric_limits<double>::infinity();
  }
};

struct ChipPixels {
  std::vector<Eigen::Vector2i> at;  // (column, line)
  std::vector<double> value;
  std::vector<int> hint;                                 // the nearest segment at the last evaluation
  Eigen::Vector2d hint_shift = Eigen::Vector2d::Zero();  // that evaluation's shift
};

// The fit of one chip's step (see the header), on its pixels and its coast.
struct StepFit {
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  double a = 0.0, b = 0.0, blur = 1.0;
  double rms = 0.0, r2 = 0.0, correlation = 1.0;
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  bool converged = false;
  // The coarse search's best R^2 and contrast-to-noise; `fitted` false: too
  // low for a fit (half the acceptance thresholds).
  double coarse_r2 = 0.0, coarse_snr = 0.0;
  bool fitted = false;
};

// Residuals, Jacobian (rows: d model / d (sx, sy, a, b, blur)) and cost at x;
// each pixel's nearest segment looked for near its last one, within twice
// the shift's change (1 px segments) and 3 more.
double Evaluate(ChipPixels* pix, const Segments& coast, const Eigen::Matrix<double, 5, 1>& x, Eigen::VectorXd* residual,
                Eigen::MatrixXd* jacobian) {
  const size_t n = pix->at.size();
  residual->resize(static_cast<Eigen::Index>(n));
  jacobian->resize(static_cast<Eigen::Index>(n), 5);
  const Eigen::Vector2d s(x[0], x[1]);
  const NormalTable& normal = NormalTable::Get();
  const int window = 3 + static_cast<int>(std::ceil(2.0 * (s - pix->hint_shift).norm()));
  pix->hint_shift = s;
  double cost = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const int hint = pix->hint[i];
    const Nearest near = NearestOnPolyline(coast, pix->at[i].cast<double>() - s, hint - window, hint + window + 1);
    pix->hint[i] = near.segment;
    const double u = near.distance / x[4];
    double cdf, pdf;
    normal.At(u, &cdf, &pdf);
    const double r = pix->value[i] - x[2] - x[3] * cdf;
    (*residual)[static_cast<Eigen::Index>(i)] = r;
    cost += r * r;
    const double k = -x[3] * pdf / x[4];
    jacobian->row(static_cast<Eigen::Index>(i)) << k * near.gradient.x(), k * near.gradient.y(), 1.0, cdf, k * u;
  }
  return cost;
}

// Whole-pixel shifts within the window, the step's R^2 at each (blur 1 px)
// from the distance field; a faint pull toward no shift picks one point of a
// straight coast's ridge.
struct Coarse {
  Eigen::Vector2i shift = Eigen::Vector2i::Zero();
  double r2 = 0.0, snr = 0.0;  // at that shift
};

Coarse CoarseShift(const ChipPixels& pix, const DistanceField& field, int search) {
  double sum_i = 0.0, sum_ii = 0.0;
  for (double v : pix.value) sum_i += v, sum_ii += v * v;
  const double n = static_cast<double>(pix.value.size());
  const double var_i = sum_ii - sum_i * sum_i / n;
  const NormalTable& normal = NormalTable::Get();
  std::vector<double> cdf(field.distance.size());
  for (size_t i = 0; i < cdf.size(); ++i) {
    const double d = field.distance[i];
    double unused;
    normal.At(d, &cdf[i], &unused);
  }
  double best = -1.0;
  Coarse coarse;
  const auto try_shift = [&](int sx, int sy) {
    double sm = 0.0, smm = 0.0, sim = 0.0;
    for (size_t i = 0; i < pix.at.size(); ++i) {
      const double m = cdf[field.At(pix.at[i] - Eigen::Vector2i(sx, sy))];
      sm += m, smm += m * m, sim += pix.value[i] * m;
    }
    const double var_m = smm - sm * sm / n, cov = sim - sum_i * sm / n;
    const double r2 = var_m > 1e-12 && var_i > 0 ? cov * cov / (var_m * var_i) : 0.0;
    const double score = r2 - 1e-3 * (sx * sx + sy * sy) / (search * search);
    if (score > best) {
      best = score;
      coarse.shift = Eigen::Vector2i(sx, sy);
      coarse.r2 = r2;
      coarse.snr = var_m > 1e-12 && r2 < 1.0 ? std::abs(cov / var_m) / std::sqrt(var_i * (1.0 - r2) / n) : 0.0;
    }
  };
  // Every second pixel, then the best one's neighbours: the step's R^2 is a
  // hill some 3 px wide (the model's blur of 1 px and the image's).
  for (int sy = -search; sy <= search; sy += 2)
    for (int sx = -search; sx <= search; sx += 2) try_shift(sx, sy);
  const Eigen::Vector2i centre = coarse.shift;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const Eigen::Vector2i s2 = centre + Eigen::Vector2i(dx, dy);
      if ((dx != 0 || dy != 0) && s2.cwiseAbs().maxCoeff() <= search) try_shift(s2.x(), s2.y());
    }
  return coarse;
}

// The correlation of neighbouring residuals along lines and along columns,
// as the factor by which it inflates the variance of a mean.
double CorrelationInflation(const ChipPixels& pix, const Eigen::VectorXd& r) {
  Eigen::Vector2i lo = pix.at.front(), hi = pix.at.front();
  for (const Eigen::Vector2i& a : pix.at) lo = lo.cwiseMin(a), hi = hi.cwiseMax(a);
  const int w = hi.x() - lo.x() + 2, h = hi.y() - lo.y() + 2;
  std::vector<int> index(static_cast<size_t>(w) * h, -1);
  for (size_t i = 0; i < pix.at.size(); ++i)
    index[static_cast<size_t>(pix.at[i].y() - lo.y()) * w + (pix.at[i].x() - lo.x())] = static_cast<int>(i);
  double factor = 1.0;
  for (const Eigen::Vector2i& step : {Eigen::Vector2i(1, 0), Eigen::Vector2i(0, 1)}) {
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (size_t i = 0; i < pix.at.size(); ++i) {
      const Eigen::Vector2i q = pix.at[i] - lo + step;
      const int j = index[static_cast<size_t>(q.y()) * w + q.x()];
      if (j < 0) continue;
      sab += r[static_cast<Eigen::Index>(i)] * r[j];
      saa += r[static_cast<Eigen::Index>(i)] * r[static_cast<Eigen::Index>(i)];
      sbb += r[j] * r[j];
    }
    const double rho = saa > 0 && sbb > 0 ? std::clamp(sab / std::sqrt(saa * sbb), 0.0, 0.9) : 0.0;
    factor *= (1.0 + rho) / (1.0 - rho);
  }
  return factor;
}

// The step model's own bias budget added to the shift's covariance in the
// directions the chip measures: on a hand-made straight coast without noise
// the fitted edge moves by up to 0.025 px with the coast's sub-pixel phase at
// a blur of 0.7 px (an erf for a pixel-integrated Gaussian edge), 0.012 px at
// 1.5 px.
constexpr double kStepBiasPx = 0.02;

Eigen::Matrix2d WithFloor(const Eigen::Matrix2d& information) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(information);
  Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(0.0);
  for (int i = 0; i < 2; ++i) lambda[i] = lambda[i] / (1.0 + lambda[i] * kStepBiasPx * kStepBiasPx);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

StepFit FitStep(ChipPixels* pix, const Segments& coast, const DistanceField& field, int search, double screen_r2,
                double screen_snr) {
  StepFit fit;
  const Coarse coarse = CoarseShift(*pix, field, search);
  fit.coarse_r2 = coarse.r2, fit.coarse_snr = coarse.snr;
  if (coarse.r2 < screen_r2 || coarse.snr < screen_snr) return fit;  // not worth the fit
  fit.fitted = true;
  const Eigen::Vector2i s0 = coarse.shift;
  Eigen::Matrix<double, 5, 1> x;
  x << s0.x(), s0.y(), 0.0, 0.0, 1.0;
  Eigen::VectorXd r, r_trial;
  Eigen::MatrixXd jac, jac_trial;
  {  // a and b by linear least squares at the coarse shift
    Evaluate(pix, coast, x, &r, &jac);
    Eigen::MatrixXd ab(jac.rows(), 2);
    ab.col(0) = jac.col(2);
    ab.col(1) = jac.col(3);
    const Eigen::Vector2d coef = ab.colPivHouseholderQr().solve(
        Eigen::Map<const Eigen::VectorXd>(pix->value.data(), static_cast<Eigen::Index>(pix->value.size())));
    x[2] = coef[0], x[3] = coef[1];
  }
  double cost = Evaluate(pix, coast, x, &r, &jac);
  double lambda = 1e-3;
  for (int it = 0; it < 40; ++it) {
    const Eigen::Matrix<double, 5, 5> jtj = jac.transpose() * jac;
    Eigen::Matrix<double, 5, 5> damped = jtj;
    damped.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-9);
    // A faint pull to the coarse shift holds what the chip does not
    // determine (the shift along a straight coast) where the search put it.
    const double pull = 1e-6 * (jtj(0, 0) + jtj(1, 1));
    damped.topLeftCorner<2, 2>().diagonal().array() += pull;
    Eigen::Matrix<double, 5, 1> gradient = jac.transpose() * r;
    gradient.head<2>() -= pull * (x.head<2>() - s0.cast<double>());
    Eigen::Matrix<double, 5, 1> step = damped.ldlt().solve(gradient);
    // A trust region of 1 px for the shift: along a nearly straight coast
    // the damping hardly holds it, and the step would run down the coast.
    if (const double moved = step.head<2>().norm(); moved > 1.0) step /= moved;
    Eigen::Matrix<double, 5, 1> trial = x + step;
    trial[4] = std::clamp(trial[4], 0.2, 25.0);
    const double c_trial = Evaluate(pix, coast, trial, &r_trial, &jac_trial);
    if (c_trial < cost) {
      x = trial, cost = c_trial;
      r.swap(r_trial), jac.swap(jac_trial);
      lambda = std::max(lambda / 3.0, 1e-9);
      if (step.head<2>().norm() < 1e-3) {
        fit.converged = true;
        break;
      }
    } else if ((lambda *= 4.0) > 1e6) {
      fit.converged = true;  // no step lowers the cost: a minimum
      break;
    }
  }
  const double n = static_cast<double>(r.size());
  fit.shift = x.head<2>();
  fit.a = x[2], fit.b = x[3], fit.blur = x[4];
  fit.rms = std::sqrt(cost / std::max(1.0, n - 5.0));
  const Eigen::Map<const Eigen::VectorXd> v(pix->value.data(), static_cast<Eigen::Index>(pix->value.size()));
  const double ss_tot = (v.array() - v.mean()).square().sum();
  fit.r2 = ss_tot > 0 ? 1.0 - cost / ss_tot : 0.0;
  fit.correlation = CorrelationInflation(*pix, r);
  // The shift's information: the Schur complement of the nuisances (a, b, blur).
  const Eigen::Matrix<double, 5, 5> jtj = jac.transpose() * jac;
  const Eigen::Matrix3d nn = jtj.bottomRightCorner<3, 3>();
  const Eigen::Matrix<double, 2, 3> sn = jtj.topRightCorner<2, 3>();
  const Eigen::Matrix2d schur = jtj.topLeftCorner<2, 2>() - sn * nn.ldlt().solve(sn.transpose());
  fit.information = WithFloor(schur / (fit.rms * fit.rms * fit.correlation));
  return fit;
}

// Cuts a run into [begin, end) index ranges about chip_length long.
std::vector<std::pair<int, int>> CutRun(int samples, double chip_length) {
  std::vector<std::pair<int, int>> pieces;
  const int len = std::max(2, static_cast<int>(std::lround(chip_length)));
  const int count = std::max(1, static_cast<int>(std::lround(static_cast<double>(samples) / len)));
  for (int k = 0; k < count; ++k) pieces.emplace_back(k * samples / count, (k + 1) * samples / count);
  return pieces;
}

// An island smaller than this (px^2) is no chip (it keeps its neighbours'
// pixels out of theirs all the same).
constexpr double kMinIslandPx2 = 12.0;

double EnclosedAreaPx2(const std::vector<Eigen::Vector2d>& ring) {
  double twice = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[(i + 1) % ring.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

// How far the step's coast runs beyond a chip's ends, samples (px): the
// band and the search window.
int CoastExtension(const LandmarkOptions& options) {
  return static_cast<int>(std::ceil(options.band_px + options.search_px)) + 2;
}

// Every run's samples in buckets of 16 x 16 px, to find the coasts near a pixel.
class CoastIndex {
 public:
  explicit CoastIndex(const std::vector<PixelRun>& runs) : runs_(runs) {
    for (int r = 0; r < static_cast<int>(runs.size()); ++r)
      for (int i = 0; i < static_cast<int>(runs[static_cast<size_t>(r)].px.size()); ++i)
        buckets_[Key(runs[static_cast<size_t>(r)].px[static_cast<size_t>(i)])].emplace_back(r, i);
  }
  // The samples of other coasts than run `run`'s samples [lo, hi) (modulo
  // its length when closed) within the box [box_lo, box_hi] widened by `reach`.
  std::vector<Eigen::Vector2d> OtherCoastSamples(const Eigen::Vector2d& box_lo, const Eigen::Vector2d& box_hi,
                                                 double reach, int run, int lo, int hi) const {
    const int n = static_cast<int>(runs_[static_cast<size_t>(run)].px.size());
    const bool closed = runs_[static_cast<size_t>(run)].closed;
    const Eigen::Vector2d a = box_lo.array() - reach, b = box_hi.array() + reach;
    std::vector<Eigen::Vector2d> found;
    for (double by = std::floor(a.y() / kBucket); by <= std::floor(b.y() / kBucket); ++by)
      for (double bx = std::floor(a.x() / kBucket); bx <= std::floor(b.x() / kBucket); ++bx) {
        const auto it = buckets_.find(Key(kBucket * Eigen::Vector2d(bx, by)));
        if (it == buckets_.end()) continue;
        for (const auto& [r, i] : it->second) {
          const Eigen::Vector2d& q = runs_[static_cast<size_t>(r)].px[static_cast<size_t>(i)];
          if (!(q.array() >= a.array()).all() || !(q.array() <= b.array()).all()) continue;
          if (r == run) {
            int k = i - lo;  // lo > -n for a closed run
            if (closed && k < 0) k += n;
            if (closed && k >= n) k -= n;
            if (k >= 0 && k < hi - lo) continue;
          }
          found.push_back(q);
        }
      }
    return found;
  }

 private:
  static constexpr double kBucket = 16.0;
  static long long Key(const Eigen::Vector2d& p) {
    return (static_cast<long long>(std::floor(p.y() / kBucket)) << 32) ^
           static_cast<long long>(static_cast<unsigned>(static_cast<int>(std::floor(p.x() / kBucket))));
  }
  const std::vector<PixelRun>& runs_;
  std::unordered_map<long long, std::vector<std::pair<int, int>>> buckets_;
};

struct ChipContext {
  const cv::Mat& image;  // CV_32F
  const ImageMetadata& meta;
  const ImagingGeometry& geometry;
  const LandmarkOptions& options;
  Eigen::Vector3d sun_in_ecef;
  const CoastIndex& coasts;
};

// The samples of a run a chip's coast is made of, [lo, hi) (past the ends for a closed run).
struct CoastSpan {
  int run = 0, lo = 0, hi = 0;
};

ChipFlag FlagOfFit(const LandmarkChip& chip, const StepFit& fit, const LandmarkOptions& options) {
  if (!fit.converged) return ChipFlag::kNotConverged;
  const double sigma_along = chip.SigmaAlongPx();
  const bool along_measured = std::isfinite(sigma_along) && sigma_along < options.search_px;
  if (std::abs(chip.ShiftAcrossPx()) > options.search_px - 0.5 ||
      (along_measured && std::abs(chip.ShiftAlongPx()) > options.search_px - 0.5))
    return ChipFlag::kPeakAtEdge;
  if (chip.snr < options.min_contrast_snr) return ChipFlag::kWeakContrast;
  if (fit.blur > options.max_blur_px) return ChipFlag::kBlurred;
  if (fit.r2 < options.min_fit_r2) return ChipFlag::kIncoherent;
  return ChipFlag::kAccepted;
}

// The chip's pixels: within band_px of its coast, nearest to its own part of
// it; true when one of them is a fill value or off the image.
bool GatherPixels(const ChipContext& ctx, const DistanceField& field, const std::vector<Eigen::Vector2d>& core,
                  int core_begin, int core_end, const CoastSpan& span, ChipPixels* pix) {
  bool masked = false;
  // Pixels near another coast (an island off this one, the far side of an
  // estuary) see two steps: they are left out.
  const double other_reach = ctx.options.band_px + 2.0;
  const Eigen::Vector2d box_lo = field.lo.cast<double>();
  std::vector<Eigen::Vector2d> others = ctx.coasts.OtherCoastSamples(
      box_lo, box_lo + Eigen::Vector2d(field.w - 1, field.h - 1), other_reach, span.run, span.lo, span.hi);
  // Only those that can reach a pixel within band_px of the chip's own coast.
  const double keep = ctx.options.band_px + other_reach + 1.0;
  others.erase(std::remove_if(others.begin(), others.end(),
                              [&](const Eigen::Vector2d& q) {
                                for (const Eigen::Vector2d& c : core)
                                  if ((q - c).squaredNorm() < keep * keep) return false;
                                return true;
                              }),
               others.end());
  const auto other_coast_near = [&](const Eigen::Vector2d& p) {
    for (const Eigen::Vector2d& q : others)
      if ((q - p).squaredNorm() < other_reach * other_reach) return true;
    return false;
  };
  for (int y = 0; y < field.h; ++y)
    for (int x = 0; x < field.w; ++x) {
      const size_t at = static_cast<size_t>(y) * field.w + x;
      const int seg = field.segment[at];
      if (!(std::abs(field.distance[at]) <= ctx.options.band_px) || seg < core_begin || seg >= core_end) continue;
      const int col = field.lo.x() + x, line = field.lo.y() + y;
      if (other_coast_near(Eigen::Vector2d(col, line))) continue;
      if (col < 0 || line < 0 || col >= ctx.meta.width_px || line >= ctx.meta.height_px) {
        masked = true;
        continue;
      }
      const float value = ctx.image.at<float>(line, col);
      if (value == 0.0f) masked = true;
      pix->at.emplace_back(col, line);
      pix->value.push_back(static_cast<double>(value));
      pix->hint.push_back(seg);
    }
  return masked;
}

LandmarkChip MeasureChip(const ChipContext& ctx, const std::vector<PixelRun>& runs, int run_index, int begin, int end,
                         bool island) {
  const PixelRun& run = runs[static_cast<size_t>(run_index)];
  LandmarkChip chip;
  chip.island = island;
  chip.level = run.level;
  const int n = static_cast<int>(run.px.size());
  const int ext = CoastExtension(ctx.options);
  // The coast the step follows: the chip's and, beyond its ends, its neighbours'.
  std::vector<Eigen::Vector2d> pts;
  CoastSpan span{run_index, 0, n};
  int core_begin = 0;
  if (island) {
    pts = run.px;
    pts.push_back(run.px.front());
  } else {
    span.lo = run.closed ? begin - ext : std::max(0, begin - ext);
    span.hi = run.closed ? end + ext : std::min(n, end + ext);
    for (int i = span.lo; i < span.hi; ++i) pts.push_back(run.px[static_cast<size_t>(((i % n) + n) % n)]);
    core_begin = begin - span.lo;
  }
  const Segments coast(pts, island);
  const int core_end = island ? static_cast<int>(pts.size()) - 1 : core_begin + (end - begin) - 1;
  const int mid = (begin + end) / 2;
  chip.centre_px = run.px[static_cast<size_t>(mid % n)];
  chip.lon_lat_deg = run.lon_lat_deg[static_cast<size_t>(mid % n)];
  chip.length_px = island ? static_cast<double>(n) : static_cast<double>(end - begin);
  chip.coast_px.assign(pts.begin() + core_begin, pts.begin() + core_end + 1);
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();
  for (int i = core_begin; i < core_end; ++i)
    tangent += (pts[static_cast<size_t>(i) + 1] - pts[static_cast<size_t>(i)]).normalized();
  chip.normal_px = tangent.norm() > 1e-9 ? Eigen::Vector2d(-tangent.y(), tangent.x()).normalized()
                                         : Eigen::Vector2d(0.0, 1.0);  // a whole island: no one direction

  // Every pixel within band_px of the coast (in the exact band) moved by a
  // whole shift searched lies in the box and within 2 search_px steps of it.
  const int search = static_cast<int>(std::lround(ctx.options.search_px));
  const DistanceField field(coast, ctx.options.band_px + 0.5, ctx.options.band_px + search + 1.0, 2 * search);
  ChipPixels pix;
  const bool masked = GatherPixels(ctx, field, chip.coast_px, core_begin, core_end, span, &pix);
  chip.pixels = static_cast<int>(pix.at.size());
  if (masked) return chip;  // kMasked
  if (chip.pixels < 30) {
    chip.flag = ChipFlag::kCrowded;
    return chip;
  }
  if (ctx.meta.band == Band::kVisible) {
    const Eigen::Vector3d ground =
        ctx.meta.body.EcefFromGeodetic({RadFromDeg(chip.lon_lat_deg.x()), RadFromDeg(chip.lon_lat_deg.y()), 0.0});
    const double cos_zenith = ctx.meta.body.Normal(ground).normalized().dot(ctx.sun_in_ecef);
    if (std::acos(std::clamp(cos_zenith, -1.0, 1.0)) > ctx.options.max_solar_zenith_rad) {
      chip.flag = ChipFlag::kNight;
      return chip;
    }
  }
  const StepFit fit =
      FitStep(&pix, coast, field, search, 0.5 * ctx.options.min_fit_r2, 0.5 * ctx.options.min_contrast_snr);
  if (!fit.fitted) {
    chip.snr = fit.coarse_snr;
    chip.fit_r2 = fit.coarse_r2;
    chip.flag = fit.coarse_snr < 0.5 * ctx.options.min_contrast_snr ? ChipFlag::kWeakContrast : ChipFlag::kIncoherent;
    return chip;
  }
  chip.shift_px = fit.shift;
  chip.information_px = fit.information;
  chip.contrast = fit.b;
  chip.snr = fit.rms > 0 ? std::abs(fit.b) / fit.rms : std::numeric_limits<double>::infinity();
  chip.blur_px = fit.blur;
  chip.fit_r2 = fit.r2;
  chip.correlation = fit.correlation;
  chip.flag = FlagOfFit(chip, fit, ctx.options);
  return chip;
}

}  // namespace

void LandmarkOptions::Check() const {
  CheckRange("chip_length_px", chip_length_px, 8.0, 500.0);
  CheckRange("search_px", search_px, 1.0, 50.0);
  CheckRange("band_px", band_px, 2.0, 20.0);
  CheckRange("min_contrast_snr", min_contrast_snr, 0.0, 1000.0);
  CheckRange("max_blur_px", max_blur_px, 0.3, 20.0, true);
  CheckRange("min_fit_r2", min_fit_r2, 0.0, 1.0);
  CheckRange("max_solar_zenith_rad", max_solar_zenith_rad, 0.0, kPi);
}

std::string ToString(ChipFlag flag) {
  switch (flag) {
    case ChipFlag::kAccepted:
      return "accepted";
    case ChipFlag::kMasked:
      return "masked";
    case ChipFlag::kNight:
      return "night";
    case ChipFlag::kWeakContrast:
      return "weak";
    case ChipFlag::kBlurred:
      return "blurred";
    case ChipFlag::kIncoherent:
      return "incoherent";
    case ChipFlag::kPeakAtEdge:
      return "peak-at-edge";
    case ChipFlag::kNotConverged:
      return "not-converged";
    case ChipFlag::kOutlier:
      return "outlier";
    case ChipFlag::kCrowded:
      return "crowded";
  }
  return "unknown";
}

double LandmarkChip::SigmaAcrossPx() const {
  const Eigen::Matrix2d cov = information_px.completeOrthogonalDecomposition().pseudoInverse();
  return std::sqrt(std::max(0.0, normal_px.dot(cov * normal_px)));
}

double LandmarkChip::SigmaAlongPx() const {
  const Eigen::Vector2d along(-normal_px.y(), normal_px.x());
  const double info =
      along.dot(information_px * along) -
      std::pow(along.dot(information_px * normal_px), 2) / std::max(1e-300, normal_px.dot(information_px * normal_px));
  return info > 0 ? 1.0 / std::sqrt(info) : kNaN;
}

std::vector<LandmarkChip> MeasureLandmarkChips(const cv::Mat& image, const ImageMetadata& metadata,
                                               const std::vector<Shoreline>& shorelines,
                                               const LandmarkOptions& options) {
  options.Check();
  if (image.channels() != 1 || image.cols != metadata.width_px || image.rows != metadata.height_px)
    throw InputError(metadata.source + ": the image is " + std::to_string(image.cols) + " x " +
                     std::to_string(image.rows) + " with " + std::to_string(image.channels()) +
                     " channels, the metadata says " + std::to_string(metadata.width_px) + " x " +
                     std::to_string(metadata.height_px) + " with one");
  cv::Mat values = image;  // no copy of a float image (55 MB for a full disk)
  if (image.type() != CV_32F) image.convertTo(values, CV_32F);
  const ImagingGeometry geometry = metadata.Geometry();
  std::vector<PixelRun> runs;
  for (const Shoreline& shore : shorelines)
    ProjectShoreline(shore, geometry, metadata, options.band_px + options.search_px, &runs);
  const CoastIndex index(runs);
  const ChipContext ctx{values, metadata, geometry, options, SunDirectionInEcef(metadata.utc).normalized(), index};
  std::vector<LandmarkChip> chips;
  for (int r = 0; r < static_cast<int>(runs.size()); ++r) {
    const PixelRun& run = runs[static_cast<size_t>(r)];
    const int samples = static_cast<int>(run.px.size());
    if (run.closed && samples < 2.0 * options.chip_length_px) {
      if (std::abs(EnclosedAreaPx2(run.px)) >= kMinIslandPx2)
        chips.push_back(MeasureChip(ctx, runs, r, 0, samples, true));
      continue;
    }
    // An open run's ends are kept out of the chips: there the step's coast
    // stops, and a model coast that stops measures a shift along it that
    // the image does not show.
    const int ext = run.closed ? 0 : CoastExtension(options);
    const int usable = samples - 2 * ext;
    if (usable < options.chip_length_px / 2) continue;
    for (const auto& [begin, end] : CutRun(usable, options.chip_length_px))
      chips.push_back(MeasureChip(ctx, runs, r, begin + ext, end + ext, false));
  }
  return chips;
}

Eigen::Vector4d GeographicFootprintDeg(const ImageMetadata& metadata, int step_px, double margin_deg) {
  const ImagingGeometry geometry = metadata.Geometry();
  const Eigen::Vector3d& sat = metadata.satellite.position_in_ecef_m;
  const double lon0 = DegFromRad(std::atan2(sat.y(), sat.x()));
  Eigen::Vector4d box(1e9, -1e9, 1e9, -1e9);
  const auto add = [&](double x, double y) {
    const std::optional<Geodetic> g = geometry.GeodeticFromPixel(Eigen::Vector2d(x, y));
    if (!g) return;
    double rel = std::remainder(DegFromRad(g->lon_rad) - lon0, 360.0);
    box[0] = std::min(box[0], rel), box[1] = std::max(box[1], rel);
    box[2] = std::min(box[2], DegFromRad(g->lat_rad)), box[3] = std::max(box[3], DegFromRad(g->lat_rad));
  };
  const int w = metadata.width_px, h = metadata.height_px;
  for (int y = 0;; y = std::min(y + step_px, h - 1)) {
    for (int x = 0;; x = std::min(x + step_px, w - 1)) {
      add(x, y);
      if (x == w - 1) break;
    }
    if (y == h - 1) break;
  }
  if (box[0] > box[1]) return box;
  box[0] += lon0 - margin_deg, box[1] += lon0 + margin_deg;
  box[2] = std::max(-90.0, box[2] - margin_deg), box[3] = std::min(90.0, box[3] + margin_deg);
  return box;
}

}  // namespace limbus
