#pragma once
// The visual servo of Sec. IV as one class, one code path for live, simulated and replayed
// runs: time comes in (step(now_us, inputs)), nothing reads a clock, a file or a bus.
//
//   Idle --target--> Calibrating (Eqs. 45-47, from straight) --ok--> Servoing <--> Aligned
//                        | refused   ^ grown by calibration.          target |  ^ re-
//                        v           | retry_after_growth_alpha       lost v  | acquired
//                      CalibrationFailed (straight)                  TargetLost (search, hold)
//   Aligned for the dwell: the next waypoint (if enabled). Operator: Hold (Holding keeps the
//   set-point; the operator's pause), Resume, NextWaypoint, Recalibrate (back to
//   Calibrating). With the model Jacobian there are no strokes: Idle goes straight to
//   Servoing.
//
//   Manual (from any state, by a ManualInput with enable): the operator steers the heading.
//   The input's heading rate is the desired feature velocity; the law's bounded solve
//   (Eq. 44) runs with e = that rate on every step, so the same pressure bounds hold:
//       q_dot = argmin_{bounds} |J_s q_dot - heading_rate|^2,  p_k+1 = p_k + dt q_dot
//   with the calibrated J_s turned by beta (Eq. 51), or without a calibration the model's
//   (Eq. 34) at s*. A rate older than manual_timeout_s counts as zero (hold). Leaving
//   manual (enable false): Servoing if a Jacobian and a waypoint exist, else Idle.
//
// Search after a loss (TargetLost, search.enabled): while the target is tracked and steady
// (visible, |s_dot| below search.steady_rate_per_s for search.steady_time_s) the set-point
// is remembered; once lost, the set-point returns toward the last such one at no more than
// search.return_rate_kpa_per_s (|p_k+1 - p_k| <= rate dt), then holds there, so a target that
// the loop itself moved out of view (an oscillation near it, a saturated set-point) comes
// back into view; the status says `searching` and the servo node holds growth meanwhile.
// Without a steady set-point of the current target (a switch forgets it) TargetLost holds.
// A visible frame of the target ends the search (back to Servoing, s_dot restarted).
//
// Every step: spin beta from the newest IMU sample (spin_estimator.hpp), then on a new frame
// of the current target the law (servo_law.hpp) with one Jacobian: the calibrated one turned
// by beta (Eq. 51) or the model's with cV_f(beta) (Eq. 34), never both rotations. With
// online_jacobian.enabled the calibrated J_hat is refined on every frame of the target
// (online_jacobian.hpp) and reset by each (re)calibration; the length-aware gain schedule
// then refers to the alpha of its last update. The step
// always emits a command (holding when there is nothing new) and a status that records its
// inputs (sequence numbers, utimes, now) for replay. Fixed-size state: no allocation.
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "vine/kinematics.hpp"
#include "vine/robot_parameters.hpp"
#include "vine/servo/damped_error.hpp"
#include "vine/kannala_brandt_camera.hpp"
#include "vine/servo/gains.hpp"
#include "vine/servo/image_jacobian.hpp"
#include "vine/servo/jacobian_calibration.hpp"
#include "vine/servo/online_jacobian.hpp"
#include "vine/servo/servo_law.hpp"
#include "vine/servo/spin_estimator.hpp"
#include "vine/servo/waypoints.hpp"

namespace vine::servo {

struct SearchOptions {
  bool enabled = true;
  double return_rate_kpa_per_s = 2.0;  // bound on |dp/dt| while returning [kPa/s]
  double steady_rate_per_s = 0.05;     // "steady": |s_dot| below this (normalised/s, ~3 deg/s) ...
  double steady_time_s = 0.3;          // ... for at least this long

  /// Throws vine::InvalidInput naming the field ("search.return_rate_kpa_per_s").
  void validate() const;
};

struct ServoOptions {
  LawOptions law;
  GainOptions gains;
  FeatureRateOptions rate;
  CalibrationOptions calibration;
  OnlineJacobianOptions online_jacobian;  // refine J_hat while servoing (online_jacobian.hpp)
  SpinOptions spin;
  WaypointOptions waypoints;
  SearchOptions search;
  double target_lost_timeout_s = 0.5;
  double manual_timeout_s = 0.5;  // a manual heading rate older than this counts as zero
  /// On entering TargetLost the servo node also publishes a growth stop (rate 0) on
  /// VINE_GROWTH_CMD; the operator resumes growth (a growth command with rate > 0) once the
  /// target is back. The controller itself never commands growth.
  bool stop_growth_on_loss = false;
  /// s* in fisheye pixels; nullopt: the principal point (the optical axis).
  std::optional<Eigen::Vector2d> desired_feature_px;

