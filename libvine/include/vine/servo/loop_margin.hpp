#pragma once
// Stability margins of the sampled servo loop (Eq. 43 into Eq. 44, one image direction), for
// choosing the gains against the delay the real system has (docs/servo.md, "Gains").
//
// The loop, per image direction once J_s is inverted (the bounds inactive):
//   frames at t_k = k T (exposure); the servo answers frame k at t_k + D (frame to command);
//   y_k   = g x(t_k)                     feature (s - s*), g = true J_s / calibrated J_hat
//   r_k   = r_{k-1} + a ((y_k - y_{k-1}) / T - r_{k-1}),  a = 1 - exp(-T / T_f)   (s_dot)
//   c_k   = c_{k-1} + T (-Kp y_k - Kd r_k)                (Eqs. 43, 44: p_k+1 = p_k + dt q_dot)
//   tau x' = c(t) - x                    pressure (in believed feature units) follows the
//                                        set-point, c(t) = c_j from t_j + D on
// The state (x_k, y_{k-1}, r_{k-1}, c_{k-1}, ..., c_{k-m-1}) with m = floor(D / T) maps
// linearly to the next frame's; the loop is stable when every eigenvalue of that map is inside
// the unit circle. The gain margin is the largest g that keeps it so (the factor by which the
// true Jacobian may exceed the calibrated one: hysteresis under-reads it, a near target's
// parallax and growth beyond the schedule raise it); the delay margin the largest D at g = 1.
// Exact for this linear model (exact discretisation of the first-order lag, no
// approximation of the delay); it ignores the valves' slew limit, the sPAMs' play and the
// coupling between directions.
#include "vine/servo/damped_error.hpp"

namespace vine::servo {

struct SampledLoop {
  double frame_period_s = 1.0 / 30.0;  // T
  double delay_s = 0.0;                // D, frame exposure to the command's effect
  double pressure_time_constant_s = 0.01;  // tau of the pressures' response to a set-point
  double rate_filter_time_constant_s = 0.05;  // T_f (rate.filter_time_constant_s); 0 = raw
};

/// Spectral radius of the loop's one-frame map with Jacobian ratio g (< 1: stable).
double loopSpectralRadius(const Gains& gains, const SampledLoop& loop, double jacobian_ratio);

/// The largest Jacobian ratio g in (0, max_ratio] for which the loop is stable (the loop is
/// stable for every smaller g down to 0); 0 when it is unstable even at small g.
double gainMargin(const Gains& gains, const SampledLoop& loop, double max_ratio = 100.0);

/// The largest delay D in [0, max_delay_s] for which the loop is stable at g = 1.
double delayMarginS(const Gains& gains, const SampledLoop& loop, double max_delay_s = 1.0);

}  // namespace vine::servo
