#include "servo_plant.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "vine/settling_time.hpp"

namespace vine::servo::testing {

SimulatedVine::SimulatedVine(const PlantOptions& options)
    : options_(options),
      model_(options.robot),
      alpha_(options.alpha),
      beta_(options.beta_rad),
      rng_(options.seed) {}

void SimulatedVine::advance(double dt_s, const Pressures& setpoint_kpa) {
  const double tau_s = 1.0 / (2.0 * M_PI * options_.pressure_cutoff_hz);
  const double decay = std::exp(-dt_s / tau_s);
  pressures_kpa_ = setpoint_kpa + (pressures_kpa_ - setpoint_kpa) * decay;
  alpha_ = std::min(alpha_ + options_.alpha_rate_per_s * dt_s, options_.robot.limits.alpha_max);
  beta_ += options_.spin_rate_rad_per_s * dt_s;
}

Eigen::Matrix3d SimulatedVine::R_BaseTip() const {
  return model_.tipPose(alpha_, pressures_kpa_).R_BaseTip;
}

Eigen::Matrix3d SimulatedVine::R_BaseCam() const { return R_BaseTip() * rotationTipCam(beta_); }

double SimulatedVine::offAxisAngleRad(const Eigen::Vector3d& d_Base) const {
  const Eigen::Vector3d axis_Base = R_BaseCam().col(2);
  return std::atan2(axis_Base.cross(d_Base).norm(), axis_Base.dot(d_Base));
}

FeatureInput SimulatedVine::feature(const Eigen::Vector3d& d_Base, int target_id,
                                    std::int64_t sequence, std::int64_t frame_utime_us) {
  const Projection projection = projectDirection(R_BaseCam(), d_Base);
  FeatureInput f;
  f.received = true;
  f.sequence = sequence;
  f.frame_utime_us = frame_utime_us;
  f.target_id = target_id;
  f.valid = projection.visible;
  f.s = projection.s + options_.feature_noise * Eigen::Vector2d(normal_(rng_), normal_(rng_));
  f.uv_px = pixelFromNormalized(options_.camera, f.s);
  return f;
}

ImuInput SimulatedVine::imu(std::int64_t sequence, std::int64_t utime_us) {
  ImuInput imu;
  imu.received = true;
  imu.sequence = sequence;
  imu.utime_us = utime_us;
  const Eigen::Vector3d noise(normal_(rng_), normal_(rng_), normal_(rng_));
  imu.gravity_Cam = 9.81 * (R_BaseCam().transpose() * options_.gravity_Base.normalized() +
                            options_.imu_noise * noise);
  return imu;
}

PressureStateInput SimulatedVine::pressureState(std::int64_t utime_us) const {
  PressureStateInput state;
  state.received = true;
  state.utime_us = utime_us;
  state.measured_kpa = pressures_kpa_;
  return state;
}

GrowthInput SimulatedVine::growth(std::int64_t utime_us) const {
  GrowthInput growth;
  growth.received = true;
  growth.utime_us = utime_us;
  growth.alpha = alpha_;
  return growth;
}

Eigen::Vector3d directionOffAxis(double off_axis_rad, double azimuth_rad) {
  return {std::sin(off_axis_rad) * std::cos(azimuth_rad),
          std::sin(off_axis_rad) * std::sin(azimuth_rad), std::cos(off_axis_rad)};
}

ClosedLoop::ClosedLoop(SimulatedVine& plant, ServoController& servo, const LoopOptions& options)
    : plant_(plant), servo_(servo), options_(options) {}

ServoInputs ClosedLoop::measure() {
  ServoInputs in;
  ++sequence_;
  const int target_id = servo_.output().status.target_id;
  const auto target = targets_.find(target_id);
  if (target != targets_.end()) {
    in_flight_.push_back(plant_.feature(target->second, target_id, sequence_, now_us_));
    if (target_lost_) in_flight_.back().valid = false;
  }
  const int depth = options_.latency_frames + 1;
  while (static_cast<int>(in_flight_.size()) > depth) in_flight_.pop_front();
  if (static_cast<int>(in_flight_.size()) == depth) in.feature = in_flight_.front();
  if (options_.send_imu) in.imu = plant_.imu(sequence_, now_us_);
  if (options_.send_pressure_state) in.pressure = plant_.pressureState(now_us_);
  if (options_.send_growth) in.growth = plant_.growth(now_us_);
  return in;
}

double ClosedLoop::currentTargetError() const {
  const auto target = targets_.find(servo_.output().status.target_id);
  return target == targets_.end() ? std::nan("") : plant_.offAxisAngleRad(target->second);
}

LoopTrace ClosedLoop::run(double duration_s,
                          const std::function<OperatorCommand(double)>& command) {
  LoopTrace trace;
  const auto frame_us = static_cast<std::int64_t>(std::llround(1e6 * options_.frame_period_s));
  const std::int64_t end_us = now_us_ + static_cast<std::int64_t>(std::llround(1e6 * duration_s));
  while (now_us_ < end_us) {
    ServoInputs in = measure();
    if (command) in.command = command(now_s());
    if (sink_) sink_->emplace_back(now_us_, in);
    const ServoOutput& out = servo_.step(now_us_, in);
    trace.t_s.push_back(now_s());
    trace.error_rad.push_back(currentTargetError());
    trace.state.push_back(out.status.state);
    trace.setpoint_kpa.push_back(out.command.setpoint_kpa);
    const double beta_error = out.status.beta.beta_rad - plant_.beta();
    trace.beta_error_rad.push_back(std::remainder(beta_error, 2 * M_PI));
    plant_.advance(1e-6 * static_cast<double>(frame_us), out.command.setpoint_kpa);
    now_us_ += frame_us;
  }
  return trace;
}

double ClosedLoop::runUntilCalibrated(double max_s) {
  const double start_s = now_s();
  while (now_s() - start_s < max_s) {
    run(options_.frame_period_s);
    const ServoState state = servo_.state();
    if (state != ServoState::kCalibrating && state != ServoState::kIdle) break;
  }
  return now_s() - start_s;
}

double settlingTime(const LoopTrace& trace, double threshold) {
  return vine::settlingTime(trace.t_s, trace.error_rad, threshold);
}

}  // namespace vine::servo::testing