  /// Every group's validate(), and the fields here; throws vine::InvalidInput naming it.
  void validate(const RobotParameters& robot) const;
};

// ---- inputs: the newest message of each kind (the servo detects repeats itself) ----

struct FeatureInput {  // VINE_FEATURE
  bool received = false;
  std::int64_t sequence = -1;
  std::int64_t frame_utime_us = 0;
  int target_id = -1;
  bool valid = false;  // false: the tracker lost the target in this frame
  Eigen::Vector2d s = Eigen::Vector2d::Zero();      // undistorted normalised
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // fisheye pixels
};

struct ImuInput {  // VINE_IMU
  bool received = false;
  std::int64_t sequence = -1;
  std::int64_t utime_us = 0;
  Eigen::Vector3d gravity_Cam = Eigen::Vector3d::Zero();  // any length
};

struct PressureStateInput {  // VINE_PRESSURE_STATE
  bool received = false;
  std::int64_t utime_us = 0;
  Pressures measured_kpa = Pressures::Zero();
};

struct GrowthInput {  // VINE_GROWTH_STATE
  bool received = false;
  std::int64_t utime_us = 0;
  double alpha = 1.0;
};

struct ManualInput {  // VINE_MANUAL or the keyboard
  bool received = false;
  std::int64_t sequence = -1;  // a new sequence is a new command
  std::int64_t utime_us = 0;
  bool enable = false;
  Eigen::Vector2d heading_rate_per_s = Eigen::Vector2d::Zero();  // normalised units per second
};

enum class OperatorCommand : std::uint8_t { kNone, kNextWaypoint, kHold, kResume, kRecalibrate };

struct ServoInputs {
  FeatureInput feature;
  ImuInput imu;
  PressureStateInput pressure;
  GrowthInput growth;
  ManualInput manual;
  OperatorCommand command = OperatorCommand::kNone;
};

// ---- outputs ----

/// Numbering as in vine_lcm::servo_status_t.STATE_*.
enum class ServoState : std::uint8_t {
  kIdle = 0,               // no waypoint
  kCalibrating = 1,
  kServoing = 2,
  kAligned = 3,
  kHolding = 4,            // operator hold
  kTargetLost = 5,
  kManual = 6,             // the operator steers (ManualInput)
  kCalibrationFailed = 8,  // refused; straight until Recalibrate
};

const char* servoStateName(ServoState state);

/// What the step saw, so that replay can feed the same and compare.
struct StepInputs {
  std::int64_t now_us = 0;
  std::int64_t feature_sequence = -1;
  std::int64_t feature_frame_utime_us = 0;
  std::int64_t imu_sequence = -1;
  std::int64_t pressure_state_utime_us = 0;
  std::int64_t growth_utime_us = 0;
  OperatorCommand command = OperatorCommand::kNone;
};

struct PressureCommand {  // VINE_PRESSURE_CMD
  std::int64_t utime_us = 0;        // now
  std::int64_t sequence = 0;
  std::int64_t frame_utime_us = 0;  // the frame this answers (0: none yet)
  Pressures setpoint_kpa = Pressures::Zero();
};

/// The law's fields (errors, s_dot, e, J_s, gains, q_dot, iterations) are those of the last
/// update; new_frame says whether this step made one.
struct ServoStatus {
  ServoState state = ServoState::kIdle;
  StepInputs inputs;
  int waypoint_index = 0;
  int target_id = -1;
  bool new_frame = false;       // a new frame of the current target was used
  CalibrationPhase calibration_phase = CalibrationPhase::kIdle;
  CalibrationFailure calibration_failure = CalibrationFailure::kNone;
  int calibration_level = 0;         // levels settled in the current attempt
  int calibration_attempts = 0;      // start-up, retries after growth and recalibrations
  const char* calibration_sentence = "not started";  // "ok", "calibrating" or why it refused
  double angular_error_deg = 0.0;  // between the bearings of s and s*
  double pixel_error_px = 0.0;     // |uv - uv*| in the fisheye image
  Eigen::Vector2d feature_error = Eigen::Vector2d::Zero();  // s* - s
  Eigen::Vector2d s_dot_per_s = Eigen::Vector2d::Zero();
  Eigen::Vector2d error_rate = Eigen::Vector2d::Zero();     // e (Eq. 43)
  ImageJacobian image_jacobian = ImageJacobian::Zero();     // J_s used [1/kPa]
  JacobianSource jacobian_source = JacobianSource::kCalibrated;
  SpinEstimate beta;  // the estimator in use
  std::array<SpinEstimate, SpinEstimators::kCount> beta_by_estimator;  // all, SpinEstimators::kindIndex
  Gains gains;
  Eigen::Vector3d q_dot_kpa_per_s = Eigen::Vector3d::Zero();
  Pressures setpoint_kpa = Pressures::Zero();
  int solver_iterations = 0;
  int online_jacobian_updates = 0;  // since the last calibration (0 when online is off)
  std::int64_t command_sequence = 0;
  bool searching = false;  // TargetLost, returning to (or at) the last steady set-point
  Pressures search_setpoint_kpa = Pressures::Zero();  // that set-point, while searching
};

struct ServoOutput {
  PressureCommand command;
  ServoStatus status;
};

class ServoController {
 public:
  /// Validates everything (vine::InvalidInput names the field).
  ServoController(const ServoOptions& options, const RobotParameters& robot,
                  const KannalaBrandtCamera& camera);

