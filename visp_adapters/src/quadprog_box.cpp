#include "vine/visp/quadprog_box.hpp"

namespace vine::visp {

QuadProgBoxSolver::QuadProgBoxSolver() : Q_(2, 3), C_(6, 3, 0.0), r_(2), d_(6), x_(3) {
  for (unsigned int i = 0; i < 3; ++i) {
    C_[i][i] = 1.0;       // x_i <= upper_i
    C_[i + 3][i] = -1.0;  // -x_i <= -lower_i
  }
}

bool QuadProgBoxSolver::solve(const servo::BoxLeastSquaresProblem& problem, Eigen::Vector3d& x,
                              bool warm_start) {
  if (!warm_start) solver_ = vpQuadProg();  // resetActiveSet() alone is not enough
  for (unsigned int row = 0; row < 2; ++row) {
    r_[row] = problem.b[row];
    for (unsigned int i = 0; i < 3; ++i) Q_[row][i] = problem.A(row, i);
  }
  for (unsigned int i = 0; i < 3; ++i) {
    d_[i] = problem.upper[i];
    d_[i + 3] = -problem.lower[i];
  }
  const bool ok = solver_.solveQPi(Q_, r_, C_, d_, x_);
  for (unsigned int i = 0; i < 3; ++i) x[i] = x_[i];
  return ok;
}

}  // namespace vine::visp
