#pragma once
// One step of the visual servo law (Sec. IV-C) once the Jacobian is chosen:
//
//     e      = Kp (s* - s) - Kd s_dot                                            (Eq. 43)
//     q_dot  = argmin_{lower <= q_dot <= upper} |J_s q_dot - e|^2, least pressure (Eq. 44)
//        or  = clip(J_s^+ e)                                   (Eq. 42, the baseline)
//     p_k+1  = clamp(p_k + dt q_dot, 0, p_max)
//
// with the step bounds of bounded_least_squares.hpp (so the clamp only removes rounding).
// The set-point integrates the commanded rate over the actual interval dt between updates
// (a dropped frame makes dt longer, and the bounds follow), capped at max_step_interval_s.
#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "vine/kinematics.hpp"
#include "vine/servo/bounded_least_squares.hpp"
#include "vine/servo/damped_error.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::servo {

enum class JacobianSource : std::uint8_t {
  kCalibrated,  // J_hat from start-up calibration, turned by beta (Eq. 51): the paper's way
  kModel,       // L cV_f(beta) fV_n J from libvine's kinematics (Eq. 34)
};

enum class RateSolver : std::uint8_t {
  kBoundedLeastSquares,   // Eq. 44 on the step bounds, least pressure among minimisers
  kClippedPseudoInverse,  // Eq. 42 with clipping (the baseline)
};

struct LawOptions {
  JacobianSource jacobian = JacobianSource::kCalibrated;
  RateSolver solver = RateSolver::kBoundedLeastSquares;
  double control_period_s = 1.0 / 30.0;  // camera rate; dt of the first update
  double max_step_interval_s = 0.2;      // cap on dt after a gap
  double rate_limit_kpa_per_s = std::numeric_limits<double>::infinity();
  double target_inverse_depth_per_m = 0.0;  // 1/Z for the model Jacobian; 0 = far (Eq. 39)

  /// Throws vine::InvalidInput naming the field ("law.control_period_s").
  void validate() const;
};

struct LawStep {
  Eigen::Vector2d error_rate = Eigen::Vector2d::Zero();       // e [1/s]
  Eigen::Vector3d q_dot_kpa_per_s = Eigen::Vector3d::Zero();
  Pressures setpoint_kpa = Pressures::Zero();                 // p_k+1
  int iterations = 0;                                         // solver subproblem solves
};

class ServoLaw {
 public:
  ServoLaw(const LawOptions& options, double max_pressure_kpa);

  /// One update from the last commanded set-point p_k over dt_s > 0.
  const LawStep& step(const ImageJacobian& J, const Eigen::Vector2d& s_desired,
                      const Eigen::Vector2d& s, const Eigen::Vector2d& s_dot, const Gains& gains,
                      const Pressures& setpoint_kpa, double dt_s);

  /// The same update for a given error rate e (manual steering: e = the operator's
  /// heading rate, the desired feature velocity).
  const LawStep& stepRate(const ImageJacobian& J, const Eigen::Vector2d& error_rate,
                          const Pressures& setpoint_kpa, double dt_s);

  /// Forgets the solver's warm start.
  void reset() { has_warm_start_ = false; }

  const LawOptions& options() const { return options_; }

 private:
  LawOptions options_;
  double max_pressure_kpa_;
  ActiveSet warm_start_{};
  bool has_warm_start_ = false;
  LawStep last_;
};

}  // namespace vine::servo
