#include "vine/servo/servo_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/config_error.hpp"

namespace vine::servo {
namespace {

constexpr double kRadToDeg = 57.29577951308232;
constexpr double kMinStepInterval_s = 1e-4;

double secondsBetween(std::int64_t from_us, std::int64_t to_us) {
  return 1e-6 * static_cast<double>(to_us - from_us);
}

bool isServoState(ServoState state) {
  return state == ServoState::kServoing || state == ServoState::kAligned ||
         state == ServoState::kTargetLost;
}

const ServoOptions& validated(const ServoOptions& options, const RobotParameters& robot) {
  robot.validate();
  options.validate(robot);
  return options;
}

const KannalaBrandtCamera& validated(const KannalaBrandtCamera& camera) {
  try {
    camera.validate();
  } catch (const ConfigError& e) {
    throw e.within("camera");  // "camera.px: must be ..."
  }
  return camera;
}

}  // namespace

void SearchOptions::validate() const {
  if (!std::isfinite(return_rate_kpa_per_s) || return_rate_kpa_per_s <= 0.0) {
    throw ConfigError("search.return_rate_kpa_per_s", "must be finite and > 0");
  }
  if (!std::isfinite(steady_rate_per_s) || steady_rate_per_s <= 0.0) {
    throw ConfigError("search.steady_rate_per_s", "must be finite and > 0");
  }
  if (!std::isfinite(steady_time_s) || steady_time_s < 0.0) {
    throw ConfigError("search.steady_time_s", "must be finite and >= 0");
  }
}

void ServoOptions::validate(const RobotParameters& robot) const {
  law.validate();
  gains.validate();
  rate.validate();
  calibration.validate(robot.limits.max_pressure_kpa);
  online_jacobian.validate();
  spin.validate();
  waypoints.validate();
  search.validate();
  if (!std::isfinite(target_lost_timeout_s) || target_lost_timeout_s <= 0.0) {
    throw ConfigError("target_lost_timeout_s", "must be finite and > 0");
  }
  if (!std::isfinite(manual_timeout_s) || manual_timeout_s <= 0.0) {
    throw ConfigError("manual_timeout_s", "must be finite and > 0");
  }
  if (desired_feature_px && !desired_feature_px->allFinite()) {
    throw ConfigError("desired_feature_px", "must be finite");
  }
}

const char* servoStateName(ServoState state) {
  switch (state) {
    case ServoState::kIdle: return "idle";
    case ServoState::kCalibrating: return "calibrating";
    case ServoState::kServoing: return "servoing";
    case ServoState::kAligned: return "aligned";
    case ServoState::kHolding: return "holding";
    case ServoState::kTargetLost: return "target lost";
    case ServoState::kManual: return "manual";
    case ServoState::kCalibrationFailed: return "calibration failed";
  }
  return "unknown";
}

ServoController::ServoController(const ServoOptions& options, const RobotParameters& robot,
                                 const KannalaBrandtCamera& camera)
    : options_(validated(options, robot)),
      model_(robot),
      camera_(validated(camera)),
      s_desired_(Eigen::Vector2d::Zero()),
      uv_desired_px_(options_.desired_feature_px.value_or(Eigen::Vector2d(camera_.u0, camera_.v0))),
      law_(options_.law, robot.limits.max_pressure_kpa),
      rate_(options_.rate),
      calibrator_(options_.calibration, robot.limits.max_pressure_kpa),
      online_jacobian_(options_.online_jacobian),
      spin_(options_.spin),
      alignment_(options_.waypoints) {
  s_desired_ = normalisedFromPixel(camera_, uv_desired_px_);
}

bool ServoController::addWaypoint(const Waypoint& waypoint) { return waypoints_.push(waypoint); }

void ServoController::setDesiredFeaturePx(const Eigen::Vector2d& uv_px) {
  if (!uv_px.allFinite()) throw ConfigError("desired_feature_px", "must be finite");
  uv_desired_px_ = uv_px;
  s_desired_ = normalisedFromPixel(camera_, uv_desired_px_);
  alignment_.reset();
}

void ServoController::useCalibration(const CalibratedJacobian& calibration) {
  calibration_ = calibration;
  online_jacobian_.reset(calibration.D_p_s, calibration.alpha);
  spin_ = SpinEstimators(options_.spin);
  if (calibration.gravity_Cam) {
    const TipPose pose = model_.tipPose(calibration.alpha, calibration.pressures_kpa);
    spin_.setReference(gravityReferenceAt(pose.R_BaseTip, *calibration.gravity_Cam));
  }
}

const ServoOutput& ServoController::step(std::int64_t now_us, const ServoInputs& in) {
  recordInputs(now_us, in);
  const Joints joints = currentJoints(in);
  applyCommand(now_us, in.command, joints);
  updateManual(now_us, in.manual);
  updateSpin(now_us, in.imu, joints);
  const bool new_frame = in.feature.received && in.feature.sequence != last_feature_sequence_;
  if (new_frame) last_feature_sequence_ = in.feature.sequence;
  const bool visible = targetVisible(in.feature, new_frame);
  if (state_ == ServoState::kIdle && waypoints_.current()) begin(now_us, joints, visible);
  switch (state_) {
    case ServoState::kCalibrating: stepCalibration(now_us, in, visible); break;
    case ServoState::kServoing:
    case ServoState::kAligned:
    case ServoState::kTargetLost: stepServo(now_us, in.feature, visible, joints); break;
    case ServoState::kManual: stepManual(now_us, in.manual, joints); break;
    case ServoState::kCalibrationFailed: retryCalibration(now_us, joints, visible); break;
    case ServoState::kIdle:
    case ServoState::kHolding: break;  // hold the set-point
  }
  finishOutput(now_us);
  last_step_us_ = now_us;
  has_last_step_ = true;
  return output_;
}

void ServoController::recordInputs(std::int64_t now_us, const ServoInputs& in) {
  ServoStatus& status = output_.status;
  status.inputs.now_us = now_us;
  status.inputs.feature_sequence = in.feature.received ? in.feature.sequence : -1;
  status.inputs.feature_frame_utime_us = in.feature.received ? in.feature.frame_utime_us : 0;
  status.inputs.imu_sequence = in.imu.received ? in.imu.sequence : -1;
  status.inputs.pressure_state_utime_us = in.pressure.received ? in.pressure.utime_us : 0;
  status.inputs.growth_utime_us = in.growth.received ? in.growth.utime_us : 0;
  status.inputs.command = in.command;
  status.new_frame = false;
}

ServoController::Joints ServoController::currentJoints(const ServoInputs& in) const {
  Joints joints;
  const bool alpha_known = in.growth.received && std::isfinite(in.growth.alpha) &&
                           in.growth.alpha > 0.0;
  if (alpha_known) joints.measured_alpha = in.growth.alpha;
  joints.alpha = joints.measured_alpha.value_or(calibration_ ? calibration_->alpha : 1.0);
  const bool pressures_known = in.pressure.received && in.pressure.measured_kpa.allFinite();
  joints.pressures_kpa =
      pressures_known ? in.pressure.measured_kpa.cwiseMax(0.0).eval() : setpoint_kpa_;
  return joints;
}

void ServoController::applyCommand(std::int64_t now_us, OperatorCommand command,
                                   const Joints& joints) {
  switch (command) {
    case OperatorCommand::kNone: break;
    case OperatorCommand::kNextWaypoint:
      if (waypoints_.advance() && isServoState(state_)) switchTarget(now_us);
      break;
    case OperatorCommand::kHold:
      if (isServoState(state_)) state_ = ServoState::kHolding;
      break;
    case OperatorCommand::kResume:
      if (state_ == ServoState::kHolding) enterServoing(now_us, /*continuous=*/false);
      break;
    case OperatorCommand::kRecalibrate:
      if (waypoints_.current()) startFreshCalibration(now_us, joints);
      break;
  }
}

bool ServoController::imuFresh(std::int64_t now_us, const ImuInput& imu) const {
  return imu.received && imu.gravity_Cam.allFinite() && imu.gravity_Cam.norm() > 0.0 &&
         secondsBetween(imu.utime_us, now_us) <= options_.spin.imu_timeout_s;
}

// beta from the newest IMU sample (also while holding). The reference (beta = 0) is set at
// the end of calibration or, without one, by the first sample once servoing (the robot
// then starts as it is).
void ServoController::updateSpin(std::int64_t now_us, const ImuInput& imu, const Joints& joints) {
  const bool new_sample = imu.received && imu.sequence != last_imu_sequence_;
  if (new_sample) last_imu_sequence_ = imu.sequence;
  if (!imuFresh(now_us, imu)) {
    spin_.hold();
    return;
  }
  const bool has_context = state_ != ServoState::kIdle && state_ != ServoState::kCalibrating &&
                           state_ != ServoState::kCalibrationFailed;
  if (!new_sample || !has_context) return;
  const Eigen::Matrix3d R_BaseTip = model_.tipPose(joints.alpha, joints.pressures_kpa).R_BaseTip;
  if (!spin_.hasReference()) spin_.setReference(gravityReferenceAt(R_BaseTip, imu.gravity_Cam));
  spin_.update(imu.gravity_Cam, R_BaseTip, joints.alpha);
}

// A new, valid frame of the current waypoint's target. Any other new frame interrupts the
// track, so that the next visible one restarts s_dot (re-acquisition).
bool ServoController::targetVisible(const FeatureInput& feature, bool new_frame) {
  if (!new_frame) return false;
  const Waypoint* waypoint = waypoints_.current();
  const bool visible = waypoint && feature.valid && feature.target_id == waypoint->target_id &&
                       feature.s.allFinite() && feature.uv_px.allFinite();
  if (!visible) track_interrupted_ = true;
  return visible;
}

// Leaves Idle: servo at once if a Jacobian is available, else calibrate from the first frame
// of the target (so that a tracker still starting up is not a lost target).
void ServoController::begin(std::int64_t now_us, const Joints& joints, bool target_visible) {
  if (calibration_ || options_.law.jacobian == JacobianSource::kModel) {
    enterServoing(now_us, /*continuous=*/false);
  } else if (target_visible) {
    startFreshCalibration(now_us, joints);
  }
}

// Strokes sized from the model at this length (bend and pressure limits, expected response).
void ServoController::startCalibration(std::int64_t now_us, const Joints& joints) {
  calibration_.reset();
  spin_ = SpinEstimators(options_.spin);
  ++calibration_attempts_;
  calibrator_.start(now_us, joints.alpha,
                    planStrokes(model_, joints.alpha, options_.calibration, model_.robot().limits.max_pressure_kpa));
  setpoint_kpa_ = calibrator_.setpoint();
  state_ = ServoState::kCalibrating;
}

// A new series of attempts (start-up, the operator's recalibrate, after growth), each with
// its retries_at_once.
void ServoController::startFreshCalibration(std::int64_t now_us, const Joints& joints) {
  retries_at_once_left_ = options_.calibration.retries_at_once;
  startCalibration(now_us, joints);
}

// After a refusal, from the next frame of the target (the refusal is published first): again
// at once, retries_at_once times (an attempt disturbed by the robot, the camera or the target
// moving, or by a loaded machine, passes the next time); then once the robot has grown by
// retry_after_growth_alpha (a longer robot answers a stroke more, Sec. IV-B).
void ServoController::retryCalibration(std::int64_t now_us, const Joints& joints, bool visible) {
  if (!visible) return;
  if (retries_at_once_left_ > 0) {
    --retries_at_once_left_;
    startCalibration(now_us, joints);
    return;
  }
  const double growth = options_.calibration.retry_after_growth_alpha;
  if (growth <= 0.0 || !joints.measured_alpha) return;
  if (*joints.measured_alpha >= refused_alpha_ + growth) startFreshCalibration(now_us, joints);
}

void ServoController::stepCalibration(std::int64_t now_us, const ServoInputs& in, bool visible) {
  const TimedFeature frame{in.feature.frame_utime_us, in.feature.s};
  if (visible) last_frame_utime_us_ = in.feature.frame_utime_us;
  setpoint_kpa_ = calibrator_.step(now_us, visible ? &frame : nullptr);
  if (calibrator_.phase() == CalibrationPhase::kFailed) {
    state_ = ServoState::kCalibrationFailed;
    refused_alpha_ = currentJoints(in).alpha;
  }
  if (calibrator_.phase() != CalibrationPhase::kDone) return;
  CalibratedJacobian calibration = calibrator_.result();
  if (imuFresh(now_us, in.imu)) calibration.gravity_Cam = in.imu.gravity_Cam.normalized();
  useCalibration(calibration);
  enterServoing(now_us, /*continuous=*/false);
}

void ServoController::enterServoing(std::int64_t now_us, bool continuous) {
  state_ = ServoState::kServoing;
  steady_setpoint_kpa_.reset();  // a new target (or a new start): nothing steady on it yet
  steady_since_us_.reset();
  restartTrack();
  alignment_.reset();
  last_visible_us_ = now_us;
  if (!continuous) {
    has_last_update_ = false;
    law_.reset();
  }
}

void ServoController::restartTrack() {
  rate_.reset();
  online_jacobian_.restartAnchor();
  track_interrupted_ = false;
}

void ServoController::switchTarget(std::int64_t now_us) {
  enterServoing(now_us, /*continuous=*/true);
}

void ServoController::stepServo(std::int64_t now_us, const FeatureInput& feature, bool visible,
                                const Joints& joints) {
  if (!visible) {
    if (state_ != ServoState::kTargetLost &&
        secondsBetween(last_visible_us_, now_us) > options_.target_lost_timeout_s) {
      state_ = ServoState::kTargetLost;  // search (or hold) until re-acquired
      restartTrack();
      alignment_.reset();
      steady_since_us_.reset();
    }
    if (state_ == ServoState::kTargetLost) stepSearch(now_us);
    return;
  }
  if (track_interrupted_ || state_ == ServoState::kTargetLost) restartTrack();
  if (state_ == ServoState::kTargetLost) {  // re-acquired: s_dot restarts (above), and the
    state_ = ServoState::kServoing;         // first step integrates over one control period,
    has_last_update_ = false;               // not over the whole loss
  }
  last_visible_us_ = now_us;
  if (!rate_.update(feature.frame_utime_us, feature.s)) return;  // not newer: ignore
  last_frame_utime_us_ = feature.frame_utime_us;
  updateOnlineJacobian(feature, joints);
  const double error_rad = updateLaw(now_us, feature, joints);
  updateSteady(now_us);
  updateAlignment(now_us, error_rad);
}

// Remembers the set-point while the target is tracked and steady (see the header).
void ServoController::updateSteady(std::int64_t now_us) {
  if (!rate_.hasRate() || rate_.rate().norm() >= options_.search.steady_rate_per_s) {
    steady_since_us_.reset();
    return;
  }
  if (!steady_since_us_) steady_since_us_ = now_us;
  if (secondsBetween(*steady_since_us_, now_us) >= options_.search.steady_time_s) {
    steady_setpoint_kpa_ = setpoint_kpa_;
  }
}

// TargetLost: the set-point toward the last steady one, |step| <= rate x (time since the
// last step), then held there.
void ServoController::stepSearch(std::int64_t now_us) {
  if (!options_.search.enabled || !steady_setpoint_kpa_ || !has_last_step_) return;
  const Pressures to_go = *steady_setpoint_kpa_ - setpoint_kpa_;
  const double max_step_kpa = options_.search.return_rate_kpa_per_s *
                              std::clamp(secondsBetween(last_step_us_, now_us), 0.0,
                                         options_.law.max_step_interval_s);
  const double distance_kpa = to_go.norm();
  setpoint_kpa_ += distance_kpa <= max_step_kpa ? to_go : (max_step_kpa / distance_kpa * to_go).eval();
}

ImageJacobian ServoController::currentJacobian(const Eigen::Vector2d& s,
                                               const Joints& joints) const {
  const double beta_rad = spin_.inUse().beta_rad;
  if (options_.law.jacobian == JacobianSource::kModel) return modelJacobianAt(s, joints);
  return compensateSpin(calibratedJacobian(), beta_rad);  // Eq. 51
}

const ImageJacobian& ServoController::calibratedJacobian() const {
  VINE_DEMAND(calibration_.has_value());
  return options_.online_jacobian.enabled ? online_jacobian_.jacobian() : calibration_->D_p_s;
}

double ServoController::jacobianAlpha() const {
  VINE_DEMAND(calibration_.has_value());
  return options_.online_jacobian.enabled ? online_jacobian_.alphaRef() : calibration_->alpha;
}

// The online refinement sees the frame, the spin and the measured joints (alpha as the
// controller knows it: measured, else the calibration's).
void ServoController::updateOnlineJacobian(const FeatureInput& feature, const Joints& joints) {
  if (!options_.online_jacobian.enabled || !calibration_ ||
      options_.law.jacobian != JacobianSource::kCalibrated) {
    return;
  }
  OnlineJacobianSample sample;
  sample.utime_us = feature.frame_utime_us;
  sample.s = feature.s;
  sample.beta_rad = spin_.inUse().beta_rad;
  sample.pressures_kpa = joints.pressures_kpa;
  sample.alpha = joints.alpha;
  online_jacobian_.update(sample);
}

ImageJacobian ServoController::modelJacobianAt(const Eigen::Vector2d& s, const Joints& joints) const {
  ImageJacobianPoint at;
  at.alpha = joints.alpha;
  at.pressures_kpa = joints.pressures_kpa;
  at.s = s;
  at.inverse_depth_per_m = options_.law.target_inverse_depth_per_m;
  at.beta_rad = spin_.inUse().beta_rad;
  return modelImageJacobian(model_, at);  // Eq. 34 with cV_f(beta)
}

// The law on one new frame; returns the angular error [rad].
double ServoController::updateLaw(std::int64_t now_us, const FeatureInput& feature,
                                  const Joints& joints) {
  const LawOptions& law = options_.law;
  const double dt_s = has_last_update_ ? std::clamp(secondsBetween(last_update_us_, now_us),
                                                    kMinStepInterval_s, law.max_step_interval_s)
                                       : law.control_period_s;
  const Gains gains = law.jacobian == JacobianSource::kCalibrated
                          ? scheduledGains(options_.gains, jacobianAlpha(), joints.measured_alpha)
                          : conservativeGains(options_.gains);
  const ImageJacobian J = currentJacobian(feature.s, joints);
  const LawStep& result =
      law_.step(J, s_desired_, feature.s, rate_.rate(), gains, setpoint_kpa_, dt_s);
  setpoint_kpa_ = result.setpoint_kpa;
  has_last_update_ = true;
  last_update_us_ = now_us;

  ServoStatus& status = output_.status;
  const double error_rad = bearingAngleRad(feature.s, s_desired_);
  status.new_frame = true;
  status.angular_error_deg = kRadToDeg * error_rad;
  status.pixel_error_px = (feature.uv_px - uv_desired_px_).norm();
  status.feature_error = s_desired_ - feature.s;
  status.s_dot_per_s = rate_.rate();
  status.error_rate = result.error_rate;
  status.image_jacobian = J;
  status.gains = gains;
  status.q_dot_kpa_per_s = result.q_dot_kpa_per_s;
  status.solver_iterations = result.iterations;
  return error_rad;
}

void ServoController::updateAlignment(std::int64_t now_us, double error_rad) {
  if (!alignment_.update(now_us, error_rad)) {
    if (state_ == ServoState::kAligned) state_ = ServoState::kServoing;
    return;
  }
  if (options_.waypoints.advance_when_aligned && waypoints_.advance()) {
    switchTarget(now_us);
    return;
  }
  state_ = ServoState::kAligned;
}

// A new manual command switches into or out of Manual (see the state diagram above).
void ServoController::updateManual(std::int64_t now_us, const ManualInput& manual) {
  if (!manual.received || manual.sequence == last_manual_sequence_) return;
  last_manual_sequence_ = manual.sequence;
  if (manual.enable && state_ != ServoState::kManual) {
    state_ = ServoState::kManual;
    has_last_update_ = false;
    law_.reset();
  } else if (!manual.enable && state_ == ServoState::kManual) {
    const bool has_jacobian = calibration_ || options_.law.jacobian == JacobianSource::kModel;
    if (has_jacobian && waypoints_.current()) {
      enterServoing(now_us, /*continuous=*/false);
    } else {
      state_ = ServoState::kIdle;
    }
  }
}

// Manual steering: the bounded solve of Eq. 44 with e = the operator's heading rate.
void ServoController::stepManual(std::int64_t now_us, const ManualInput& manual, const Joints& joints) {
  const LawOptions& law = options_.law;
  const double dt_s = has_last_update_ ? std::clamp(secondsBetween(last_update_us_, now_us),
                                                    kMinStepInterval_s, law.max_step_interval_s)
                                       : law.control_period_s;
  const bool fresh = manual.heading_rate_per_s.allFinite() &&
                     secondsBetween(manual.utime_us, now_us) <= options_.manual_timeout_s;
  const Eigen::Vector2d rate = fresh ? manual.heading_rate_per_s : Eigen::Vector2d::Zero();
  const ImageJacobian J = calibration_ ? compensateSpin(calibratedJacobian(), spin_.inUse().beta_rad)
                                       : modelJacobianAt(s_desired_, joints);
  const LawStep& result = law_.stepRate(J, rate, setpoint_kpa_, dt_s);
  setpoint_kpa_ = result.setpoint_kpa;
  has_last_update_ = true;
  last_update_us_ = now_us;
  ServoStatus& status = output_.status;
  status.error_rate = result.error_rate;
  status.image_jacobian = J;
  status.q_dot_kpa_per_s = result.q_dot_kpa_per_s;
  status.solver_iterations = result.iterations;
}

void ServoController::finishOutput(std::int64_t now_us) {
  ServoStatus& status = output_.status;
  status.state = state_;
  status.waypoint_index = waypoints_.index();
  status.target_id = waypoints_.current() ? waypoints_.current()->target_id : -1;
  status.calibration_phase = calibrator_.phase();
  status.calibration_failure = calibrator_.failure();
  status.calibration_level = calibrator_.levelIndex();
  status.calibration_attempts = calibration_attempts_;
  status.calibration_sentence = calibrator_.failureSentence();
  status.online_jacobian_updates = options_.online_jacobian.enabled ? online_jacobian_.updates() : 0;
  status.jacobian_source = options_.law.jacobian;
  status.beta = spin_.inUse();
  status.beta_by_estimator = spin_.all();
  status.setpoint_kpa = setpoint_kpa_;
  status.searching = state_ == ServoState::kTargetLost && options_.search.enabled &&
                     steady_setpoint_kpa_.has_value();
  status.search_setpoint_kpa = status.searching ? *steady_setpoint_kpa_ : Pressures::Zero();
  status.command_sequence = ++command_sequence_;
  output_.command.utime_us = now_us;
  output_.command.sequence = command_sequence_;
  output_.command.frame_utime_us = last_frame_utime_us_;
  output_.command.setpoint_kpa = setpoint_kpa_;
}

}  // namespace vine::servo
