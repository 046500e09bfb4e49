// limbus/common/normal_equations.h -- J^T J and J^T r of a tall least-squares
// Jacobian (thousands of rows, a few columns): the fits' Gauss-Newton matrix
// and gradient, their covariances' information matrix.
//
// The sums are taken in a fixed order: the even rows and the odd rows apart,
// each in row order, then the two added. That order is the same on every
// machine (Eigen's general product blocks its sums by the cache sizes it
// detects at run time) and lets SSE2 take two rows at a time; it is faster
// than Eigen's products, which pack both operands (BM_NormalEquations against
// BM_NormalEquationsEigenPeer, docs/performance.md).
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace limbus {

// jtj (cols x cols, column-major, both triangles) and jtr (cols) of the
// row-major rows x cols Jacobian `jacobian` and the residuals; cols 1 to 8.
// jtr may be null (then the residuals are not read).
void NormalEquations(const double* jacobian, const double* residuals, std::size_t rows, int cols, double* jtj,
                     double* jtr);

template <int P>
void NormalEquations(const Eigen::Matrix<double, Eigen::Dynamic, P, Eigen::RowMajor>& jacobian,
                     const Eigen::VectorXd& residuals, Eigen::Matrix<double, P, P>* jtj,
                     Eigen::Matrix<double, P, 1>* jtr) {
  NormalEquations(jacobian.data(), residuals.data(), static_cast<std::size_t>(jacobian.rows()), P, jtj->data(),
                  jtr->data());
}

}  // namespace limbus
