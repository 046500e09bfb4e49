#include "limbus/disk/outlier_rules.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Cholesky>

#include "limbus/common/statistics.h"
#include "limbus/conventions.h"

namespace limbus {

void RejectByRadius16(std::vector<EdgePointRecord>& pts, double r_lo, double r_hi) {
  for (auto& p : pts) {
    if (p.flag != PointFlag::kKept) continue;
    const double r = p.aux_m.norm();
    if (r < r_lo || r > r_hi) p.flag = PointFlag::kRadius16;
  }
}

namespace {

// The circle x^2 + y^2 + a x + b y + c = 0 through the neighbours of a point
// c (GatherNeighbours), in coordinates local to c scaled by r_o.
struct LocalCircle {
  double r2 = 0.0;                                           // squared radius, in r_o^2
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();          // in r_o from c
  Eigen::Vector3d solution = Eigen::Vector3d::Zero();        // (a, b, c)
  Eigen::Matrix3d inverse_normal = Eigen::Matrix3d::Zero();  // (A^T A)^-1: the solution's covariance over sigma^2
};

// Residual band about a first circle: a point takes part when its distance
// from that circle (in r_o) lies in [low, high].
struct ResidualBand {
  const LocalCircle* circle = nullptr;
  double low = 0.0, high = 0.0;
  bool Admits(const Eigen::Vector2d& q) const {
    if (!circle) return true;
    const double r = (q - circle->centre).norm() - std::sqrt(circle->r2);
    return r >= low && r <= high;
  }
};

// The points of sorted[lo, hi) within r_o of c, in coordinates local to c
// scaled by r_o: gathered once for both fits and the residuals between them.
void GatherNeighbours(const std::vector<Eigen::Vector2d>& sorted, size_t lo, size_t hi, const Eigen::Vector2d& c,
                      double r_o, std::vector<Eigen::Vector2d>* local) {
  local->clear();
  const double r_o2 = r_o * r_o, inv_r_o = 1.0 / r_o;
  for (size_t k = lo; k < hi; ++k) {
    const Eigen::Vector2d d = sorted[k] - c;
    if (d.squaredNorm() < r_o2) local->push_back(d * inv_r_o);
  }
}

// nullopt with fewer than 5 points or no real circle.
std::optional<LocalCircle> FitLocalCircle(const std::vector<Eigen::Vector2d>& local, const ResidualBand& band = {}) {
  int count = 0;
  // The sums of (x^2, y^2), (x, y) and (x q^2, y q^2) two lanes at a time (the
  // same operations as one at a time, so the same sums), xy and q^2 alone.
  Eigen::Vector2d s_sq = Eigen::Vector2d::Zero(), s_lin = Eigen::Vector2d::Zero(), s_q = Eigen::Vector2d::Zero();
  double sxy = 0, sq = 0;
  auto add = [&](const Eigen::Vector2d& q) {
    const Eigen::Vector2d squares = q.cwiseProduct(q);
    const double q2 = squares.x() + squares.y();
    ++count;
    s_sq += squares, s_lin += q, s_q += q2 * q;
    sxy += q.x() * q.y(), sq += q2;
  };
  if (band.circle) {
    for (const Eigen::Vector2d& q : local)
      if (band.Admits(q)) add(q);
  } else {
    for (const Eigen::Vector2d& q : local) add(q);
  }
  if (count < 5) return std::nullopt;
  const double sxx = s_sq.x(), syy = s_sq.y(), sx = s_lin.x(), sy = s_lin.y(), sxq = s_q.x(), syq = s_q.y();
  Eigen::Matrix3d ata;
  ata << sxx, sxy, sx, sxy, syy, sy, sx, sy, count;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  LocalCircle out;
  out.solution = ldlt.solve(Eigen::Vector3d(-sxq, -syq, -sq));
  if (!out.solution.allFinite()) return std::nullopt;
  out.centre = -0.5 * out.solution.head<2>();
  out.r2 = out.centre.squaredNorm() - out.solution[2];
  if (!(out.r2 > 0)) return std::nullopt;
  out.inverse_normal = ldlt.solve(Eigen::Matrix3d::Identity());
  return out;
}

// The same fit again without the neighbours more than 3 robust sigmas off the first
// circle (1.4826 median absolute deviations about the median residual): one
// spike among the neighbours (an impulse pixel, a star on the limb) bends
// every local circle it is part of, and the clean points around it would be
// judged by a circle they do not lie on. (A 3-rms clip instead: 2.0 % of a
// synthetic clean limb's points rejected against 1.4 %, 3.5 % of the SEVIRI
// sample's against 3.1 %.)
// The residuals' median and 3-sigma limit change slowly along the limb: they
// are computed when `scale` asks (every 4th point) and reused in between.
struct ResidualScale {
  bool recompute = true;
  double centre = 0.0, limit = 0.0;
};

std::optional<LocalCircle> FitLocalCircleRobust(const std::vector<Eigen::Vector2d>& local, ResidualScale* scale) {
  const auto first = FitLocalCircle(local);
  if (!first) return first;
  // The refit within [centre - limit, centre + limit] of the first circle; the
  // first fit itself when that band holds every point (most neighbourhoods of a
  // clean limb: the same points summed in the same order).
  auto refit = [&](double centre, double limit) {
    const ResidualBand band{&*first, centre - limit, centre + limit};
    const bool all = std::all_of(local.begin(), local.end(), [&](const Eigen::Vector2d& q) { return band.Admits(q); });
    return all ? first : FitLocalCircle(local, band);
  };
  if (!scale->recompute && scale->limit > 0.0) return refit(scale->centre, scale->limit);
  const double radius = std::sqrt(first->r2);
  thread_local std::vector<double> residual;  // reused: no allocation per point
  residual.clear();
  for (const Eigen::Vector2d& q : local) residual.push_back((q - first->centre).norm() - radius);
  // Median and 1.4826 MAD in place.
  const auto mid = residual.begin() + static_cast<std::ptrdiff_t>(residual.size() / 2);
  std::nth_element(residual.begin(), mid, residual.end());
  const double centre = *mid;
  for (double& r : residual) r = std::abs(r - centre);
  std::nth_element(residual.begin(), mid, residual.end());
  const double limit = 3.0 * 1.4826 * *mid;
  scale->centre = centre, scale->limit = limit;
  return refit(centre, limit);
}

// The robust features of a local circle and their relative sigmas, from the
// fit's own covariance (all points share one noise level, so a common factor
// is left out): the signed angle between the directions to (0, 0) and to the
// local centre, and the curvature 1/R. A point whose neighbourhood holds fewer
// points, or lies where the edge points are sparser along the limb (every
// 45 deg of position angle on a pixel grid), has noisier features; one scale
// for all rejected whole arcs of such clean points (issue 16).
struct RobustFeatures {
  double angle = 0.0, angle_sigma = 0.0, curvature = 0.0, curvature_sigma = 0.0;
};

// The curvature is signed, > 0 when the local centre lies on the disk's side:
// a nearly straight neighbourhood whose noise bends it the other way has a
// small negative curvature (and an angle near 0), not a large positive one
// with an angle near pi -- unsigned, the noisier neighbourhoods' median
// curvature was biased up to 20x the limb's and clean, precise arcs fell out.
RobustFeatures Features(const LocalCircle& lc, const Eigen::Vector2d& c, double r_o) {
  RobustFeatures f;
  const Eigen::Vector2d u = -c;
  Eigen::Vector2d v = r_o * lc.centre;
  const double side = u.dot(v) >= 0.0 ? 1.0 : -1.0;
  v *= side;
  f.angle = std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
  // d angle = (unit normal of v) . d centre / |centre|, d centre = -d(a, b) / 2.
  const Eigen::Vector2d normal = Eigen::Vector2d(-lc.centre.y(), lc.centre.x()).normalized();
  f.angle_sigma = 0.5 * std::sqrt(normal.dot(lc.inverse_normal.topLeftCorner<2, 2>() * normal)) / lc.centre.norm();
  // curvature = 1 / (r_o sqrt(r2)), r2 = (a^2 + b^2) / 4 - c.
  const double curvature = 1.0 / (r_o * std::sqrt(lc.r2));
  const Eigen::Vector3d grad_r2(0.5 * lc.solution[0], 0.5 * lc.solution[1], -1.0);
  f.curvature = side * curvature;
  f.curvature_sigma = curvature / (2.0 * lc.r2) * std::sqrt(grad_r2.dot(lc.inverse_normal * grad_r2));
  return f;
}

// The median of `value` with weights 1 / variance.
double WeightedMedian(const std::vector<double>& value, const std::vector<double>& variance) {
  std::vector<std::pair<double, double>> vw;
  vw.reserve(value.size());
  double total = 0.0;
  for (size_t i = 0; i < value.size(); ++i) {
    const double w = 1.0 / variance[i];
    vw.emplace_back(value[i], w);
    total += w;
  }
  std::sort(vw.begin(), vw.end());
  double cum = 0.0;
  for (const auto& [v, w] : vw) {
    cum += w;
    if (cum >= 0.5 * total) return v;
  }
  return vw.back().first;
}

// Flags kept points whose standardised features lie more than 3 sigma (the
// robust scale of the standardised values) from their centres.
void FlagStandardised(const std::vector<RobustFeatures>& f, const std::vector<size_t>& idx,
                      std::vector<EdgePointRecord>& pts) {
  std::vector<double> angle, curvature, angle_var, curvature_var;
  for (const auto& x : f)
    if (x.angle_sigma > 0) {
      angle.push_back(x.angle), curvature.push_back(x.curvature);
      angle_var.push_back(x.angle_sigma * x.angle_sigma);
      curvature_var.push_back(x.curvature_sigma * x.curvature_sigma);
    }
  if (angle.size() < 10) return;
  // Centres: medians weighted by 1 / sigma^2, so the precise neighbourhoods
  // set them and the imprecise ones (short arcs after the refit) do not pull
  // them off the precise ones.
  const double angle_centre = WeightedMedian(angle, angle_var),
               curvature_centre = WeightedMedian(curvature, curvature_var);
  std::vector<double> za, zc;
  for (const auto& x : f) {
    if (!(x.angle_sigma > 0)) continue;
    za.push_back((x.angle - angle_centre) / x.angle_sigma);
    zc.push_back((x.curvature - curvature_centre) / x.curvature_sigma);
  }
  const CentreAndScale sa = RobustCentreAndScale(za, {}), sc = RobustCentreAndScale(zc, {});
  for (size_t i = 0; i < f.size(); ++i) {
    const RobustFeatures& x = f[i];
    if (!(x.angle_sigma > 0)) continue;
    const double a = (x.angle - angle_centre) / x.angle_sigma, k = (x.curvature - curvature_centre) / x.curvature_sigma;
    if (std::abs(a - sa.centre) > 3 * sa.scale || std::abs(k - sc.centre) > 3 * sc.scale)
      pts[idx[i]].flag = PointFlag::kLocalCircle17;
  }
}

}  // namespace

void RejectByLocalCircle17(std::vector<EdgePointRecord>& pts, double r_o, bool robust, bool per_point_sigma) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].flag == PointFlag::kKept) idx.push_back(i);
  if (idx.size() < 10) return;
  std::vector<double> angle(pts.size());
  for (size_t i : idx) angle[i] = std::atan2(pts[i].aux_m.y(), pts[i].aux_m.x());
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return angle[a] < angle[b]; });
  const size_t n = idx.size();
  std::vector<double> g(n, std::nan("")), radius(n, std::nan(""));
  std::vector<RobustFeatures> robust_features(n);  // angle_sigma 0: no circle
  // Neighbours lie within r_o of the point: every point of the disk of radius
  // r_o about c lies within asin(r_o / |c|) of c's position angle, so that
  // window (three copies of the sorted angles handle the wrap) holds all of
  // them and few more; the fits keep those within r_o.
  std::vector<double> ang3(3 * n);
  for (size_t k = 0; k < n; ++k) {
    ang3[k] = angle[idx[k]] - 2 * kPi;
    ang3[k + n] = angle[idx[k]];
    ang3[k + 2 * n] = angle[idx[k]] + 2 * kPi;
  }
  std::vector<Eigen::Vector2d> sorted(3 * n);  // the points in angle order, three times (no modulo in the loop)
  for (size_t k = 0; k < 3 * n; ++k) sorted[k] = pts[idx[k % n]].aux_m;
  size_t lo = 0, hi = 0;
  ResidualScale residual_scale;
  std::vector<Eigen::Vector2d> local;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& c = sorted[i];
    const double a0 = ang3[i + n], c_norm = c.norm();
    const double window = c_norm > r_o ? std::asin(r_o / c_norm) : kPi;
    while (ang3[lo] < a0 - window) ++lo;
    while (lo > 0 && ang3[lo - 1] >= a0 - window) --lo;  // a wider window than the last point's
    if (hi < lo) hi = lo;
    while (hi < 3 * n && ang3[hi] <= a0 + window) ++hi;
    while (hi > lo && ang3[hi - 1] > a0 + window) --hi;
    residual_scale.recompute = i % 4 == 0;
    // Robust: refitted without the neighbours far off the first circle, in
    // every band (an impulse spike on a visible limb bent every circle within
    // r_o of it: on the 80 % unlit SEVIRI-like sample 23 % of the clean points
    // fell out in runs around spikes, 13 % with the refit).
    GatherNeighbours(sorted, lo, hi, c, r_o, &local);
    const auto lc = robust ? FitLocalCircleRobust(local, &residual_scale) : FitLocalCircle(local);
    if (!lc) continue;
    if (robust) {
      robust_features[i] = Features(*lc, c, r_o);
      continue;
    }
    // The paper's G: cosine between the directions to (0, 0) and to the local centre, and R.
    const Eigen::Vector2d u = -c, v = r_o * lc->centre;
    radius[i] = r_o * std::sqrt(lc->r2);
    g[i] = u.dot(v) / (u.norm() * v.norm());
  }
  if (robust) {
    if (!per_point_sigma)  // one sigma for every point: the robust scale of the features themselves
      for (auto& f : robust_features)
        if (f.angle_sigma > 0) f.angle_sigma = f.curvature_sigma = 1.0;
    FlagStandardised(robust_features, idx, pts);
    return;
  }
  // The paper's test: mean and standard deviation of G and R.
  const CentreAndScale g_stats = MeanAndDeviationOfFinite(g), r_stats = MeanAndDeviationOfFinite(radius);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(g[i])) continue;
    if (std::abs(g[i] - g_stats.centre) > 3 * g_stats.scale || std::abs(radius[i] - r_stats.centre) > 3 * r_stats.scale)
      pts[idx[i]].flag = PointFlag::kLocalCircle17;
  }
}

