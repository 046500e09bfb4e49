#include "limbus/disk/outlier_rules.h"

#include <algorithm>
#include <cmath>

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
    for (size_t k = 0; k < idx.size(); ++k) d[k] = r[k] - basis(phi[k]).dot(coef);
    CentreAndScale stats = MeanAndDeviationOfFinite(d);
    if (robust) stats = RobustCentreAndScale(d, stats);
    int rejected = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      if (std::abs(d[k] - stats.centre) > 3 * stats.scale) {
        pts[idx[k]].flag = PointFlag::kFourier18;
        ++rejected;
      }
    }
    if (rejected == 0) return;
  }
}

}  // namespace limbus
