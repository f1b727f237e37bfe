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
  // Chosen for a stated stability margin on the sampled loop with the delay the
  // multi-process system has (loop_margin.hpp, docs/servo.md "Gains"): halved, K_p = 3/s and
  // K_d = 0.1 keep the loop stable for a true Jacobian up to 7x the calibrated one at 30 Hz
  // (4.4x at 10 Hz frames). The former K_p^* = 8, K_d^* = 2 left 2.6x (1.04x at 10 Hz):
  // with pressures that follow a set-point within tens of ms, the damping term is a rate
  // feedback whose gain alone (K_d g) must stay below about 1.
  double kp_tuned_per_s = 6.0;       // K_p^* [1/s]
  double kd_tuned = 0.2;             // K_d^* (dimensionless, >= 0)
  double conservative_factor = 0.5;  // f (Sec. IV-D: 1/2)
  bool length_aware = true;
  double max_length_scale = 4.0;     // bound on the schedule's factor (and its inverse)
  /// The frame-to-command delay of the real loop the gains are chosen for [s] (measured on
  /// the processes: docs/system.md, Latency). The lockstep system delays every feature to
  /// the servo by this much, so lockstep runs see the loop the processes have.
  double loop_delay_s = 0.005;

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
