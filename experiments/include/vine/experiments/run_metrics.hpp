#pragma once
// Closed-loop measures of one run from its recorded messages (a lockstep run's recording or
// a multi-process run's LCM log), beyond nodes::RunSummary: what `vine evaluate` reports per
// run and `vine demo` adds to summary.json as "loop".
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "vine/nodes/lockstep_system.hpp"
#include "vine/servo/spin_estimator.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::experiments {

inline constexpr double kFalseLockDeg = 10.0;

struct LoopMetrics {
  /// The last VINE_JACOBIAN_CALIBRATION's status: "ok" or the calibrator's refusal sentence
  /// (empty: no calibration result was published).
  std::string calibration_status;
  /// Spin (Eqs. 50-51): the servo's beta against the true spin since the calibration
  /// (beta = 0 there by definition), over the servo steps that had an estimator from the
  /// calibration until the last target was reached (after it the tip passes the target and
  /// bends on; the task is over). NaN without such steps.
  double beta_rms_error_deg = std::numeric_limits<double>::quiet_NaN();
  double beta_max_error_deg = std::numeric_limits<double>::quiet_NaN();
  int beta_samples = 0;
  /// The same, for each estimator on the same steps (VINE_SPIN_ESTIMATES: the one in use
  /// and those run beside it on the same closed loop), index as servo::kSpinEstimatorNames; NaN
  /// without such messages (a log from before them).
  std::array<double, servo::SpinEstimators::kCount> beta_rms_error_deg_by_estimator{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN()};
  /// Per scenario target: the tracked feature's overshoot past s* = 0 along the direction it
  /// started from when the target was engaged, until the tip passed it (as StepMetrics, on
  /// the tracker's features), in percent of that start; NaN if never tracked.
  std::vector<double> overshoot_percent;
  /// Per scenario target: frames with a valid feature of it, and those of them whose angle
  /// off the optical axis (atan |s|, undistorted) is more than kFalseLockDeg from the truth's
  /// (VINE_SIM_TRUTH while it is the designated target): the tracker followed something else.
  std::vector<int> tracked_frames;
  std::vector<int> false_lock_frames;
  std::string final_servo_state;  // the last VINE_SERVO_STATUS state ("servoing", "target lost", ...)
  double target_lost_s = 0.0;     // time the servo spent in "target lost" after the calibration
};

/// `scenario` gives the targets' positions (Base frame) and count.
LoopMetrics loopMetrics(const std::vector<nodes::RecordedMessage>& messages, const sim::Scenario& scenario);

}  // namespace vine::experiments
