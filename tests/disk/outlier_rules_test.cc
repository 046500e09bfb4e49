// The outlier rules (16)-(18) (SPEC 1.6, disk/outlier_rules.h) on clean
// synthetic limbs with spikes, wrong curvatures and sparse arcs: what each
// rejects of Gaussian points and what it must catch.
#include "limbus/disk/outlier_rules.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "limbus/common/statistics.h"
#include "limbus/conventions.h"
#include "limbus/geometry/conic.h"

namespace limbus {
namespace {

std::vector<EdgePointRecord> CleanLimb(const Ellipse& e, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  std::vector<EdgePointRecord> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = e.PointAt(2 * kPi * i / n);
    EdgePointRecord r;
    r.aux_m = p + noise(rng) * (p - e.centre).normalized();
    out.push_back(r);
  }
  return out;
}

const Ellipse kLimb{{3000.0, -2000.0}, 6452000.0, 6430000.0, 0.0};

TEST(OutlierRules, Radius16RejectsPointsOutsideTheAnnulus) {
  auto pts = CleanLimb(kLimb, 4000, 300.0, 1);
  pts[10].aux_m *= 0.9;   // 645 km inside: a terminator or a cloud edge
  pts[20].aux_m *= 1.05;  // outside: a star
  RejectByRadius16(pts, 6.3e6, 6.6e6);
  EXPECT_EQ(pts[10].flag, PointFlag::kRadius16);
  EXPECT_EQ(pts[20].flag, PointFlag::kRadius16);
  EXPECT_EQ(std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kKept; }), 3998);
}

// The paper's form of (17): a local circle and the mean and standard
// deviation of G and R. A point 30 km off the limb bends every circle of its
// neighbourhood, but its own circle's centre leaves the direction to (0, 0)
// furthest: it is flagged, and a clean limb's points stay (3 standard
// deviations keep 99.7 % of Gaussian values; neighbouring circles share most
// of their points, so allow 3 % for the sampling of that share).
TEST(OutlierRules, PapersLocalCircle17FlagsASpikeAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 6000, 200.0, 3);
  pts[3000].aux_m += 30e3 * pts[3000].aux_m.normalized();
  RejectByLocalCircle17(pts, 150e3);
  EXPECT_EQ(pts[3000].flag, PointFlag::kLocalCircle17);
  const auto rejected =
      std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kLocalCircle17; });
  EXPECT_LT(rejected, 0.03 * 6000);
}

TEST(OutlierRules, LocalCircle17RejectsAWrongCurvatureAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 6000, 200.0, 2);
  // A short arc of a small circle (a cloud top on the limb, 40 km across) replaces 20 points.
  const Eigen::Vector2d at = kLimb.PointAt(1.0);
  const Eigen::Vector2d out = (at - kLimb.centre).normalized(), along(-out.y(), out.x());
  for (int k = 0; k < 20; ++k) {
    const double t = -1.2 + 2.4 * k / 19.0;
    pts[static_cast<size_t>(950 + k)].aux_m = at + 20e3 * (std::sin(t) * along + (std::cos(t) - 0.5) * out);
  }
  // r_o = 150 km: the limb's sagitta over it (1.7 km) stands well above the 200 m noise.
  RejectByLocalShape17(pts, 150e3);
  int bump_rejected = 0, far_rejected = 0, far = 0;
  for (int k = 0; k < 20; ++k) bump_rejected += pts[static_cast<size_t>(950 + k)].flag == PointFlag::kLocalCircle17;
  // Clean points farther than r_o (23 points) from the bump, whose local fits never
  // see it: two features at 3 sigma reject 0.54 % of Gaussian points; neighbouring
  // fits share most of their ~46 points, so the limb's 6000 give some 130
  // independent values and 3 standard errors are 3 sqrt(0.0054 / 130) = 1.9 %.
  for (size_t k = 0; k < pts.size(); ++k) {
    if (k + 23 >= 950 && k < 970 + 23) continue;
    ++far;
    far_rejected += pts[k].flag == PointFlag::kLocalCircle17;
  }
  EXPECT_GE(bump_rejected, 15);
  EXPECT_LT(far_rejected, (0.0054 + 0.019) * far);  // clean limb points stay
}