void RejectByFourier18(std::vector<EdgePointRecord>& pts, int terms, int passes, bool robust) {
  const int cols = 2 * terms + 1;
  // Position angle and radius of every point, and its row of the basis
  // (1, cos phi, sin phi, ..., cos L phi, sin L phi) by the angle-addition recurrence.
  Eigen::MatrixXd basis(static_cast<Eigen::Index>(pts.size()), cols);
  Eigen::VectorXd radius(static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const Eigen::Vector2d& p = pts[i].aux_m;
    radius[row] = p.norm();
    const double phi = std::atan2(p.y(), p.x()), c1 = std::cos(phi), s1 = std::sin(phi);
    basis(row, 0) = 1.0;
    double c = 1.0, s = 0.0;
    for (int k = 1; k <= terms; ++k) {
      const double ck = c * c1 - s * s1, sk = s * c1 + c * s1;
      c = ck, s = sk;
      basis(row, 2 * k - 1) = c, basis(row, 2 * k) = s;
    }
  }
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<Eigen::Index> idx;
    for (size_t i = 0; i < pts.size(); ++i)
      if (pts[i].flag == PointFlag::kKept) idx.push_back(static_cast<Eigen::Index>(i));
    if (static_cast<int>(idx.size()) <= 2 * cols) return;
    const Eigen::MatrixXd b = basis(idx, Eigen::all);
    const Eigen::VectorXd r = radius(idx);
    const Eigen::VectorXd coef = (b.transpose() * b).ldlt().solve(b.transpose() * r);
    const Eigen::VectorXd residual = r - b * coef;
    const std::vector<double> d(residual.data(), residual.data() + residual.size());
    CentreAndScale stats = MeanAndDeviationOfFinite(d);
    if (robust) stats = RobustCentreAndScale(d, stats);
    int rejected = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      if (std::abs(d[k] - stats.centre) > 3 * stats.scale) {
        pts[static_cast<size_t>(idx[k])].flag = PointFlag::kFourier18;
        ++rejected;
      }
    }
    if (rejected == 0) return;
  }
}

}  // namespace limbus
