#include "limbus/disk/outlier_rules.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "kernels/kernels.h"
#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/simd.h"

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
  double r2 = 0.0;                                   // squared radius, in r_o^2
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // in r_o from c
};

// The robust rule's local model: n = p0 + p1 t + p2 t^2 in the frame of the
// point c, t along the tangent of the circle about (0, 0) through c and n along
// its outward radius, both in r_o. Linear in (p0, p1, p2), so its sigmas are
// exact where a circle's are a linearisation: on a nearly straight
// neighbourhood (a 40 px one sags by 0.4 px on a 1800 px limb, 4x the point
// noise) the circle's radius is barely determined, fits came out at 1/40 of
// the limb's and their angle sigmas, 1000x too large or too small, rejected
// runs of clean points near the poles (of the SEVIRI-like sample's clean
// points 1.45 % fell out with circles, 1.21 % with these arcs).
struct LocalArc {
  Eigen::Vector3d solution = Eigen::Vector3d::Zero();        // (p0, p1, p2)
  Eigen::Matrix3d inverse_normal = Eigen::Matrix3d::Zero();  // (A^T A)^-1: the solution's covariance over sigma^2
  double Residual(double t, double n) const { return n - (solution[0] + t * (solution[1] + t * solution[2])); }
};

// Residual band about a first local arc: a point takes part when its residual
// (in r_o) lies in [low, high].
struct ResidualBand {
  const LocalArc& arc;
  double low = 0.0, high = 0.0;
  bool Admits(double t, double n) const {
    const double r = arc.Residual(t, n);
    return r >= low && r <= high;
  }
};

// A point's neighbours in coordinates local to it, in r_o: two arrays, not
// points (the loops over them are most of the rule's time).
struct LocalPoints {
  std::vector<double> t, n;          // (t, n) of LocalArc, or (x, y) for the paper's circles
  std::vector<std::uint8_t> inside;  // GatherArcNeighbours: within r_o
  std::size_t size = 0;
};

// The points of (x, y)[lo, hi) within r_o of c, in coordinates local to c
// scaled by r_o, for the paper's circles (GatherArcNeighbours for the arcs).
void GatherNeighbours(const std::vector<double>& x, const std::vector<double>& y, std::size_t lo, std::size_t hi,
                      const Eigen::Vector2d& c, double r_o, LocalPoints* local) {
  const double r_o2 = r_o * r_o, inv_r_o = 1.0 / r_o;
  if (local->t.size() < hi - lo) local->t.resize(hi - lo), local->n.resize(hi - lo);
  double* t = local->t.data();
  double* n = local->n.data();
  std::size_t m = 0;
  for (std::size_t k = lo; k < hi; ++k) {
    const double dx = x[k] - c.x(), dy = y[k] - c.y();
    if (!(dx * dx + dy * dy < r_o2)) continue;  // not within r_o, or NaN
    t[m] = dx * inv_r_o;
    n[m] = dy * inv_r_o;
    ++m;
  }
  local->size = m;
}