  /// False when the queue is full.
  bool addWaypoint(const Waypoint& waypoint);
  const WaypointQueue& waypoints() const { return waypoints_; }
  /// Refused, and about to calibrate again at once (CalibrationOptions::retries_at_once).
  bool calibrationRetryPending() const {
    return state_ == ServoState::kCalibrationFailed && retries_at_once_left_ > 0;
  }

  /// Reuses a stored calibration (skips the start-up strokes); call before stepping. Its
  /// gravity, if any, is the beta = 0 reference; otherwise the first IMU sample once
  /// servoing is (the robot is assumed to start with the camera as at calibration).
  void useCalibration(const CalibratedJacobian& calibration);
  const std::optional<CalibratedJacobian>& calibration() const { return calibration_; }

  const ServoOutput& step(std::int64_t now_us, const ServoInputs& inputs);
  const ServoOutput& output() const { return output_; }

  ServoState state() const { return state_; }
  const Eigen::Vector2d& desiredFeature() const { return s_desired_; }
  const Eigen::Vector2d& desiredFeaturePx() const { return uv_desired_px_; }
  /// Moves s* (an operator's nudge); vine::InvalidInput if not finite.
  void setDesiredFeaturePx(const Eigen::Vector2d& uv_px);
  const KinematicsModel& model() const { return model_; }

 private:
  struct Joints {
    double alpha = 1.0;                    // measured, else the calibration's, else 1
    std::optional<double> measured_alpha;  // from VINE_GROWTH_STATE
    Pressures pressures_kpa = Pressures::Zero();  // measured if known, else the set-point
  };

  void recordInputs(std::int64_t now_us, const ServoInputs& in);
  Joints currentJoints(const ServoInputs& in) const;
  void applyCommand(std::int64_t now_us, OperatorCommand command, const Joints& joints);
  bool imuFresh(std::int64_t now_us, const ImuInput& imu) const;
  void updateSpin(std::int64_t now_us, const ImuInput& imu, const Joints& joints);
  bool targetVisible(const FeatureInput& feature, bool new_frame);
  void begin(std::int64_t now_us, const Joints& joints, bool target_visible);
  void startCalibration(std::int64_t now_us, const Joints& joints);
  void stepCalibration(std::int64_t now_us, const ServoInputs& in, bool visible);
  void startFreshCalibration(std::int64_t now_us, const Joints& joints);
  void retryCalibration(std::int64_t now_us, const Joints& joints, bool visible);
  void enterServoing(std::int64_t now_us, bool continuous);
  void restartTrack();
  void switchTarget(std::int64_t now_us);
  void stepServo(std::int64_t now_us, const FeatureInput& feature, bool visible,
                 const Joints& joints);
  ImageJacobian currentJacobian(const Eigen::Vector2d& s, const Joints& joints) const;
  const ImageJacobian& calibratedJacobian() const;  // J_hat, fixed or refined online
  double jacobianAlpha() const;                      // the alpha J_hat describes
  void updateOnlineJacobian(const FeatureInput& feature, const Joints& joints);
  ImageJacobian modelJacobianAt(const Eigen::Vector2d& s, const Joints& joints) const;
  double updateLaw(std::int64_t now_us, const FeatureInput& feature, const Joints& joints);
  void updateAlignment(std::int64_t now_us, double error_rad);
  void updateSteady(std::int64_t now_us);
  void stepSearch(std::int64_t now_us);
  void finishOutput(std::int64_t now_us);
  void updateManual(std::int64_t now_us, const ManualInput& manual);
  void stepManual(std::int64_t now_us, const ManualInput& manual, const Joints& joints);

  ServoOptions options_;
  KinematicsModel model_;
  KannalaBrandtCamera camera_;
  Eigen::Vector2d s_desired_;
  Eigen::Vector2d uv_desired_px_;
  ServoLaw law_;
  FeatureRateEstimator rate_;
  JacobianCalibrator calibrator_;
  OnlineJacobian online_jacobian_;
  SpinEstimators spin_;
  WaypointQueue waypoints_;
  AlignmentDetector alignment_;
  std::optional<CalibratedJacobian> calibration_;
  int calibration_attempts_ = 0;
  int retries_at_once_left_ = 0;  // of the current series (CalibrationOptions::retries_at_once)
  double refused_alpha_ = 0.0;  // growth at the last refusal

  ServoState state_ = ServoState::kIdle;
  Pressures setpoint_kpa_ = Pressures::Zero();
  std::int64_t last_feature_sequence_ = -1;
  std::int64_t last_imu_sequence_ = -1;
  std::int64_t last_manual_sequence_ = -1;
  std::int64_t last_frame_utime_us_ = 0;
  std::int64_t last_visible_us_ = 0;
  std::int64_t last_update_us_ = 0;
  bool has_last_update_ = false;
  bool track_interrupted_ = false;
  std::optional<Pressures> steady_setpoint_kpa_;  // the last tracked-and-steady set-point
  std::optional<std::int64_t> steady_since_us_;
  std::int64_t last_step_us_ = 0;
  bool has_last_step_ = false;
  std::int64_t command_sequence_ = 0;
  ServoOutput output_;
};

}  // namespace vine::servo
