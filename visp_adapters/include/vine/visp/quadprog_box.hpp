#pragma once
// The box-constrained least squares of Eq. 44 solved by ViSP's vpQuadProg, with the box
// written as inequalities C x <= d, C = [I; -I], d = [upper; -lower]. The reference for
// libvine's BVLS (tests) and its comparison in vine_bench. vpQuadProg returns one minimiser
// (not the least-pressure one): compare costs and fitted values A x, not x.
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpQuadProg.h>

#include <Eigen/Core>

#include "vine/servo/bounded_least_squares.hpp"

namespace vine::visp {

class QuadProgBoxSolver {
 public:
  QuadProgBoxSolver();

  /// False if vpQuadProg reports failure. Reuses its matrices. `warm_start` keeps
  /// vpQuadProg's active set from the previous call; off by default because, with this
  /// rank-deficient cost (2 rows, 3 unknowns), ViSP 3.5's warm start from another problem's
  /// active set returned a suboptimal point in 28 of 2000 random problems; even after
  /// resetActiveSet() some remained (its inactive set persists). Cold = a new vpQuadProg.
  bool solve(const servo::BoxLeastSquaresProblem& problem, Eigen::Vector3d& x,
             bool warm_start = false);

 private:
  vpQuadProg solver_;
  vpMatrix Q_, C_;
  vpColVector r_, d_, x_;
};

}  // namespace vine::visp
