#pragma once
// Gains of the damped error (Eq. 43), Sec. IV-D.1:
//
//  - Conservative halving: with K_p^*, K_d^* the gains tuned right after calibration, the
//    servo runs K_p = f K_p^*, K_d = f K_d^* with f = 1/2 (the paper's choice), which leaves
//    margin for the Jacobian's change across the workspace (Eqs. 48, 49: up to a factor 0.7
//    in size and 40 degrees in direction) and with length.
//  - Length-aware schedule: for a far target J_s scales about linearly with alpha (Sec.
//    IV-B, Eqs. 40, 41), so a Jacobian calibrated at alpha_ref under-states the plant by
//    alpha / alpha_ref. When the growth state is known, the gains are scaled by
//    alpha_ref / alpha (clamped to [1/max_length_scale, max_length_scale]), which keeps the
//    loop gain K J_s / J_hat constant. Only for the calibrated Jacobian: the model's J_s
//    already contains alpha.
#include <optional>

#include "vine/servo/damped_error.hpp"

namespace vine::servo {

struct GainOptions {
  double kp_tuned_per_s = 8.0;       // K_p^* [1/s]
  double kd_tuned = 2.0;             // K_d^* (dimensionless, >= 0)
  double conservative_factor = 0.5;  // f (Sec. IV-D: 1/2)
  bool length_aware = true;
  double max_length_scale = 4.0;     // bound on the schedule's factor (and its inverse)

  /// Throws vine::InvalidInput naming the field ("gains.kp_tuned_per_s").
  void validate() const;
};

/// f K_p^*, f K_d^*.
Gains conservativeGains(const GainOptions& options);

/// alpha_ref / alpha clamped as above; 1 when the schedule is off or alpha is unknown.
double lengthGainScale(const GainOptions& options, double alpha_ref,
                       std::optional<double> alpha);

/// The conservative gains times the length schedule.
Gains scheduledGains(const GainOptions& options, double alpha_ref, std::optional<double> alpha);

}  // namespace vine::servo