// The sums of the least-squares fit of n = p0 + p1 t + p2 t^2 over the points
// of a neighbourhood; one pass (GatherArcNeighbours) gives both of
// FitLocalArcRobust's fits (the second without the points its band leaves
// out, by Remove).
struct ArcSums {
  int count = 0;
  double st = 0, st2 = 0, st3 = 0, st4 = 0, sn = 0, snt = 0, snt2 = 0;
  void Add(double t, double n) {
    const double t2 = t * t;
    ++count;
    st += t, st2 += t2, st3 += t2 * t, st4 += t2 * t2;
    sn += n, snt += n * t, snt2 += n * t2;
  }
  // The sums without the point (t, n): the points a band leaves out are few
  // (outliers), and t and n are at most 1 in size, so taking them out of the
  // sums of all the points loses nothing a second pass over the admitted ones
  // would keep, and that pass would run in nearly every neighbourhood.
  void Remove(double t, double n) {
    const double t2 = t * t;
    --count;
    st -= t, st2 -= t2, st3 -= t2 * t, st4 -= t2 * t2;
    sn -= n, snt -= n * t, snt2 -= n * t2;
  }
  // With p2 held (the line through n - p2 t^2); nullopt with fewer than 5 points.
  std::optional<LocalArc> Held(double p2) const {
    const double det = count * st2 - st * st, n0 = sn - p2 * st2, n1 = snt - p2 * st3;
    if (count < 5 || !(det > 0)) return std::nullopt;
    LocalArc out;
    out.solution << (st2 * n0 - st * n1) / det, (count * n1 - st * n0) / det, p2;
    return out;
  }
  // All three free, with their covariance; nullopt with fewer than 5 points or a singular system.
  // The symmetric 3 x 3 inverse by cofactors (t in [-1, 1]: the system is well
  // conditioned): an LDLT's solve of the identity per point took 15 M of the
  // rule's 102 M instructions on the SEVIRI-like sample; with this the rule takes 87 M.
  std::optional<LocalArc> Free() const {
    if (count < 5) return std::nullopt;
    const double n = count;
    const double c00 = st2 * st4 - st3 * st3, c01 = st2 * st3 - st * st4, c02 = st * st3 - st2 * st2;
    const double det = n * c00 + st * c01 + st2 * c02;
    if (!(det > 0)) return std::nullopt;
    const double c11 = n * st4 - st2 * st2, c12 = st * st2 - n * st3, c22 = n * st2 - st * st;
    LocalArc out;
    out.inverse_normal << c00, c01, c02, c01, c11, c12, c02, c12, c22;
    out.inverse_normal /= det;
    out.solution = out.inverse_normal * Eigen::Vector3d(sn, snt, snt2);
    if (!out.solution.allFinite() || !(out.inverse_normal(1, 1) > 0) || !(out.inverse_normal(2, 2) > 0))
      return std::nullopt;
    return out;
  }
};

// The points of (x, y)[lo, hi) within r_o of c in the (t, n) frame of
// LocalArc (t along the tangent, n along the outward radius, over r_o), with
// their ArcSums: gathered once for both fits and the residuals between them,
// in one pass four neighbours a step (kernels.h, the same bits at every
// level): one neighbour at a time, the gather and the sums were most of the
// rule's time (docs/performance.md, "Kernels"). A neighbour beyond r_o (few: the window is the
// r_o disk's angular extent) adds zeros, and the points are compacted
// afterwards only when there is one.
void GatherArcNeighbours(const std::vector<double>& x, const std::vector<double>& y, std::size_t lo, std::size_t hi,
                         const Eigen::Vector2d& c, double r_o, SimdLevel level, LocalPoints* local, ArcSums* sums) {
  const double r_o2 = r_o * r_o, inv_r_o = 1.0 / r_o;
  const Eigen::Vector2d normal = c.normalized();
  const double t_x = normal.y() * inv_r_o, t_y = -normal.x() * inv_r_o;
  const double n_x = normal.x() * inv_r_o, n_y = normal.y() * inv_r_o;
  const std::size_t m = hi - lo;
  if (local->t.size() < m) local->t.resize(m), local->n.resize(m), local->inside.resize(m);
  double* t = local->t.data();
  double* n = local->n.data();
  std::uint8_t* inside = local->inside.data();
  double four[8];  // st, st2, st3, st4, sn, snt, snt2, count
  bool all_inside = true;
  const kernels::NeighbourFrame frame{c.x(), c.y(), r_o2, t_x, t_y, n_x, n_y};
  std::size_t i = kernels::GatherFour(level, x.data() + lo, y.data() + lo, m, frame, t, n, inside, four, &all_inside);
  ArcSums& out = *sums;
  out.count = static_cast<int>(four[7]);
  out.st = four[0], out.st2 = four[1], out.st3 = four[2], out.st4 = four[3];
  out.sn = four[4], out.snt = four[5], out.snt2 = four[6];
  for (; i < m; ++i) {  // the last m % 4, in order
    const double dx = x[lo + i] - c.x(), dy = y[lo + i] - c.y();
    t[i] = t_x * dx + t_y * dy, n[i] = n_x * dx + n_y * dy;
    inside[i] = dx * dx + dy * dy < r_o2;
    all_inside = all_inside && inside[i];
    if (inside[i]) out.Add(t[i], n[i]);
  }
  std::size_t kept = m;
  if (!all_inside) {
    kept = 0;
    for (std::size_t k = 0; k < m; ++k)
      if (inside[k]) t[kept] = t[k], n[kept] = n[k], ++kept;
  }
  local->size = kept;
}

