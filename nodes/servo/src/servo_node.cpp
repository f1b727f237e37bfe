#include "vine/nodes/servo_node.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>

#include "vine/bus/growth_words.hpp"
#include "vine/bus/servo_states.hpp"
#include "vine/demand.hpp"
#include "vine/io/jacobian_calibration_file.hpp"
#include "vine/io/numbers.hpp"

namespace vine::nodes {
namespace {

template <typename Matrix>
void copyJacobian(const Matrix& J, double (&out)[2][3]) {
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = J(r, c);
  }
}

// operator_command_t::COMMAND_* (checked on receipt) to the controller's command.
servo::OperatorCommand operatorCommandOf(std::int8_t command) {
  switch (command) {
    case vine_lcm::operator_command_t::COMMAND_HOLD: return servo::OperatorCommand::kHold;
    case vine_lcm::operator_command_t::COMMAND_RESUME: return servo::OperatorCommand::kResume;
    case vine_lcm::operator_command_t::COMMAND_NEXT_WAYPOINT: return servo::OperatorCommand::kNextWaypoint;
    case vine_lcm::operator_command_t::COMMAND_RECALIBRATE: return servo::OperatorCommand::kRecalibrate;
    default: return servo::OperatorCommand::kNone;
  }
}

}  // namespace

void ServoNodeOptions::validate(const RobotParameters& robot) const {
  servo.validate(robot);
  if (!std::isfinite(main_tube_kpa) || main_tube_kpa < 0.0 || main_tube_kpa > robot.limits.main_tube_max_kpa) {
    throw InvalidInput("main_tube_kpa: must be in [0, limits.main_tube_max_kpa]");
  }
}

ServoNode::ServoNode(const ServoNodeOptions& options, const RobotParameters& robot,
                     const KannalaBrandtCamera& camera, bus::MessageBus& bus)
    : options_(options),
      controller_(options.servo, robot, camera),
      bus_(bus),
      imu_(bus, bus::channels::kImu,
           [this](const vine_lcm::imu_t& m) {
             inputs_.imu.received = true;
             inputs_.imu.sequence = m.sequence;
             inputs_.imu.utime_us = m.utime;
             inputs_.imu.gravity_Cam = Eigen::Vector3d(m.gravity_camera_mps2[0], m.gravity_camera_mps2[1],
                                                       m.gravity_camera_mps2[2]);
           }),
      pressure_(bus, bus::channels::kPressureState,
                [this](const vine_lcm::pressure_state_t& m) {
                  inputs_.pressure.received = true;
                  inputs_.pressure.utime_us = m.utime;
                  inputs_.pressure.measured_kpa = Pressures(m.measured_spam_pressure_kpa[0],
                                                            m.measured_spam_pressure_kpa[1],
                                                            m.measured_spam_pressure_kpa[2]);
                }),
      growth_(bus, bus::channels::kGrowthState,
              [this](const vine_lcm::growth_state_t& m) {
                inputs_.growth.received = true;
                inputs_.growth.utime_us = m.utime;
                inputs_.growth.alpha = m.alpha;
              }),
      waypoints_(bus, bus::channels::kWaypoints,
                 [this](const vine_lcm::waypoint_list_t& list) {
                   ++waypoint_lists_received_;
                   for (const vine_lcm::designation_t& d : list.waypoints) addWaypoint(d);
                 }),
      designation_(bus, bus::channels::kDesignation,
                   [this](const vine_lcm::designation_t& d) {
                     ++designations_received_;  // every one, repeats too (replay feeds as many)
                     if (d.sequence == last_designation_sequence_) return;  // a latched repeat
                     last_designation_sequence_ = d.sequence;
                     // The operator designates where to go now (Figs. 1, 17, 18, 20): queued
                     // after the current target, and switched to at once (as the tracker does).
                     // The current target clicked again (a new sequence, the same id): the
                     // tracker looks for it there; the waypoints stay as they are.
                     const servo::Waypoint* current = controller_.waypoints().current();
                     if (current && current->target_id == d.target_id) return;
                     const bool switch_now = current != nullptr;
                     addWaypoint(d);
                     if (switch_now) pending_command_ = servo::OperatorCommand::kNextWaypoint;
                   }),
      manual_(bus, bus::channels::kManual, [this](const vine_lcm::manual_command_t& m) {
        manual(m.enable, Eigen::Vector2d(m.heading_rate_xy[0], m.heading_rate_xy[1]), m.utime);
      }),
      operator_(bus, bus::channels::kOperator,
                [this](const vine_lcm::operator_command_t& m) { command(operatorCommandOf(m.command)); }) {
  options_.validate(robot);
  if (options_.subscribe_features) {
    features_.emplace(bus, bus::channels::kFeature, [this](const vine_lcm::image_feature_t& f) { feedFeature(f); });
  }
  loadPersistedCalibration();
}

