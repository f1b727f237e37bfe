#pragma once
// Camera spin estimation on a bending, spinning run (Sec. IV-D.2, Eq. 50): the true robot
// (horizontal base, gravity, tip mass) bends in a circle of directions while the camera
// spins by a script; at every IMU sample Eq. 50 and the model-aided estimate (the controller's
// model at the measured pressures, DESIGN.md sec. 3) are compared with the true beta.
#include <cstdint>
#include <vector>

#include "vine/nodes/lockstep_system.hpp"
#include "vine/servo/spin_estimator.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::experiments {

struct SpinRunOptions {
  double duration_s = 30.0;
  double bend_period_s = 10.0;        // one turn of the bending direction
  double bend_pressure_kpa = 8.0;     // peak sPAM pressure of the bend
  double spin_amplitude_deg = 60.0;   // the camera's spin: a slow triangle wave +- this
  double spin_period_s = 16.0;
  double reference_s = 0.5;           // straight, beta = 0: the calibration's gravity
};

struct SpinRunTrace {
  std::vector<double> t_s, true_beta_deg, eq50_deg, model_aided_deg, bend_deg;
  std::vector<bool> observable;  // gravity outside the unobservable cone (both estimators)
};

struct SpinErrorStats {
  double rms_deg = 0.0, max_deg = 0.0;
};

struct SpinRun {
  SpinRunTrace trace;
  SpinErrorStats eq50, model_aided;  // over the observable samples after the reference
  double max_bend_deg = 0.0;
  int samples = 0;
};

/// Runs `scenario`'s true robot (targets, open loop and growth removed) through the bend and
/// spin of `options`.
SpinRun runSpinExperiment(const sim::Scenario& scenario, const SpinRunOptions& options);

/// Closed loop: the whole system in lockstep on a scenario with growth, the servo
/// using `estimator`'s beta; every frame (33 ms) of the scenario phase (after the start-up
/// calibration) the servo's beta (its status) against the simulator's true beta.
struct ClosedLoopSpinRun {
  SpinErrorStats beta;         // over the frames of the scenario phase
  int samples = 0;
  nodes::RunSummary summary;
  std::vector<double> t_s, true_beta_deg, estimate_deg;  // the trace, per frame
};

/// `options.servo.spin.estimator` is replaced by `estimator`.
ClosedLoopSpinRun runClosedLoopSpin(const sim::Scenario& scenario, nodes::LockstepOptions options,
                                    servo::SpinEstimatorKind estimator);

}  // namespace vine::experiments