// The share of a clean limb's points rule (17) rejects is what two 3-sigma
// tests reject of Gaussian features, 0.54 %, on limbs whose centre is off the
// reference's by up to 46 km (about 4' of pointing) and tilted by up to
// 0.23 deg: the normal's lean off the radius that both give (a sinusoid in
// position angle, 10x a local fit's angle noise) is not taken for outliers.
// 20 limbs of 6000 points, each some 130 independent neighbourhoods: one
// standard error is sqrt(0.0054 / 2600) = 0.14 %, three 0.43 % (the rule with
// local circles: 1.05 %).
TEST(OutlierRules, LocalCircle17RejectsTheGaussianShareOfCleanOffCentreLimbs) {
  for (bool per_point_sigma : {false, true}) {
    long long rejected = 0, total = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      const Ellipse limb{
          {3000.0 + 20e3 * (seed % 3), -2000.0 - 15e3 * (seed % 2)}, 6452000.0, 6430000.0, 0.001 * (seed % 5)};
      auto pts = CleanLimb(limb, 6000, 200.0, seed);
      RejectByLocalShape17(pts, 150e3, per_point_sigma);
      for (const auto& p : pts) rejected += p.flag == PointFlag::kLocalCircle17, ++total;
    }
    const double rate = static_cast<double>(rejected) / static_cast<double>(total);
    std::printf("[ rule 17 ] per-point sigma %d: %.2f %% of clean off-centre limbs rejected\n", per_point_sigma,
                100 * rate);
    EXPECT_GT(rate, 0.0054 - 0.0043) << per_point_sigma;
    EXPECT_LT(rate, 0.0054 + 0.0043) << per_point_sigma;
  }
}

// A clean limb whose points are twice as dense at some position angles as at
// others (area-mode points on a pixel grid: one per line or column near the
// axes, fewer at 45 deg) and carry a few spikes: the robust rule (17) judges
// each point by its own local fit's sigma and fits past the spikes, so it
// keeps the clean points of the sparse arcs. Bound: two features tested at 3
// sigma reject 0.54 % of Gaussian points; the features of neighbours share
// most of their points (about 100 per neighbourhood, so 10 limbs of 4200
// points give some 420 independent values), which puts 3 standard errors at
// 3 sqrt(0.0054 / 420) = 1.1 %: the rate must stay under 1.7 %. With one
// scale for all points, 8.5 % fell out.
TEST(OutlierRules, LocalCircle17KeepsCleanPointsWhereThePointsAreSparse) {
  long long clean = 0, rejected = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, 200.0);
    std::vector<EdgePointRecord> pts;
    for (double t = 0; t < 2 * kPi;) {
      EdgePointRecord r;
      const Eigen::Vector2d p = kLimb.PointAt(t);
      r.aux_m = p + noise(rng) * (p - kLimb.centre).normalized();
      pts.push_back(r);
      t += 2 * kPi / 6000.0 * (1.0 + 0.5 * (1.0 - std::cos(4 * t)));  // density 1x to 2x every 90 deg
    }
    for (size_t k = 50; k < pts.size(); k += 400) pts[k].aux_m *= 1.0 + 3000.0 / 6.45e6;  // 3 km spikes
    RejectByLocalShape17(pts, 150e3, true);
    for (size_t k = 0; k < pts.size(); ++k) {
      if (k >= 50 && (k - 50) % 400 == 0) continue;
      ++clean;
      rejected += pts[k].flag == PointFlag::kLocalCircle17;
    }
  }
  const double rate = static_cast<double>(rejected) / static_cast<double>(clean);
  std::printf("[ rule 17 ] %lld of %lld clean points rejected (%.2f %%)\n", rejected, clean, 100 * rate);
  EXPECT_LT(rate, 0.017);
}

TEST(OutlierRules, Fourier18RejectsRadialSpikesAndKeepsTheLimb) {
  auto pts = CleanLimb(kLimb, 5000, 300.0, 3);
  for (int k = 0; k < 30; ++k) pts[static_cast<size_t>(100 * k + 7)].aux_m *= 1.0 + 4000.0 / 6.45e6;  // 4 km spikes
  RejectByFourier18(pts, 4, 3);
  int spikes = 0;
  for (int k = 0; k < 30; ++k) spikes += pts[static_cast<size_t>(100 * k + 7)].flag == PointFlag::kFourier18;
  EXPECT_EQ(spikes, 30);
  const auto rejected =
      std::count_if(pts.begin(), pts.end(), [](const auto& p) { return p.flag == PointFlag::kFourier18; });
  EXPECT_LT(rejected, 30 + 50);  // about 0.3 % of clean Gaussian points per pass at 3 sigma
}