// nullopt with fewer than 5 points or no real circle.
std::optional<LocalCircle> FitLocalCircle(const LocalPoints& local) {
  const int count = static_cast<int>(local.size);
  double sxx = 0, syy = 0, sx = 0, sy = 0, sxq = 0, syq = 0, sxy = 0, sq = 0;
  for (std::size_t i = 0; i < local.size; ++i) {
    const double x = local.t[i], y = local.n[i], xx = x * x, yy = y * y, q2 = xx + yy;
    sxx += xx, syy += yy, sx += x, sy += y, sxq += q2 * x, syq += q2 * y;
    sxy += x * y, sq += q2;
  }
  if (count < 5) return std::nullopt;
  Eigen::Matrix3d ata;
  ata << sxx, sxy, sx, sxy, syy, sy, sx, sy, count;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  LocalCircle out;
  const Eigen::Vector3d abc = ldlt.solve(Eigen::Vector3d(-sxq, -syq, -sq));
  if (!abc.allFinite()) return std::nullopt;
  out.centre = -0.5 * abc.head<2>();
  out.r2 = out.centre.squaredNorm() - abc[2];
  if (!(out.r2 > 0)) return std::nullopt;
  return out;
}

// The same fit again without the neighbours more than 3 robust sigmas off the first
// arc (1.4826 median absolute deviations about the median residual): one
// spike among the neighbours (an impulse pixel, a star on the limb) bends
// every local arc it is part of, and the clean points around it would be
// judged by an arc they do not lie on. (A 3-rms clip instead: 2.0 % of a
// synthetic clean limb's points rejected against 1.4 %, 3.5 % of the SEVIRI
// sample's against 3.1 %.)
// The residuals' median and 3-sigma limit change slowly along the limb: they
// are computed when `scale` asks (every 4th point) and reused in between.
struct ResidualScale {
  bool recompute = true;
  double centre = 0.0, limit = 0.0;
};

// The sums of the points of `local` the band admits: those of all of them
// less the others', taken out in the order of the points (kernels.h tests
// four points a step with the same operations Admits makes; few are outside,
// outliers).
ArcSums AdmittedSums(const LocalPoints& local, const ResidualBand& band, const ArcSums& all_points, SimdLevel level) {
  ArcSums admitted = all_points;
  const double* t = local.t.data();
  const double* n = local.n.data();
  thread_local std::vector<std::uint32_t> outside;  // reused: no allocation per point
  if (outside.size() < local.size) outside.resize(local.size);
  std::size_t i = 0;
  const std::size_t count =
      kernels::OutsideBand(level, t, n, local.size, band.arc.solution.data(), band.low, band.high, outside.data(), &i);
  for (std::size_t k = 0; k < count; ++k) admitted.Remove(t[outside[k]], n[outside[k]]);
  for (; i < local.size; ++i)
    if (!band.Admits(t[i], n[i])) admitted.Remove(t[i], n[i]);
  return admitted;
}

// The first fit holds the curvature at the limb's, 1 / |c| (p2 = -r_o / (2 |c|)):
// free, a spike at the end of a one-sided neighbourhood (by a gap in the edge
// points) bent the arc to within 1.3 sigma of itself and stayed in; held, it
// lay 6 sigma off and out.
std::optional<LocalArc> FitLocalArcRobust(const LocalPoints& local, const ArcSums& all_points, double limb_p2,
                                          SimdLevel level, ResidualScale* scale) {
  const auto first = all_points.Held(limb_p2);
  if (!first) return first;
  // The refit on the points within [centre - limit, centre + limit] of the
  // first arc: the sums of all of them less those of the points outside.
  auto refit = [&](double centre, double limit) {
    return AdmittedSums(local, ResidualBand{*first, centre - limit, centre + limit}, all_points, level).Free();
  };
  if (!scale->recompute && scale->limit > 0.0) return refit(scale->centre, scale->limit);
  thread_local std::vector<double> residual;  // reused: no allocation per point
  residual.resize(local.size);
  for (std::size_t i = 0; i < local.size; ++i) residual[i] = first->Residual(local.t[i], local.n[i]);
  // Median and 1.4826 MAD in place, the last neighbourhood's (none before the first) as the
  // first pivots: they change slowly along the limb.
  constexpr double kLimitPerMad = 3.0 * 1.4826;
  const bool last = scale->limit > 0.0;
  const double none = std::numeric_limits<double>::quiet_NaN();
  const double centre = RankValue(residual.data(), residual.size(), residual.size() / 2, last ? scale->centre : none);
  for (double& r : residual) r = std::abs(r - centre);
  const double limit = kLimitPerMad * RankValue(residual.data(), residual.size(), residual.size() / 2,
                                                last ? scale->limit / kLimitPerMad : none);
  scale->centre = centre, scale->limit = limit;
  return refit(centre, limit);
}

