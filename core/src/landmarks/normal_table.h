#pragma once

// The standard normal's CDF and density together from a table every 1/64 on
// [-9, 9], cubic Hermite between the knots (the density is the CDF's slope,
// -u times the density its own): errors under 1e-9 where std::erfc and
// std::exp cost some 30 ns a pixel in the chip fits' inner loop.
#include <array>
#include <cmath>

namespace limbus {

class NormalTable {
 public:
  static const NormalTable& Get() {
    static const NormalTable table;
    return table;
  }
  void At(double u, double* cdf, double* pdf) const {
    if (!(std::abs(u) < kLimit)) {  // Phi(9) = 1 - 1e-19; NaN gives NaN
      *cdf = std::isnan(u) ? u : (u > 0 ? 1.0 : 0.0);
      *pdf = std::isnan(u) ? u : 0.0;
      return;
    }
    const double x = (u + kLimit) * kPerUnit;
    const int i = static_cast<int>(x);
    const double t = x - i, t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = 3 * t2 - 2 * t3, h11 = t3 - t2;
    const Knot& a = knots_[static_cast<size_t>(i)];
    const Knot& b = knots_[static_cast<size_t>(i) + 1];
    constexpr double h = 1.0 / kPerUnit;
    *cdf = h00 * a.cdf + h * h10 * a.pdf + h01 * b.cdf + h * h11 * b.pdf;
    *pdf = h00 * a.pdf - h * h10 * a.u * a.pdf + h01 * b.pdf - h * h11 * b.u * b.pdf;
  }

 private:
  static constexpr double kLimit = 9.0;
  static constexpr int kPerUnit = 64;
  static constexpr int kKnots = 2 * 9 * kPerUnit + 2;
  struct Knot {
    double u, cdf, pdf;
  };
  NormalTable() {
    for (int i = 0; i < kKnots; ++i) {
      const double u = -kLimit + static_cast<double>(i) / kPerUnit;
      knots_[static_cast<size_t>(i)] = {u, 0.5 * std::erfc(-u * 0.70710678118654752440),
                                        0.39894228040143267794 * std::exp(-0.5 * u * u)};
    }
  }
  std::array<Knot, kKnots> knots_{};
};

}  // namespace limbus