// The flags of RejectByFourier18's passes on `pts` solved by an SVD (Eigen's
// BDCSVD, a solver of its own); `near_limit` counts the points whose residual
// lies within 1 % of the 3-sigma limit, and `rcond` is the first pass's
// normal matrix's reciprocal condition.
std::vector<PointFlag> Fourier18BySvd(const std::vector<EdgePointRecord>& pts, int terms, int* near_limit,
                                      double* rcond) {
  std::vector<PointFlag> want(pts.size(), PointFlag::kKept);
  std::vector<size_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::MatrixXd basis(static_cast<Eigen::Index>(idx.size()), 2 * terms + 1);
    Eigen::VectorXd radius(basis.rows());
    for (size_t k = 0; k < idx.size(); ++k) {
      const Eigen::Vector2d& p = pts[idx[k]].aux_m;
      const double phi = std::atan2(p.y(), p.x());
      const auto row = static_cast<Eigen::Index>(k);
      radius[row] = p.norm();
      basis(row, 0) = 1.0;
      for (int j = 1; j <= terms; ++j) basis(row, 2 * j - 1) = std::cos(j * phi), basis(row, 2 * j) = std::sin(j * phi);
    }
    if (pass == 0) *rcond = Eigen::LDLT<Eigen::MatrixXd>(Eigen::MatrixXd(basis.transpose() * basis)).rcond();
    const Eigen::VectorXd coef = basis.bdcSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(radius);
    const Eigen::VectorXd residual = radius - basis * coef;
    const std::vector<double> d(residual.data(), residual.data() + residual.size());
    const CentreAndScale stats = RobustCentreAndScale(d, MeanAndDeviationOfFinite(d));
    std::vector<size_t> kept;
    for (size_t k = 0; k < idx.size(); ++k) {
      const double z = std::abs(d[k] - stats.centre) / (3 * stats.scale);
      *near_limit += std::abs(z - 1.0) < 0.01;
      if (z > 1.0) {
        want[idx[k]] = PointFlag::kFourier18;
      } else {
        kept.push_back(idx[k]);
      }
    }
    if (kept.size() == idx.size()) break;
    idx.swap(kept);
  }
  return want;
}

// On a short arc the series' terms are nearly dependent (Himawari-8 B11's
// southern segment, 72 deg of limb: a reciprocal condition of 1.4e-13 of the
// normal matrix, whose LDLT moved the residuals by 0.3 % of the 3-sigma limit
// with the summation order alone, and flagged other points). The rule's flags
// are those of the same passes solved by an SVD, not rounding's. Here 45 deg
// arcs of 3000 points (reciprocal condition below 1e-15): the normal
// equations' LDLT flagged 34 of the 60000 points otherwise.
TEST(OutlierRules, Fourier18OnAShortArcFlagsWhatAnSvdSolutionFlags) {
  constexpr int kPoints = 3000, kTerms = 4, kArcs = 20;
  int differ = 0, near_limit = 0;
  for (unsigned seed = 1; seed <= kArcs; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, 1000.0);
    std::vector<EdgePointRecord> pts;
    for (int i = 0; i < kPoints; ++i) {
      const double t = -kPi / 2 + (i / (kPoints - 1.0) - 0.5) * RadFromDeg(45.0);
      const Eigen::Vector2d p = kLimb.PointAt(t);
      EdgePointRecord r;
      r.aux_m = p + (noise(rng) + (i % 50 == 0 ? 8000.0 : 0.0)) * (p - kLimb.centre).normalized();  // 8 km spikes
      pts.push_back(r);
    }
    double rcond = 0.0;
    const std::vector<PointFlag> want = Fourier18BySvd(pts, kTerms, &near_limit, &rcond);
    EXPECT_LT(rcond, 1e-8) << "seed " << seed << ": not the ill-conditioned case";
    EXPECT_GE(std::count(want.begin(), want.end(), PointFlag::kFourier18), kPoints / 50) << "the spikes";
    RejectByFourier18(pts, kTerms, 3);
    for (size_t i = 0; i < pts.size(); ++i) differ += pts[i].flag != want[i];
  }
  std::printf("[ rule 18 ] %d of %d points flagged otherwise than by the SVD (%d within 1 %% of the limit)\n", differ,
              kPoints * kArcs, near_limit);
  EXPECT_EQ(differ, 0);
  EXPECT_GT(near_limit, 0) << "no point near the limit: the comparison would pass whatever the solve";
}

}  // namespace
}  // namespace limbus