// The robust features of a local arc and their relative sigmas, from the
// fit's own covariance (all points share one noise level, so a common factor
// is left out): the arc's slope p1, the angle between its tangent and the
// tangent of the circle about (0, 0) through the point, and its curvature
// -2 p2 / r_o, > 0 when it bends toward the disk (1/R on a clean limb). A
// point whose neighbourhood holds fewer points, or lies where the edge points
// are sparser along the limb (every 45 deg of position angle on a pixel
// grid), has noisier features; one scale for all rejected whole arcs of such
// clean points (issue 16).
struct RobustFeatures {
  double angle = 0.0, angle_sigma = 0.0, curvature = 0.0, curvature_sigma = 0.0;
};

RobustFeatures Features(const LocalArc& arc, double r_o) {
  RobustFeatures f;
  f.angle = std::atan(arc.solution[1]);
  f.angle_sigma = std::sqrt(arc.inverse_normal(1, 1)) / (1.0 + arc.solution[1] * arc.solution[1]);
  f.curvature = -2.0 * arc.solution[2] / r_o;
  f.curvature_sigma = 2.0 * std::sqrt(arc.inverse_normal(2, 2)) / r_o;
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
  SortPairs(vw);
  double cum = 0.0;
  for (const auto& [v, w] : vw) {
    cum += w;
    if (cum >= 0.5 * total) return v;
  }
  return vw.back().first;
}