void ServoNode::loadPersistedCalibration() {
  if (options_.calibration_path.empty() || options_.recalibrate) return;
  if (!std::filesystem::exists(options_.calibration_path)) return;  // the first start: calibrate
  const servo::CalibratedJacobian calibration = io::loadCalibratedJacobian(options_.calibration_path);
  controller_.useCalibration(calibration);
  persisted_utime_ = calibration.utime_us;
  resumed_calibration_ = true;
}

void ServoNode::persistCalibration() {
  const std::optional<servo::CalibratedJacobian>& calibration = controller_.calibration();
  if (options_.calibration_path.empty() || !calibration || persisted_utime_ == calibration->utime_us) return;
  persisted_utime_ = calibration->utime_us;
  try {
    io::writeJacobianCalibration(servo::toRecord(*calibration), options_.calibration_path);
  } catch (const std::exception& e) {  // the run goes on; a restart would recalibrate
    std::cerr << "vine-servo: warning: calibration not persisted: " << e.what() << std::endl;
  }
}

void ServoNode::feedFeature(const vine_lcm::image_feature_t& f) {
  servo::FeatureInput& in = inputs_.feature;
  feature_pending_ = true;
  in.received = true;
  in.sequence = f.sequence;
  in.frame_utime_us = f.frame_utime;
  in.target_id = f.target_id;
  in.valid = f.valid;
  in.s = Eigen::Vector2d(f.normalised_xy[0], f.normalised_xy[1]);
  in.uv_px = Eigen::Vector2d(f.pixel_uv[0], f.pixel_uv[1]);
}

void ServoNode::manual(bool enable, const Eigen::Vector2d& heading_rate_per_s, std::int64_t now_us) {
  servo::ManualInput& in = inputs_.manual;
  in.received = true;
  in.sequence = ++manual_inputs_;
  in.utime_us = now_us;
  in.enable = enable;
  in.heading_rate_per_s = heading_rate_per_s;
}

void ServoNode::addWaypoint(const vine_lcm::designation_t& d) {
  servo::Waypoint w;
  w.target_id = d.target_id;
  w.kind = d.kind == vine_lcm::designation_t::KIND_PIXEL ? servo::DesignationKind::kPixel : servo::DesignationKind::kObject;
  w.pixel_uv = Eigen::Vector2d(d.pixel_uv[0], d.pixel_uv[1]);
  controller_.addWaypoint(w);
}

std::int64_t ServoNode::inputsDropped() const {
  return (features_ ? features_->counters().dropped() : 0) + manual_.counters().dropped() + imu_.counters().dropped() +
         pressure_.counters().dropped() + growth_.counters().dropped() + waypoints_.counters().dropped() +
         designation_.counters().dropped() + operator_.counters().dropped();
}

void ServoNode::step(std::int64_t now_us) {
  feature_pending_ = false;
  inputs_.command = pending_command_;
  pending_command_ = servo::OperatorCommand::kNone;
  controller_.step(now_us, inputs_);
  persistCalibration();
  publishOutputs(now_us);
  publishCalibration(now_us);
  holdGrowthWhileCalibrating(now_us);
  stopGrowthOnLoss(now_us);
  repeatGrowthWord(now_us);
}

void ServoNode::publishGrowth(std::int64_t now_us, std::int8_t kind, double rate_per_s) {
  vine_lcm::growth_command_t g{};
  g.utime = now_us;
  g.sequence = ++growth_stop_sequence_;
  g.kind = kind;
  g.rate_per_s = rate_per_s;
  bus::publish(bus_, bus::channels::kGrowthCommand, g);
  const bool word = kind == vine_lcm::growth_command_t::KIND_HOLD || kind == vine_lcm::growth_command_t::KIND_RELEASE;
  growth_word_ = word ? std::optional(g) : std::nullopt;  // a stop of its own supersedes the word
  growth_word_sent_us_ = now_us;
}

