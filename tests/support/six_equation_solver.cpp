#include "support/six_equation_solver.hpp"

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <Eigen/LU>
#include <cmath>

namespace vine::testing {
namespace {

// Unknowns z = (phi, theta, l, l1, l2, l3). Residuals in newtons / newton-metres.
struct SixEquations {
  RobotParameters robot;
  double alpha;
  Pressures p;

  template <typename T>
  bool operator()(const T* z, T* residual) const {
    using std::cos;
    using std::sin;
    const T& phi = z[0];
    const T& theta = z[1];
    const T& l = z[2];
    const double c = 0.5 * robot.backbone.diameter_m;
    const double K = robot.backbone.axial_stiffness_n_per_m / alpha;        // Eq. 21
    const double kappa = robot.backbone.bending_stiffness_nm_per_rad / alpha;  // Eq. 22
    T axial = K * (l - alpha * robot.backbone.equilibrium_length_m);
    T moment_x = -kappa * theta * cos(phi);
    T moment_y = -kappa * theta * sin(phi);
    for (int i = 0; i < 3; ++i) {
      const SpamParameters& s = robot.spams[i];
      const T& l_i = z[3 + i];
      // Eq. 7 (scaled by K to keep residuals commensurate).
      residual[i] = K * (l_i - (l - theta * c * cos(s.angle_rad - phi)));
      const T tension = (s.stiffness_per_kpa_n_per_m * p[i] / alpha) *  // Eqs. 3, 23
                        (l_i - alpha * s.equilibrium_length_m);
      axial += tension;                                          // Eq. 13
      moment_x += c * tension * std::cos(s.angle_rad);           // Eq. 14
      moment_y += c * tension * std::sin(s.angle_rad);
    }
    residual[3] = axial;
    residual[4] = moment_x / c;
    residual[5] = moment_y / c;
    return true;
  }
};

}  // namespace

SixEquationSolution solveSixEquations(const RobotParameters& robot, double alpha,
                                      const Pressures& p) {
  using Function = ceres::TinySolverAutoDiffFunction<SixEquations, 6, 6>;
  SixEquations equations{robot, alpha, p};
  Function function(equations);
  // Initial guess: bend 0.3 rad toward the pressure-weighted sPAM direction.
  double dir_x = 0.0, dir_y = 0.0;
  for (int i = 0; i < 3; ++i) {
    dir_x += p[i] * robot.spams[i].stiffness_per_kpa_n_per_m * std::cos(robot.spams[i].angle_rad);
    dir_y += p[i] * robot.spams[i].stiffness_per_kpa_n_per_m * std::sin(robot.spams[i].angle_rad);
  }
  const double l0 = alpha * robot.backbone.equilibrium_length_m;
  Eigen::Matrix<double, 6, 1> z;
  z << std::atan2(dir_y, dir_x), 0.3, l0, l0, l0, l0;
  ceres::TinySolver<Function> solver;
  solver.options.max_num_iterations = 100;
  solver.options.gradient_tolerance = 0.0;
  solver.options.parameter_tolerance = 1e-16;
  solver.options.function_tolerance = 0.0;
  solver.Solve(function, &z);
  // Polish with plain Newton steps: LM's stopping rules leave ~1e-9 N on some samples.
  Eigen::Matrix<double, 6, 1> r;
  Eigen::Matrix<double, 6, 6> J;
  for (int iteration = 0; iteration < 4; ++iteration) {
    function(z.data(), r.data(), J.data());
    z -= J.partialPivLu().solve(r);
  }
  function(z.data(), r.data(), nullptr);
  SixEquationSolution s;
  // A negative theta with phi + pi is the same arc: normalise.
  if (z[1] < 0) {
    z[1] = -z[1];
    z[0] += M_PI;
  }
  s.phi_rad = std::remainder(z[0], 2.0 * M_PI);
  s.theta_rad = z[1];
  s.length_m = z[2];
  s.spam_lengths_m = z.tail<3>();
  s.max_residual = r.cwiseAbs().maxCoeff();
  // Residuals are forces [N]: converged when small against the backbone's K l_eq.
  s.converged = s.max_residual < 1e-10 * robot.backbone.axial_stiffness_n_per_m *
                                     robot.backbone.equilibrium_length_m;
  return s;
}

}  // namespace vine::testing