// A clean limb's angle feature is not 0: the limb's normal leans off the
// radius to (0, 0) by |c| sin(phi - phi_c) / R where the disk centre c is off
// the reference's (the pointing error: 3e-3 rad for 2 arcmin) and by about
// ((a - b) / R) sin 2(phi - tilt) on the ellipse (3.4e-3 rad for the Earth),
// both 10x a local circle's angle noise at r_o = 150 km; standardised by each
// point's sigma the precise neighbourhoods fell out (2.76 % of the SEVIRI-like
// sample's clean points, 1.45 % with the lean removed). Removed here by a least-squares fit of 1, cos phi,
// sin phi, cos 2 phi and sin 2 phi weighted by 1 / sigma^2, refitted without the
// features 3 robust sigmas off the first fit (the outliers it is there to find).
void RemoveLimbShapeFromAngles(std::vector<RobustFeatures>& f, const std::vector<Eigen::Vector2d>& direction) {
  std::vector<size_t> use;
  for (size_t i = 0; i < f.size(); ++i)
    if (f[i].angle_sigma > 0) use.push_back(i);
  if (use.size() < 20) return;
  // The basis rows, once (cos 2 phi and sin 2 phi by the double angle).
  Eigen::Matrix<double, Eigen::Dynamic, 5, Eigen::RowMajor> basis(static_cast<Eigen::Index>(f.size()), 5);
  for (size_t i : use) {
    const double c = direction[i].x(), s = direction[i].y();  // cos and sin of the position angle
    basis.row(static_cast<Eigen::Index>(i)) << 1.0, c, s, c * c - s * s, 2 * s * c;
  }
  auto row = [&](size_t i) { return basis.row(static_cast<Eigen::Index>(i)); };
  Eigen::Matrix<double, 5, 1> coefficients = Eigen::Matrix<double, 5, 1>::Zero();
  std::vector<double> z;
  for (int pass = 0; pass < 2; ++pass) {
    double limit = std::numeric_limits<double>::infinity(), centre = 0.0;
    if (pass > 0) {
      z.clear();
      for (size_t i : use) z.push_back((f[i].angle - row(i).dot(coefficients)) / f[i].angle_sigma);
      const CentreAndScale cs = RobustCentreAndScale(z, {});
      centre = cs.centre, limit = 3 * cs.scale;
    }
    Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
    for (size_t k = 0; k < use.size(); ++k) {
      if (pass > 0 && std::abs(z[k] - centre) > limit) continue;
      const size_t i = use[k];
      const double w = 1.0 / (f[i].angle_sigma * f[i].angle_sigma);
      const auto r = row(i);
      normal.noalias() += w * r.transpose() * r;
      rhs.noalias() += w * f[i].angle * r.transpose();
    }
    // Column-pivoted: on a short arc the five terms are nearly dependent; the
    // fitted values, all that is used, are still determined.
    coefficients = normal.colPivHouseholderQr().solve(rhs);
    if (!coefficients.allFinite()) return;
  }
  for (size_t i : use) f[i].angle -= row(i).dot(coefficients);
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
  std::vector<size_t> point_of;  // za[k] and zc[k] are f[point_of[k]]'s
  for (size_t i = 0; i < f.size(); ++i) {
    const RobustFeatures& x = f[i];
    if (!(x.angle_sigma > 0)) continue;
    za.push_back((x.angle - angle_centre) / x.angle_sigma);
    zc.push_back((x.curvature - curvature_centre) / x.curvature_sigma);
    point_of.push_back(i);
  }
  const CentreAndScale sa = RobustCentreAndScale(za, {}), sc = RobustCentreAndScale(zc, {});
  // Where a textured stretch of limb (cloud tops, land) bends the local arcs
  // more than the point noise does, its own scale: the robust scale of the
  // ~550 features about each block of 32 (along the limb), where that is over
  // 1.5x the global one (on a clean limb, with some 12 independent
  // neighbourhoods in the window, a 1.5-sigma excess). A texture is not sparse
  // as outliers are: on the textured SEVIRI-like disk the global scale alone
  // rejected 14 % of the points within 3 sigma of the true limb (5.4 % with
  // this) and took the evidence of the texture from the sigmas' texture term.
  constexpr size_t kBlock = 32, kHalfWindow = 256;
  constexpr double kTextured = 1.5;
  auto beyond = [&](size_t k, double scale_a, double scale_c) {
    return std::abs(za[k] - sa.centre) > 3 * scale_a || std::abs(zc[k] - sc.centre) > 3 * scale_c;
  };
  for (size_t block = 0; block * kBlock < za.size(); ++block) {
    const size_t first = block * kBlock, last = std::min(za.size(), first + kBlock);
    // The local scale only ever widens the test: a block with no feature beyond
    // the global 3 sigma rejects nothing either way (most blocks of a clean limb).
    bool candidates = false;
    for (size_t k = first; k < last && !candidates; ++k) candidates = beyond(k, sa.scale, sc.scale);
    if (!candidates) continue;
    const size_t lo = first > kHalfWindow ? first - kHalfWindow : 0;
    const size_t hi = std::min(za.size(), last + kHalfWindow);
    const double local_a = RobustCentreAndScale({za.begin() + lo, za.begin() + hi}, sa).scale,
                 local_c = RobustCentreAndScale({zc.begin() + lo, zc.begin() + hi}, sc).scale;
    const double scale_a = local_a > kTextured * sa.scale ? local_a : sa.scale,
                 scale_c = local_c > kTextured * sc.scale ? local_c : sc.scale;
    for (size_t k = first; k < last; ++k)
      if (beyond(k, scale_a, scale_c)) pts[idx[point_of[k]]].flag = PointFlag::kLocalCircle17;
  }
}