// The latest hold or release again, with its sequence, every bus::kGrowthWordRepeatUs: a lost
// release would otherwise hold growth for the rest of the run (bus/growth_words.hpp).
void ServoNode::repeatGrowthWord(std::int64_t now_us) {
  if (!growth_word_ || now_us - growth_word_sent_us_ < bus::kGrowthWordRepeatUs) return;
  growth_word_->utime = now_us;
  bus::publish(bus_, bus::channels::kGrowthCommand, *growth_word_);
  growth_word_sent_us_ = now_us;
}

// Sec. IV-D: the strokes assume a robot of one length. The servo holds growth from the first
// stroke of every attempt and releases it only once an attempt is accepted: a refused
// calibration keeps the robot where it is (the operator may grow it on purpose, which lifts
// the hold, and the servo then tries again: calibration.retry_after_growth_alpha).
void ServoNode::holdGrowthWhileCalibrating(std::int64_t now_us) {
  const bool calibrating = controller_.state() == servo::ServoState::kCalibrating;
  const int attempt = controller_.output().status.calibration_attempts;
  if (!options_.servo.calibration.hold_growth) return;
  if (calibrating && attempt != growth_held_for_attempt_) {
    growth_held_for_attempt_ = attempt;
    growth_held_ = true;
    publishGrowth(now_us, vine_lcm::growth_command_t::KIND_HOLD, 0.0);
  } else if (growth_held_ && controller_.calibration()) {
    growth_held_ = false;
    publishGrowth(now_us, vine_lcm::growth_command_t::KIND_RELEASE, 0.0);
  }
}

// Growth while the target is lost: stop_growth_on_loss stops it on entering TargetLost and
// the operator resumes it; otherwise a search holds it (KIND_HOLD) while it lasts and
// releases it (KIND_RELEASE) once the target is back (the latched rate applies again; an
// operator's rate during the search lifted the hold already and stands).
void ServoNode::stopGrowthOnLoss(std::int64_t now_us) {
  const servo::ServoStatus& status = controller_.output().status;
  const bool lost = controller_.state() == servo::ServoState::kTargetLost;
  if (lost && !target_was_lost_ && options_.servo.stop_growth_on_loss) {
    publishGrowth(now_us, vine_lcm::growth_command_t::KIND_RATE, 0.0);
  }
  if (status.searching && !search_holds_growth_ && !options_.servo.stop_growth_on_loss) {
    search_holds_growth_ = true;
    publishGrowth(now_us, vine_lcm::growth_command_t::KIND_HOLD, 0.0);
  } else if (!lost && search_holds_growth_) {
    search_holds_growth_ = false;
    publishGrowth(now_us, vine_lcm::growth_command_t::KIND_RELEASE, 0.0);
  }
  target_was_lost_ = lost;
}

void ServoNode::publishOutputs(std::int64_t now_us) {
  const servo::ServoOutput& out = controller_.output();
  if (out.command.sequence > last_published_command_) {
    last_published_command_ = out.command.sequence;
    vine_lcm::pressure_command_t c{};
    c.utime = out.command.utime_us;
    c.sequence = out.command.sequence;
    c.answered_frame_utime = out.command.frame_utime_us;
    for (int i = 0; i < 3; ++i) c.spam_pressure_kpa[i] = out.command.setpoint_kpa[i];
    c.main_tube_pressure_kpa = options_.main_tube_kpa;
    bus::publish(bus_, bus::channels::kPressureCommand, c);
  }
  const servo::ServoStatus& s = out.status;
  publishSpinEstimates(now_us, s);
  vine_lcm::servo_status_t m{};
  m.utime = now_us;
  m.state = bus::servoStatusState(s.state, s.searching);
  m.angular_error_deg = s.angular_error_deg;
  m.pixel_error_px = s.pixel_error_px;
  m.feature_velocity_xy[0] = s.s_dot_per_s[0];
  m.feature_velocity_xy[1] = s.s_dot_per_s[1];
  copyJacobian(s.image_jacobian, m.image_jacobian);
  m.beta_rad = s.beta.beta_rad;
  m.beta_estimator = static_cast<std::int8_t>(s.beta.estimator);
  m.beta_observable = s.beta.observable;
  m.beta_held = s.beta.held;
  m.kp_per_s = s.gains.kp_per_s;
  m.kd = s.gains.kd;
  for (int i = 0; i < 3; ++i) m.commanded_spam_pressure_kpa[i] = s.setpoint_kpa[i];
  m.solver_iterations = s.solver_iterations;
  m.feature_sequence = s.inputs.feature_sequence;
  m.feature_frame_utime = s.inputs.feature_frame_utime_us;
  m.imu_sequence = s.inputs.imu_sequence;
  m.pressure_state_utime = s.inputs.pressure_state_utime_us;
  m.growth_state_utime = s.inputs.growth_utime_us;
  m.designations_received = designations_received_;
  m.waypoint_lists_received = waypoint_lists_received_;
  m.operator_command = static_cast<std::int8_t>(s.inputs.command);
  m.command_sequence = s.command_sequence;
  m.target_id = s.target_id;
  if (s.state == servo::ServoState::kCalibrationFailed) m.calibration_status = s.calibration_sentence;
  bus::publish(bus_, bus::channels::kServoStatus, m);
}

