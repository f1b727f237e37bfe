#pragma once
// The reference: the paper's original six equations in six unknowns (phi, theta, l, l1, l2,
// l3) -- Eq. 7 three times, Eq. 13, and the two components of Eq. 14, with the growth
// scaling of Eqs. 21-23 -- solved generically by Levenberg-Marquardt (Ceres' TinySolver with
// automatic derivatives). Used by tests and benchmarks to check the 3x3 reduction.
// Singular at the straight configuration (phi undefined): use it for bent robots.
#include <Eigen/Core>

#include "vine/kinematics.hpp"

namespace vine::testing {

struct SixEquationSolution {
  double phi_rad, theta_rad, length_m;
  Eigen::Vector3d spam_lengths_m;
  bool converged;
  double max_residual;
};

SixEquationSolution solveSixEquations(const RobotParameters& robot, double alpha,
                                      const Pressures& pressures_kpa);

}  // namespace vine::testing