// The window [lo, hi) of sorted AngleOrderKeys (three copies of them: the
// wrap) within the angle w of the point of key a0 and direction u, where
// sin w = sin_w (all of them for sin_w > 1: the disk of radius r_o about the
// point holds (0, 0)), moved along the points in angle order. The keys of u
// turned by -w and +w bound it: no asin for w, no atan2 for the order, and the
// position angle's cosine and sine are the point's direction.
struct AngleWindow {
  const std::vector<double>& ang3;
  size_t lo = 0, hi = 0;
  void Move(double a0, const Eigen::Vector2d& u, double sin_w) {
    const double cos_w = std::sqrt(std::max(0.0, 1.0 - sin_w * sin_w));
    double from = AngleOrderKey(u.y() * cos_w - u.x() * sin_w, u.x() * cos_w + u.y() * sin_w);
    double to = AngleOrderKey(u.y() * cos_w + u.x() * sin_w, u.x() * cos_w - u.y() * sin_w);
    if (from > a0) from -= 4.0;                       // turned past -pi
    if (to < a0) to += 4.0;                           // past pi
    if (sin_w > 1.0) from = a0 - 2.0, to = a0 + 2.0;  // -pi to pi about a0
    while (ang3[lo] < from) ++lo;
    while (lo > 0 && ang3[lo - 1] >= from) --lo;  // a wider window than the last point's
    if (hi < lo) hi = lo;
    while (hi < ang3.size() && ang3[hi] <= to) ++hi;
    while (hi > lo && ang3[hi - 1] > to) --hi;
  }
};

// The kept points in position-angle order with what both forms of (17)
// need: three copies of their AngleOrderKeys (the wrap, the key's period
// being 4) and of their coordinates, copied in one loop (no modulo).
// Neighbours lie within r_o of a point: every point of the disk of radius r_o
// about c lies within asin(r_o / |c|) of c's position angle, so that window
// holds all of them and few more; the fits keep those within r_o.
struct PointsAlongLimb {
  std::vector<size_t> idx;  // point i of the order is pts[idx[i]]
  std::vector<double> ang3, sorted_x, sorted_y;
  size_t size() const { return idx.size(); }
  Eigen::Vector2d At(size_t i) const { return {sorted_x[i], sorted_y[i]}; }
};

PointsAlongLimb OrderAlongLimb(const std::vector<EdgePointRecord>& pts) {
  PointsAlongLimb o;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].flag == PointFlag::kKept) o.idx.push_back(i);
  if (o.idx.size() < 10) return o;
  std::vector<double> angle(pts.size());  // AngleOrderKey: the order of atan2 without it
  for (size_t i : o.idx) angle[i] = AngleOrderKey(pts[i].aux_m.y(), pts[i].aux_m.x());
  {  // idx in angle order (equal angles by index), by SortPairs' radix sort
    std::vector<std::pair<double, size_t>> by_angle;
    by_angle.reserve(o.idx.size());
    for (size_t i : o.idx) by_angle.emplace_back(angle[i], i);
    SortPairs(by_angle);
    for (size_t k = 0; k < o.idx.size(); ++k) o.idx[k] = by_angle[k].second;
  }
  const size_t n = o.idx.size();
  o.ang3.resize(3 * n), o.sorted_x.resize(3 * n), o.sorted_y.resize(3 * n);
  for (size_t k = 0; k < n; ++k)
    for (size_t copy = 0; copy < 3; ++copy) {
      o.ang3[k + copy * n] = angle[o.idx[k]] + 4.0 * (static_cast<double>(copy) - 1.0);
      o.sorted_x[k + copy * n] = pts[o.idx[k]].aux_m.x(), o.sorted_y[k + copy * n] = pts[o.idx[k]].aux_m.y();
    }
  return o;
}

}  // namespace

