// NormalEquations (common/normal_equations.h): J^T J and J^T r to within the
// rounding bound of a sum, in the order the header fixes (even rows and odd
// rows apart, each in row order), bit for bit whatever the instruction set.
#include "limbus/common/normal_equations.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace limbus {
namespace {

struct Problem {
  std::vector<double> j, r;
};

// Columns of very different scales, as the estimate's (radians beside metres).
Problem RandomProblem(std::size_t rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  Problem p;
  p.j.resize(rows * static_cast<std::size_t>(cols));
  p.r.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    for (int c = 0; c < cols; ++c)
      p.j[i * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c)] =
          gauss(rng) * std::pow(10.0, 3 * (c % 3) - 3);
    p.r[i] = gauss(rng);
  }
  return p;
}

// The header's order written out: the even rows' sum plus the odd rows'.
double TwoLaneSum(const Problem& p, std::size_t rows, int cols, int a, int c) {
  double even = 0.0, odd = 0.0;
  for (std::size_t i = 0; i < rows; ++i) {
    const double* b = p.j.data() + i * static_cast<std::size_t>(cols);
    const double term = b[a] * (c < 0 ? p.r[i] : b[c]);
    (i % 2 == 0 ? even : odd) += term;
  }
  return even + odd;
}

TEST(NormalEquations, SumsInTheOrderTheHeaderFixes) {
  for (const int cols : {1, 2, 3, 5, 8}) {
    for (const std::size_t rows : {0u, 1u, 2u, 3u, 8u, 8001u}) {
      const Problem p = RandomProblem(rows, cols, 7u + static_cast<unsigned>(rows) + static_cast<unsigned>(cols));
      std::vector<double> jtj(static_cast<std::size_t>(cols * cols), -1.0), jtr(static_cast<std::size_t>(cols), -1.0);
      NormalEquations(p.j.data(), p.r.data(), rows, cols, jtj.data(), jtr.data());
      for (int a = 0; a < cols; ++a) {
        // Bit for bit: the SSE2 lanes and the scalar rows make the same sums.
        EXPECT_EQ(jtr[static_cast<std::size_t>(a)], TwoLaneSum(p, rows, cols, a, -1))
            << "cols " << cols << " rows " << rows << " jtr " << a;
        for (int c = 0; c < cols; ++c)
          EXPECT_EQ(jtj[static_cast<std::size_t>(c * cols + a)], TwoLaneSum(p, rows, cols, a, c))
              << "cols " << cols << " rows " << rows << " jtj " << a << ", " << c;
      }
    }
  }
}

// Against sums in long double: within the bound of a recursive sum of n
// terms, n u sum |terms| (u the double's unit roundoff; Higham, Accuracy and
// Stability of Numerical Algorithms, 4.2), with n the rows a lane adds.
TEST(NormalEquations, IsJTransposeJWithinTheRoundingBound) {
  const std::size_t rows = 8000;
  const int cols = 5;
  const Problem p = RandomProblem(rows, cols, 3);
  std::vector<double> jtj(25), jtr(5);
  NormalEquations(p.j.data(), p.r.data(), rows, cols, jtj.data(), jtr.data());
  const double u = std::numeric_limits<double>::epsilon() / 2;
  for (int a = 0; a < cols; ++a)
    for (int c = -1; c < cols; ++c) {
      long double exact = 0.0L;
      double magnitude = 0.0;
      for (std::size_t i = 0; i < rows; ++i) {
        const double* b = p.j.data() + i * cols;
        const double term = b[a] * (c < 0 ? p.r[i] : b[c]);
        exact += static_cast<long double>(term);
        magnitude += std::abs(term);
      }
      const double got = c < 0 ? jtr[static_cast<std::size_t>(a)] : jtj[static_cast<std::size_t>(c * cols + a)];
      EXPECT_LE(std::abs(got - static_cast<double>(exact)), (rows / 2 + 1) * u * magnitude) << a << ", " << c;
    }
}

TEST(NormalEquations, IsSymmetricAndLeavesTheResidualsAloneWithoutJtr) {
  const Problem p = RandomProblem(999, 5, 11);
  std::vector<double> with(25), without(25, -1.0), jtr(5);
  NormalEquations(p.j.data(), p.r.data(), 999, 5, with.data(), jtr.data());
  NormalEquations(p.j.data(), nullptr, 999, 5, without.data(), nullptr);
  EXPECT_EQ(with, without);
  for (int a = 0; a < 5; ++a)
    for (int c = 0; c < 5; ++c)
      EXPECT_EQ(with[static_cast<std::size_t>(a * 5 + c)], with[static_cast<std::size_t>(c * 5 + a)]);
}

TEST(NormalEquations, RefusesColumnCountsOutsideOneToEight) {
  std::vector<double> j(18), r(2), jtj(81), jtr(9);
  EXPECT_THROW(NormalEquations(j.data(), r.data(), 2, 0, jtj.data(), jtr.data()), std::invalid_argument);
  EXPECT_THROW(NormalEquations(j.data(), r.data(), 2, 9, jtj.data(), jtr.data()), std::invalid_argument);
}

}  // namespace
}  // namespace limbus
