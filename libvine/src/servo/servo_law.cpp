#include "vine/servo/servo_law.hpp"

#include <cmath>

#include "vine/config_error.hpp"

namespace vine::servo {

void LawOptions::validate() const {
  if (!std::isfinite(control_period_s) || control_period_s <= 0.0) {
    throw ConfigError("law.control_period_s", "must be finite and > 0");
  }
  if (!std::isfinite(max_step_interval_s) || max_step_interval_s < control_period_s) {
    throw ConfigError("law.max_step_interval_s", "must be finite and >= law.control_period_s");
  }
  if (std::isnan(rate_limit_kpa_per_s) || rate_limit_kpa_per_s <= 0.0) {
    throw ConfigError("law.rate_limit_kpa_per_s", "must be > 0 (.inf for none)");
  }
  if (!std::isfinite(target_inverse_depth_per_m) || target_inverse_depth_per_m < 0.0) {
    throw ConfigError("law.target_inverse_depth_per_m", "must be finite and >= 0");
  }
}

ServoLaw::ServoLaw(const LawOptions& options, double max_pressure_kpa)
    : options_(options), max_pressure_kpa_(max_pressure_kpa) {
  options_.validate();
  VINE_DEMAND(max_pressure_kpa_ > 0.0);
}

const LawStep& ServoLaw::step(const ImageJacobian& J, const Eigen::Vector2d& s_desired,
                              const Eigen::Vector2d& s, const Eigen::Vector2d& s_dot,
                              const Gains& gains, const Pressures& setpoint_kpa, double dt_s) {
  return stepRate(J, dampedError(s_desired, s, s_dot, gains), setpoint_kpa, dt_s);
}

const LawStep& ServoLaw::stepRate(const ImageJacobian& J, const Eigen::Vector2d& error_rate,
                                  const Pressures& setpoint_kpa, double dt_s) {
  last_.error_rate = error_rate;
  const RateBounds bounds =
      stepRateBounds(setpoint_kpa, max_pressure_kpa_, dt_s, options_.rate_limit_kpa_per_s);
  if (options_.solver == RateSolver::kClippedPseudoInverse) {
    last_.q_dot_kpa_per_s = clippedPseudoInverseRate(J, last_.error_rate, bounds);
    last_.iterations = 0;
  } else {
    BoxLeastSquaresProblem problem;
    problem.A = J;
    problem.b = last_.error_rate;
    problem.lower = bounds.lower_kpa_per_s;
    problem.upper = bounds.upper_kpa_per_s;
    problem.preferred = -setpoint_kpa / dt_s;  // least next set-point |p_k + dt q_dot|
    const BoxLeastSquaresResult result =
        solveBoxLeastSquares(problem, has_warm_start_ ? &warm_start_ : nullptr);
    warm_start_ = result.active;
    has_warm_start_ = true;
    last_.q_dot_kpa_per_s = result.x;
    last_.iterations = result.iterations;
  }
  last_.setpoint_kpa =
      (setpoint_kpa + dt_s * last_.q_dot_kpa_per_s).cwiseMax(0.0).cwiseMin(max_pressure_kpa_);
  return last_;
}

}  // namespace vine::servo