// Every estimator's beta, the one in use and those beside it (spin_estimates_t), just before
// the step's status and with its utime.
void ServoNode::publishSpinEstimates(std::int64_t now_us, const servo::ServoStatus& s) {
  vine_lcm::spin_estimates_t m{};
  m.utime = now_us;
  m.in_use = static_cast<std::int8_t>(s.beta.estimator);
  for (int k = 0; k < servo::SpinEstimators::kCount; ++k) {
    m.beta_rad[k] = s.beta_by_estimator[k].beta_rad;
    m.observable[k] = s.beta_by_estimator[k].observable;
    m.held[k] = s.beta_by_estimator[k].held;
  }
  const servo::SpinEstimate& bend_checked =
      s.beta_by_estimator[servo::SpinEstimators::kindIndex(servo::SpinEstimatorKind::kBendChecked)];
  m.bend_scale = bend_checked.bend_scale;
  m.droop_coefficient_rad = bend_checked.droop_coefficient_rad;
  m.elevation_residual_rad = bend_checked.elevation_residual_rad;
  bus::publish(bus_, bus::channels::kSpinEstimates, m);
}

// Each attempt's outcome once on VINE_JACOBIAN_CALIBRATION: the Jacobian, or ok = false with
// the refusal's sentence (calibrationFailureText's code made specific: which sPAM, how much).
void ServoNode::publishCalibration(std::int64_t now_us) {
  const servo::ServoStatus& s = controller_.output().status;
  const int attempt = s.calibration_attempts;  // 0: a stored calibration (useCalibration)
  if (attempt == calibration_published_for_attempt_) return;
  const std::optional<servo::CalibratedJacobian>& cal = controller_.calibration();
  const bool refused = s.state == servo::ServoState::kCalibrationFailed;
  const bool accepted = cal && (attempt == 0 || s.calibration_phase == servo::CalibrationPhase::kDone);
  if (!refused && !accepted) return;
  calibration_published_for_attempt_ = attempt;
  vine_lcm::jacobian_calibration_t r{};
  r.utime = now_us;
  r.ok = !refused;
  r.status = refused ? s.calibration_sentence : "ok";
  if (!refused) {
    r.utime = cal->utime_us;
    copyJacobian(cal->D_p_s, r.image_jacobian);
    r.alpha = cal->alpha;
    for (int i = 0; i < 3; ++i) r.spam_pressure_kpa[i] = cal->pressures_kpa[i];
    r.feature_noise = cal->feature_noise;
    r.s0[0] = cal->s0[0];
    r.s0[1] = cal->s0[1];
    r.delta_kpa = cal->delta_kpa;
    r.strokes_per_spam = cal->strokes_per_spam;
  }
  bus::publish(bus_, bus::channels::kJacobianCalibration, r);
}

void ServoCommandRecord::add(const servo::ServoOutput& out) {
  if (out.command.sequence == last_sequence_) return;
  last_sequence_ = out.command.sequence;
  rows_ += std::to_string(out.command.utime_us) + ',' + std::to_string(out.command.sequence) + ',' +
           std::to_string(out.command.frame_utime_us) + ',' + std::to_string(static_cast<int>(out.status.state));
  for (int i = 0; i < 3; ++i) rows_ += ',' + io::formatNumber(out.command.setpoint_kpa[i]);
  rows_ += ',' + io::formatNumber(out.status.angular_error_deg) + '\n';
}

std::string ServoCommandRecord::csvText() const {
  return "utime_us,sequence,answered_frame_utime_us,state,p1_kpa,p2_kpa,p3_kpa,angular_error_deg\n" + rows_;
}

}  // namespace vine::nodes
