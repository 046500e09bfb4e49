// The chip fits' tabulated normal CDF and density against the C library's
// erfc and exp (an independent implementation) on a grid far finer than the
// table's knots, and its behaviour beyond the table and at NaN.
#include "landmarks/normal_table.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace limbus {
namespace {

TEST(NormalTable, AgreesWithErfcAndExpToOnePartInABillion) {
  const NormalTable& table = NormalTable::Get();
  double worst_cdf = 0.0, worst_pdf = 0.0;
  for (double u = -10.0; u <= 10.0; u += 1.0 / 1024 + 1e-7) {  // off the knots (every 1/64)
    double cdf, pdf;
    table.At(u, &cdf, &pdf);
    worst_cdf = std::max(worst_cdf, std::abs(cdf - 0.5 * std::erfc(-u / std::sqrt(2.0))));
    worst_pdf = std::max(worst_pdf, std::abs(pdf - std::exp(-0.5 * u * u) / std::sqrt(2.0 * M_PI)));
  }
  // Cubic Hermite over h = 1/64: h^4 / 384 max|f''''| = 1.6e-10 x 0.55 (CDF), x 1.2 (density).
  EXPECT_LT(worst_cdf, 1e-9);
  EXPECT_LT(worst_pdf, 1e-9);
}

TEST(NormalTable, IsExactAtTheEndsAndPassesNanOn) {
  const NormalTable& table = NormalTable::Get();
  double cdf, pdf;
  table.At(0.0, &cdf, &pdf);
  EXPECT_DOUBLE_EQ(cdf, 0.5);
  table.At(-std::numeric_limits<double>::infinity(), &cdf, &pdf);
  EXPECT_EQ(cdf, 0.0);
  EXPECT_EQ(pdf, 0.0);
  table.At(std::numeric_limits<double>::infinity(), &cdf, &pdf);
  EXPECT_EQ(cdf, 1.0);
  table.At(std::nan(""), &cdf, &pdf);
  EXPECT_TRUE(std::isnan(cdf) && std::isnan(pdf));
}

}  // namespace
}  // namespace limbus
