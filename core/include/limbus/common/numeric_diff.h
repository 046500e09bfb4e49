// limbus/common/numeric_diff.h -- central-difference Jacobians.
//
// Column k of the Jacobian of residuals(x) : R^N -> R^M with respect to
// parameter indices[k] is (residuals(x+) - residuals(x-)) / (2 h_k), where x+
// and x- are x0 with perturb(x, indices[k], +-h_k) applied. The default
// perturbation adds the step to that parameter; a caller whose parameters are
// tied (b = a / ratio) passes one that moves the tied ones along. The error
// is O(h^2) in the third derivative plus O(eps / h) rounding: the callers use
// h = 1e-6 to 1e-7 of the parameter's scale.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace limbus {

template <int N>
void AddToParameter(Eigen::Matrix<double, N, 1>& x, int index, double delta) {
  x[index] += delta;
}

template <int N, typename Residuals, typename Perturb>
Eigen::MatrixXd CentralDifferenceJacobian(const Eigen::Matrix<double, N, 1>& x0, const std::vector<int>& indices,
                                          const std::vector<double>& steps, Residuals&& residuals, Perturb&& perturb) {
  Eigen::MatrixXd jacobian;
  for (size_t k = 0; k < indices.size(); ++k) {
    Eigen::Matrix<double, N, 1> xp = x0, xm = x0;
    perturb(xp, indices[k], steps[k]);
    perturb(xm, indices[k], -steps[k]);
    const Eigen::VectorXd column = (residuals(xp) - residuals(xm)) / (2 * steps[k]);
    if (k == 0) jacobian.resize(column.size(), static_cast<Eigen::Index>(indices.size()));
    jacobian.col(static_cast<Eigen::Index>(k)) = column;
  }
  return jacobian;
}

template <int N, typename Residuals>
Eigen::MatrixXd CentralDifferenceJacobian(const Eigen::Matrix<double, N, 1>& x0, const std::vector<int>& indices,
                                          const std::vector<double>& steps, Residuals&& residuals) {
  return CentralDifferenceJacobian(x0, indices, steps, residuals, AddToParameter<N>);
}

}  // namespace limbus
