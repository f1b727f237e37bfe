#pragma once
// The tests' one finite-difference Jacobian (physical Jacobian, image Jacobian, the simulator's
// energy gradient). Not Ceres' GradientChecker: it differentiates a CostFunction's residuals by
// central differences everywhere (NumericDiffCostFunction), while these checks need a
// one-sided second-order difference where a step would leave the domain (a pressure below 0,
// where Eq. 52 is steepest) and differences of values that are not vectors (a tip pose: the
// rotation vector of R(+) R(-)^T).
#include <Eigen/Core>

namespace vine::testing {

/// Column k: d value / d x_k by central differences, minus(f(x + h e_k), f(x - h e_k)) / 2h,
/// O(h^2), with h = step[k]; where x_k - h < lower[k], the one-sided second-order formula
/// (4 d(h) - d(2h)) / 2h with d(s) = minus(f(x + s e_k), f(x)). `minus(a, b)` returns the
/// difference of two values as an Eigen vector.
template <typename Vector, typename F, typename Minus>
Eigen::MatrixXd finiteDifferenceJacobian(const F& f, const Vector& x, const Vector& step, const Vector& lower,
                                         const Minus& minus) {
  Eigen::MatrixXd J;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = step[k];
    Vector dx = Vector::Zero(x.size());
    dx[k] = h;
    Eigen::VectorXd column;
    if (x[k] - h >= lower[k]) {
      column = minus(f(x + dx), f(x - dx)) / (2 * h);
    } else {
      const auto at_x = f(x);
      column = (4 * minus(f(x + dx), at_x) - minus(f(x + 2 * dx), at_x)) / (2 * h);
    }
    if (k == 0) J.resize(column.size(), x.size());
    J.col(k) = column;
  }
  return J;
}

}  // namespace vine::testing
