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

// The circle x^2 + y^2 + a x + b y + c = 0 through the points [lo, hi) within
// r_o of c, in coordinates local to c scaled by r_o: (squared radius, centre),
// nullopt with fewer than 5 points or no real circle.
std::optional<Eigen::Vector3d> LocalCircleCentre(const std::vector<Eigen::Vector2d>& sorted, size_t lo, size_t hi,
                                                 const Eigen::Vector2d& c, double r_o) {
  int count = 0;
  double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sxq = 0, syq = 0, sq = 0;
  const double r_o2 = r_o * r_o, inv_r_o = 1.0 / r_o;
  for (size_t k = lo; k < hi; ++k) {
    const Eigen::Vector2d d = sorted[k] - c;
    if (d.squaredNorm() >= r_o2) continue;
    ++count;
    const double x = d.x() * inv_r_o, y = d.y() * inv_r_o, q2 = x * x + y * y;
    sxx += x * x, sxy += x * y, syy += y * y, sx += x, sy += y;
    sxq += x * q2, syq += y * q2, sq += q2;
  }
  if (count < 5) return std::nullopt;
  Eigen::Matrix3d ata;
  ata << sxx, sxy, sx, sxy, syy, sy, sx, sy, count;
  const Eigen::Vector3d sol = ata.ldlt().solve(Eigen::Vector3d(-sxq, -syq, -sq));
  if (!sol.allFinite()) return std::nullopt;
  const Eigen::Vector2d centre = -0.5 * sol.head<2>();
  const double r2 = centre.squaredNorm() - sol[2];
  if (!(r2 > 0)) return std::nullopt;
  return Eigen::Vector3d(r2, centre.x(), centre.y());
}

}  // namespace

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
  std::vector<Eigen::Vector2d> sorted(3 * n);  // the points in angle order, three times (no modulo in the loop)
  for (size_t k = 0; k < 3 * n; ++k) sorted[k] = pts[idx[k % n]].aux_m;
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& c = sorted[i];
    const double a0 = ang3[i + n];
    while (ang3[lo] < a0 - window) ++lo;
    if (hi < lo) hi = lo;
    while (hi < 3 * n && ang3[hi] <= a0 + window) ++hi;
    const auto centre_local = LocalCircleCentre(sorted, lo, hi, c, r_o);
    if (!centre_local) continue;
    const double r2 = centre_local->x();  // squared radius, in units of r_o
    const Eigen::Vector2d local_centre = c + r_o * centre_local->tail<2>();
    radius[i] = r_o * std::sqrt(r2);
    // The paper's G: cosine between the directions to (0, 0) and to the local centre.
    const Eigen::Vector2d u = -c, v = local_centre - c;
    g[i] = u.dot(v) / (u.norm() * v.norm());
    if (robust) {
      // The same two features in variables whose noise is symmetric: the signed
      // angle between those directions (G = cos of it is one-sided near 1), and
      // the curvature 1/R (a short arc's radius is heavy-tailed: 1/curvature).
      // Tested with the paper's mean and MAD-scaled 3 sigma on a skewed G and R,
      // about 13 % of clean simulated points fell out (issue 16).
      g[i] = std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
      radius[i] = 1.0 / radius[i];
    }
  }
  CentreAndScale g_stats = MeanAndDeviationOfFinite(g), r_stats = MeanAndDeviationOfFinite(radius);
  if (robust) {
    std::vector<double> gf, rf;
    for (size_t i = 0; i < n; ++i)
      if (std::isfinite(g[i])) gf.push_back(g[i]), rf.push_back(radius[i]);
    g_stats = RobustCentreAndScale(std::move(gf), g_stats);
    r_stats = RobustCentreAndScale(std::move(rf), r_stats);
  }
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