void RejectByLocalShape17(std::vector<EdgePointRecord>& pts, double r_o, bool per_point_sigma) {
  const PointsAlongLimb along = OrderAlongLimb(pts);
  const size_t n = along.size();
  if (n < 10) return;
  std::vector<RobustFeatures> robust_features(n);  // angle_sigma 0: no arc
  AngleWindow win{along.ang3};
  const SimdLevel simd = ActiveSimdLevel();
  ResidualScale residual_scale;
  LocalPoints local;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d c = along.At(i);
    const double c_norm = c.norm();
    win.Move(along.ang3[i + n], c / c_norm, c_norm > r_o ? r_o / c_norm : 2.0);
    residual_scale.recompute = i % 4 == 0;
    // Refitted without the neighbours far off the first arc, in every band:
    // an impulse spike on a visible limb bends every arc within r_o of it.
    ArcSums sums;
    GatherArcNeighbours(along.sorted_x, along.sorted_y, win.lo, win.hi, c, r_o, simd, &local, &sums);
    if (const auto arc = FitLocalArcRobust(local, sums, -0.5 * r_o / c_norm, simd, &residual_scale))
      robust_features[i] = Features(*arc, r_o);
  }
  if (!per_point_sigma)  // one sigma for every point: the robust scale of the features themselves
    for (auto& f : robust_features)
      if (f.angle_sigma > 0) f.angle_sigma = f.curvature_sigma = 1.0;
  std::vector<Eigen::Vector2d> direction(n);
  for (size_t i = 0; i < n; ++i) direction[i] = pts[along.idx[i]].aux_m.normalized();
  RemoveLimbShapeFromAngles(robust_features, direction);
  FlagStandardised(robust_features, along.idx, pts);
}

void RejectByLocalCircle17(std::vector<EdgePointRecord>& pts, double r_o) {
  const PointsAlongLimb along = OrderAlongLimb(pts);
  const size_t n = along.size();
  if (n < 10) return;
  std::vector<double> g(n, std::nan("")), radius(n, std::nan(""));
  AngleWindow win{along.ang3};
  LocalPoints local;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d c = along.At(i);
    const double c_norm = c.norm();
    win.Move(along.ang3[i + n], c / c_norm, c_norm > r_o ? r_o / c_norm : 2.0);
    GatherNeighbours(along.sorted_x, along.sorted_y, win.lo, win.hi, c, r_o, &local);
    const auto lc = FitLocalCircle(local);
    if (!lc) continue;
    // The paper's G: cosine between the directions to (0, 0) and to the local centre, and R.
    const Eigen::Vector2d u = -c, v = r_o * lc->centre;
    radius[i] = r_o * std::sqrt(lc->r2);
    g[i] = u.dot(v) / (u.norm() * v.norm());
  }
  // The paper's test: mean and standard deviation of G and R.
  const CentreAndScale g_stats = MeanAndDeviationOfFinite(g), r_stats = MeanAndDeviationOfFinite(radius);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(g[i])) continue;
    if (std::abs(g[i] - g_stats.centre) > 3 * g_stats.scale || std::abs(radius[i] - r_stats.centre) > 3 * r_stats.scale)
      pts[along.idx[i]].flag = PointFlag::kLocalCircle17;
  }
}

namespace {

// normal(j, k) += (sign b_j) b_k for k <= j (column-major, `cols` x `cols`)
// and rhs_j += (sign b_j) value, over the row b of `cols` values. kCols > 0:
// that many, known when compiled, and the row copied, so that the loops
// unroll and the row stays in registers (the same sums, point by point, in
// the same order).
template <int kCols>
void AddNormalRow(const double* row, double value, double sign, Eigen::Index cols, double* normal, double* rhs) {
  if constexpr (kCols > 0) {
    double b[kCols], sb[kCols];  // copied: normal may alias the row as far as the compiler knows
    for (int j = 0; j < kCols; ++j) b[j] = row[j], sb[j] = sign * row[j];
    for (int k = 0; k < kCols; ++k)
      for (int j = k; j < kCols; ++j) normal[k * kCols + j] += sb[j] * b[k];
    for (int j = 0; j < kCols; ++j) rhs[j] += sb[j] * value;
  } else {
    for (Eigen::Index k = 0; k < cols; ++k)
      for (Eigen::Index j = k; j < cols; ++j) normal[k * cols + j] += (sign * row[j]) * row[k];
    for (Eigen::Index j = 0; j < cols; ++j) rhs[j] += (sign * row[j]) * value;
  }
}

// The least-squares coefficients of the series from the normal equations
// (normal: lower triangle), or where those are ill-conditioned from a QR of
// the kept points' rows. On a short arc cos k phi and sin k phi are nearly
// dependent: Himawari-8 B11's southern segment (72 deg of limb) gave the
// normal matrix a reciprocal condition of 1.4e-13, and its LDLT moved the
// residuals by 0.3 % of the 3-sigma limit with the summation order alone
// (two orders flagged different points). Below 1e-8 the fitted radii from the
// normal equations could be off by a centimetre or more (1e-8 of 6.4e6 m);
// a column-pivoted QR's error grows with the square root of that condition.
Eigen::VectorXd FourierCoefficients(const Eigen::MatrixXd& normal, const Eigen::VectorXd& rhs,
                                    const std::vector<double>& basis, const std::vector<double>& radius,
                                    const std::vector<size_t>& idx) {
  const Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> ldlt(normal);
  if (ldlt.info() == Eigen::Success && ldlt.rcond() >= 1e-8) return ldlt.solve(rhs);
  const Eigen::Index cols = normal.cols();
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(idx.size()), cols);
  Eigen::VectorXd r(static_cast<Eigen::Index>(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) {
    rows.row(static_cast<Eigen::Index>(k)) =
        Eigen::Map<const Eigen::RowVectorXd>(basis.data() + idx[k] * static_cast<size_t>(cols), cols);
    r[static_cast<Eigen::Index>(k)] = radius[idx[k]];
  }
  return rows.colPivHouseholderQr().solve(r);
}

}  // namespace

