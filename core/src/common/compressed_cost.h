// core/src/common/compressed_cost.h -- a least-squares cost of many residuals
// in one small parameter block, handed to Ceres as P + 1 residuals that give
// the solver the same cost, gradient and Gauss-Newton matrix.
//
// With J = Q R (thin QR, J of m x P) and r the inner cost's residuals, Ceres
// is given r' = [(Q^T r)_0..P-1, |(Q^T r)_P..m-1|] and J' = [R; 0] (R from
// the normal equations where they are positive definite):
// |r'| = |r|, J'^T J' = J^T J and J'^T r' = J^T r, so every trust-region step
// (which depends on the cost, J^T J and J^T r only) is the one the full problem
// gives, to rounding. A cost-only evaluation is handed [0, ..., 0, |r|]: Ceres
// uses only its norm. Ceres's own handling of the m x P Jacobian (copies,
// scaling, validity checks, the product) cost more than the residuals did: on
// the SEVIRI-like sample's 8000 points (the correction estimate, the geometric
// ellipse fit).
//
// For one residual block without a loss function, whose Ceres problem
// evaluates it on one thread (the scratch buffers are the object's own).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <ceres/cost_function.h>
#include <ceres/sized_cost_function.h>

#include "limbus/common/normal_equations.h"

namespace limbus {

template <int P>
class CompressedCost final : public ceres::SizedCostFunction<P + 1, P> {
  static_assert(P > 1, "one parameter block of at least two parameters");

 public:
  explicit CompressedCost(std::unique_ptr<ceres::CostFunction> inner) : inner_(std::move(inner)) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int m = inner_->num_residuals();
    residual_.resize(m);
    Eigen::Map<Eigen::Matrix<double, P + 1, 1>> out(residuals);
    out.setZero();
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      if (!inner_->Evaluate(parameters, residual_.data(), nullptr)) return false;
      out[P] = residual_.norm();
      return true;
    }
    jacobian_.resize(m, P);
    double* inner_jacobians[1] = {jacobian_.data()};
    if (!inner_->Evaluate(parameters, residual_.data(), inner_jacobians)) return false;
    Eigen::Map<Eigen::Matrix<double, P + 1, P, Eigen::RowMajor>> j_out(jacobians[0]);
    j_out.setZero();
    if (m <= P) {  // nothing to compress
      out.head(m) = residual_;
      j_out.topRows(m) = jacobian_;
      return true;
    }
    // R from the Cholesky factor of J^T J with its columns scaled to unit norm
    // (angles in radians beside heights in metres), Q^T r = R^-T J^T r, and
    // |r|^2 - |Q^T r|^2 for the rest. A rank-deficient J (no positive-definite
    // J^T J) goes through Householder QR instead.
    Eigen::Matrix<double, P, P> h;
    Eigen::Matrix<double, P, 1> g;
    NormalEquations<P>(jacobian_, residual_, &h, &g);
    const Eigen::Matrix<double, P, 1> scale = h.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::LLT<Eigen::Matrix<double, P, P>> llt(scale.asDiagonal() * h * scale.asDiagonal());
    if (scale.allFinite() && llt.info() == Eigen::Success) {
      const Eigen::Matrix<double, P, P> upper = llt.matrixU();
      const Eigen::Matrix<double, P, P> r_factor = upper * scale.cwiseInverse().asDiagonal();
      const Eigen::Matrix<double, P, 1> head = r_factor.transpose().template triangularView<Eigen::Lower>().solve(g);
      out.template head<P>() = head;
      out[P] = std::sqrt(std::max(0.0, residual_.squaredNorm() - head.squaredNorm()));
      j_out.template topRows<P>() = r_factor;
      return true;
    }
    qr_.compute(jacobian_);
    rotated_ = residual_;
    rotated_.applyOnTheLeft(qr_.householderQ().adjoint());
    out.template head<P>() = rotated_.template head<P>();
    out[P] = rotated_.tail(m - P).norm();
    j_out.template topRows<P>() = qr_.matrixQR().template topRows<P>().template triangularView<Eigen::Upper>();
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  // Scratch, reused between evaluations (Ceres's calls on one thread).
  mutable Eigen::VectorXd residual_, rotated_;
  mutable Eigen::Matrix<double, Eigen::Dynamic, P, Eigen::RowMajor> jacobian_;
  mutable Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, P>> qr_;
};

}  // namespace limbus