void RejectByFourier18(std::vector<EdgePointRecord>& pts, int terms, int passes, bool robust) {
  const auto cols = static_cast<Eigen::Index>(2 * terms + 1);
  const std::size_t stride = static_cast<std::size_t>(cols);
  // Radius of every point and its row of the basis (1, cos phi, sin phi, ...,
  // cos L phi, sin L phi) by the angle-addition recurrence from cos phi = x / r
  // and sin phi = y / r (no atan2, cos and sin a point), rows one after another.
  std::vector<double> basis(pts.size() * stride), radius(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d& p = pts[i].aux_m;
    const double r = p.norm(), c1 = r > 0 ? p.x() / r : 1.0, s1 = r > 0 ? p.y() / r : 0.0;
    radius[i] = r;
    double* row = basis.data() + i * stride;
    row[0] = 1.0;
    double c = 1.0, s = 0.0;
    for (int k = 1; k <= terms; ++k) {
      const double ck = c * c1 - s * s1, sk = s * c1 + c * s1;
      c = ck, s = sk;
      row[2 * k - 1] = c, row[2 * k] = s;
    }
  }
  // The normal equations of the kept points (lower triangle), taken once; a
  // pass after the first takes out the rows of the points the last one rejected
  // (few, and every basis value is at most 1 in size).
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(cols, cols);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(cols);
  auto add = [&](size_t i, double sign) {
    const double* row = basis.data() + i * stride;
    if (cols == 9)  // the default 4 terms
      AddNormalRow<9>(row, radius[i], sign, cols, normal.data(), rhs.data());
    else
      AddNormalRow<0>(row, radius[i], sign, cols, normal.data(), rhs.data());
  };
  std::vector<size_t> idx, rejected;
  for (size_t i = 0; i < pts.size(); ++i)
    if (pts[i].flag == PointFlag::kKept) idx.push_back(i), add(i, 1.0);
  std::vector<double> d;
  for (int pass = 0; pass < passes; ++pass) {
    for (size_t i : rejected) add(i, -1.0);
    if (static_cast<Eigen::Index>(idx.size()) <= 2 * cols) return;
    const Eigen::VectorXd coef = FourierCoefficients(normal, rhs, basis, radius, idx);
    d.resize(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) {
      const double* row = basis.data() + idx[k] * stride;
      double fitted = 0.0;
      for (Eigen::Index j = 0; j < cols; ++j) fitted += row[j] * coef[j];
      d[k] = radius[idx[k]] - fitted;
    }
    CentreAndScale stats = MeanAndDeviationOfFinite(d);
    if (robust) stats = RobustCentreAndScale(d, stats);
    rejected.clear();
    std::vector<size_t> kept;
    kept.reserve(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) {
      if (std::abs(d[k] - stats.centre) > 3 * stats.scale) {
        pts[idx[k]].flag = PointFlag::kFourier18;
        rejected.push_back(idx[k]);
      } else {
        kept.push_back(idx[k]);
      }
    }
    if (rejected.empty()) return;
    idx.swap(kept);
  }
}

}  // namespace limbus
