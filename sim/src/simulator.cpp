#include "vine/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/sim/backbone_load.hpp"

namespace vine::sim {
namespace {

const Scenario& validated(const Scenario& scenario) {
  scenario.validate();
  return scenario;
}

Eigen::Matrix3d rotationAboutZ(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// beta(t) from a script: piecewise linear, held before the first and after the last key.
double scriptedBetaRad(const std::vector<SpinKeyframe>& script, double t_s) {
  if (t_s <= script.front().t_s) return script.front().beta_deg * kRadPerDeg;
  for (std::size_t i = 1; i < script.size(); ++i) {
    if (t_s <= script[i].t_s) {
      const double w = (t_s - script[i - 1].t_s) / (script[i].t_s - script[i - 1].t_s);
      return ((1.0 - w) * script[i - 1].beta_deg + w * script[i].beta_deg) * kRadPerDeg;
    }
  }
  return script.back().beta_deg * kRadPerDeg;
}

/// Ticks of camera poses a frame needs: its exposure and readout, and one on either side.
std::size_t cameraPoseCapacity(const Scenario& scenario) {
  const double span_us = scenario.camera_effects.frameSpanS() * 1e6;
  return static_cast<std::size_t>(std::ceil(span_us / static_cast<double>(scenario.physics_step_us))) + 2;
}

void requireFinite(double value, const std::string& name) {
  if (!std::isfinite(value)) throw InvalidInput(name + ": must be finite");
}

}  // namespace

BackboneLoad backboneLoadOf(const Scenario& scenario) {
  BackboneLoad load;
  if (scenario.effects.gravity) {
    const Eigen::Vector3d gravity_World_mps2(0.0, 0.0, -kStandardGravityMps2);
    load.gravity_Base_mps2 = scenario.base_pose.R_WorldBase.transpose() * gravity_World_mps2;
    load.backbone_kg_per_m = scenario.physics.mass.backbone_kg_per_m;
    load.tip_kg = scenario.effects.tip_mass ? scenario.physics.mass.tip_kg : 0.0;
  }
  return load;
}

Simulator::Simulator(const Scenario& scenario)
    : scenario_(validated(scenario)),
      step_us_(scenario.physics_step_us),
      imu_period_us_(std::max<std::int64_t>(step_us_, std::llround(1e6 / scenario.imu_rate_hz))),
      pneumatics_(scenario.physics.pneumatics, scenario.truth.backbone.equilibrium_length_m),
      backbone_(scenario.truth, scenario.physics, scenario.effects.spam_saturation),
      renderer_(visp::FisheyeCamera(scenario.camera), makeRenderScene(scenario.scene, scenario.targets, scenario.base_pose),
                scenario.noise, RandomStream(scenario.seed, StreamId::kCamera).nextU64(), scenario.camera_effects),
      camera_poses_(cameraPoseCapacity(scenario)),
      alpha_(scenario.growth.initial_alpha),
      beta_rad_(scenario.spin.initial_deg * kRadPerDeg),
      pressure_noise_(scenario.seed, StreamId::kPressureSensors),
      imu_noise_(scenario.seed, StreamId::kImuNoise),
      camera_noise_(scenario.seed, StreamId::kCamera),
      spin_noise_(scenario.seed, StreamId::kSpin) {
  load_ = backboneLoadOf(scenario_);
  camera_noise_.nextU64();  // the first draw seeded the noise table
  RandomStream bias_stream(scenario_.seed, StreamId::kImuBias);
  for (int k = 0; k < 3; ++k) imu_bias_mps2_[k] = scenario_.noise.imu_bias_mps2 * bias_stream.normal();
  if (!scenario_.spin.script.empty()) beta_rad_ = scriptedBetaRad(scenario_.spin.script, 0.0);

  const Pressures& p0 = scenario_.initial_spam_pressures_kpa;
  pneumatics_.setPressures({p0[0], p0[1], p0[2], scenario_.growth.main_tube_kpa});
  pneumatics_.setSetpoints({p0[0], p0[1], p0[2], scenario_.growth.main_tube_kpa});
  stiffness_pressure_kpa_ = p0;
  if (scenario_.contact.enabled) {
    const BackboneContact contact(scenario_.contact, scenario_.scene, scenario_.base_pose,
                                  0.5 * scenario_.truth.backbone.diameter_m, scenario_.physics.segments);
    backbone_.setContact(contact);
    truth_.contacts.reserve(static_cast<std::size_t>(contact.sampleCount()));
  }
  truth_.p_BaseNode_Base.resize(static_cast<std::size_t>(scenario_.physics.segments) + 1);
  solveShape();
  readPressureSensors();
  growth_ = GrowthState{0, alpha_, 0.0, false};
  updateTruth();
  sampleImu();
  next_imu_us_ = imu_period_us_;
}

void Simulator::advanceTo(std::int64_t now_us) {
  requested_us_ = std::max(requested_us_, now_us);
  while (now_us_ + step_us_ <= requested_us_) tick();
}

void Simulator::step(double dt_s) {
  requireFinite(dt_s, "dt_s");
  if (dt_s < 0.0) throw InvalidInput("dt_s: must be >= 0");
  advanceTo(std::max(requested_us_, now_us_) + std::llround(dt_s * 1e6));
}

void Simulator::setValveOutputs(const ValveOutputs& outputs) {
  for (int i = 0; i < kNumSpams; ++i) requireFinite(outputs.spam[i], "spam_valve[" + std::to_string(i) + "]");
  requireFinite(outputs.main_tube, "main_tube_valve");
  pneumatics_.setValveOpenings({outputs.spam[0], outputs.spam[1], outputs.spam[2], outputs.main_tube});
}

void Simulator::setPressureSetpoints(const PressureSetpoints& setpoints) {
  for (int i = 0; i < kNumSpams; ++i) {
    const double p = setpoints.spam_kpa[i];
    if (!std::isfinite(p) || p < 0.0) throw InvalidInput("spam_pressure_kpa[" + std::to_string(i) + "]: must be finite and >= 0");
  }
  if (!std::isfinite(setpoints.main_tube_kpa) || setpoints.main_tube_kpa < 0.0) {
    throw InvalidInput("main_tube_pressure_kpa: must be finite and >= 0");
  }
  const Pressures& p = setpoints.spam_kpa;
  pneumatics_.setSetpoints({p[0], p[1], p[2], setpoints.main_tube_kpa});
}

void Simulator::setGrowthRate(double rate_per_s) {
  if (!std::isfinite(rate_per_s) || rate_per_s < 0.0) {
    throw InvalidInput("rate_per_s: must be finite and >= 0 (eversion never shrinks the robot)");
  }
  growth_command_per_s_ = rate_per_s;
}

bool Simulator::growthAllowed() const {
  const RobotLimits& lim = scenario_.truth.limits;
  const double main_kpa = pneumatics_.pressures_kpa()[kMainTube];
  return growth_command_per_s_ > 0.0 && main_kpa >= lim.main_tube_min_kpa &&
         main_kpa <= lim.main_tube_max_kpa && alpha_ < lim.alpha_max;
}

void Simulator::tick() {
  const double dt_s = step_us_ * 1e-6;
  const bool growing = growthAllowed();
  const double alpha_max = scenario_.truth.limits.alpha_max;
  const double rate = growing ? std::min(growth_command_per_s_, (alpha_max - alpha_) / dt_s) : 0.0;
  pneumatics_.step(dt_s, alpha_, rate);
  alpha_ = std::min(alpha_ + rate * dt_s, alpha_max);
  now_us_ += step_us_;
  updateSpin(dt_s, growing);
  updateStiffnessPressures();
  if (now_us_ % scenario_.shape_period_us == 0) solveShape();
  growth_ = GrowthState{now_us_, alpha_, rate, growing};
  readPressureSensors();
  updateTruth();
  if (now_us_ >= next_imu_us_) {
    sampleImu();
    next_imu_us_ += imu_period_us_;
  }
}

void Simulator::updateSpin(double dt_s, bool growing) {
  const SpinModel& spin = scenario_.spin;
  if (!spin.script.empty()) {
    beta_rad_ = scriptedBetaRad(spin.script, now_us_ * 1e-6);
    return;
  }
  if (!growing) return;  // the camera spins as the robot everts
  beta_rad_ += spin.rate_deg_per_s * kRadPerDeg * dt_s;
  if (spin.random_walk_deg_per_sqrt_s > 0.0) {
    beta_rad_ += spin.random_walk_deg_per_sqrt_s * kRadPerDeg * std::sqrt(dt_s) * spin_noise_.normal();
  }
}

void Simulator::updateStiffnessPressures() {
  const std::array<double, kNumChambers>& p = pneumatics_.pressures_kpa();
  const double half_width = 0.5 * scenario_.physics.spam_force.hysteresis_kpa;
  for (int i = 0; i < kNumSpams; ++i) {
    if (!scenario_.effects.hysteresis) {
      stiffness_pressure_kpa_[i] = p[i];
    } else {
      // Play operator: follows only once the pressure moves half the width away, with the
      // play closing at zero gauge (a slack sPAM carries no tension): the band is
      // [max(0, p - w/2), p + min(w/2, p)], so p = 0 gives a stiffness pressure of 0.
      const double chamber_kpa = std::max(0.0, p[i]);
      const double lowest_kpa = std::max(0.0, chamber_kpa - half_width);
      const double highest_kpa = chamber_kpa + std::min(half_width, chamber_kpa);
      stiffness_pressure_kpa_[i] = std::clamp(stiffness_pressure_kpa_[i], lowest_kpa, highest_kpa);
    }
  }
}

void Simulator::solveShape() { backbone_.solve(alpha_, stiffness_pressure_kpa_, load_); }

void Simulator::readPressureSensors() {
  const std::array<double, kNumChambers>& p = pneumatics_.pressures_kpa();
  const NoiseOptions& noise = scenario_.noise;
  std::array<double, kNumChambers> reading{};
  for (int c = 0; c < kNumChambers; ++c) {
    reading[c] = p[c] + noise.pressure_kpa * pressure_noise_.normal();
    if (noise.pressure_quantum_kpa > 0.0) {
      reading[c] = noise.pressure_quantum_kpa * std::round(reading[c] / noise.pressure_quantum_kpa);
    }
  }
  sensor_.utime = now_us_;
  ++sensor_.sequence;
  sensor_.spam_kpa = Pressures(reading[0], reading[1], reading[2]);
  sensor_.main_tube_kpa = reading[kMainTube];
}

Eigen::Vector3d Simulator::gravity_Camera_mps2() const {
  return truth_.R_BaseCamera.transpose() * scenario_.base_pose.R_WorldBase.transpose() * gravity_World_mps2_;
}

void Simulator::sampleImu() {
  ImuSample& sample = imu_ring_[imu_count_ % kImuRing];
  ++imu_count_;
  sample.utime = now_us_;
  sample.sequence = imu_count_;
  Eigen::Vector3d noise;
  for (int k = 0; k < 3; ++k) noise[k] = scenario_.noise.imu_mps2 * imu_noise_.normal();
  // Bias and noise belong to the sensor: they live in the IMU frame.
  const Eigen::Matrix3d& R_CameraImu = scenario_.R_CameraImu;
  sample.gravity_Imu_mps2 = R_CameraImu.transpose() * truth_.gravity_Camera_mps2 + imu_bias_mps2_ + noise;
  sample.gravity_Camera_mps2 = R_CameraImu * sample.gravity_Imu_mps2;
  sample.q_WorldImu = Eigen::Quaterniond(scenario_.base_pose.R_WorldBase * truth_.R_BaseCamera * R_CameraImu).normalized();
}

std::size_t Simulator::imuSamplesSince(std::uint64_t after_sequence, std::vector<ImuSample>& out) const {
  const std::uint64_t oldest = imu_count_ > kImuRing ? imu_count_ - kImuRing + 1 : 1;
  std::size_t added = 0;
  for (std::uint64_t s = std::max(oldest, after_sequence + 1); s <= imu_count_; ++s, ++added) {
    out.push_back(imu_ring_[(s - 1) % kImuRing]);
  }
  return added;
}

void Simulator::updateTruth() {
  truth_.utime = now_us_;
  truth_.alpha = alpha_;
  truth_.alpha_rate_per_s = growth_.rate_per_s;
  truth_.growing = growth_.growing;
  truth_.beta_rad = beta_rad_;
  truth_.tip = backbone_.tipPose();
  // Eq. 36: the camera is the tip frame turned by beta about the optical axis.
  truth_.R_BaseCamera = truth_.tip.R_BaseTip * rotationAboutZ(beta_rad_);
  truth_.p_BaseCamera_Base = truth_.tip.p_BaseTip_Base;
  camera_poses_.record(now_us_, truth_.R_BaseCamera, truth_.p_BaseCamera_Base);
  truth_.p_BaseNode_Base = backbone_.p_BaseNode_Base();
  const std::array<double, kNumChambers>& p = pneumatics_.pressures_kpa();
  truth_.spam_pressure_kpa = Pressures(p[0], p[1], p[2]);
  truth_.main_tube_pressure_kpa = p[kMainTube];
  truth_.stiffness_pressure_kpa = stiffness_pressure_kpa_;
  truth_.gravity_Camera_mps2 = gravity_Camera_mps2();
  truth_.shape = backbone_.report();
  if (const BackboneContact* contact = backbone_.contact()) truth_.contacts = contact->contacts();
}

bool Simulator::hiddenNow(const TargetSpec& target) const {
  return scenario_start_us_ && target.hiddenAt((now_us_ - *scenario_start_us_) * 1e-6);  // scenario time
}

void Simulator::updateHiddenTargets() {
  for (std::size_t i = 0; i < scenario_.targets.size(); ++i) renderer_.setTargetHidden(i, hiddenNow(scenario_.targets[i]));
}

void Simulator::renderFrame(CameraFrame& frame) {
  updateHiddenTargets();
  renderer_.render(camera_poses_, now_us_, camera_noise_, frame.bgr);
  frame.utime = now_us_;
  frame.sequence = ++frame_count_;
  frame.width = scenario_.camera.width;
  frame.height = scenario_.camera.height;
}

TargetTruth Simulator::targetTruth(std::size_t index) {
  VINE_DEMAND(index < scenario_.targets.size());
  const TargetSpec& target = scenario_.targets[index];
  TargetTruth t;
  const Eigen::Vector3d offset_Base = target.position_m - truth_.p_BaseCamera_Base;
  t.p_CameraTarget_Camera = truth_.R_BaseCamera.transpose() * offset_Base;
  t.distance_from_tip_m = (target.position_m - truth_.tip.p_BaseTip_Base).norm();
  const double distance = offset_Base.norm();
  const Eigen::Vector3d& c = t.p_CameraTarget_Camera;
  t.off_axis_deg = std::atan2(std::hypot(c.x(), c.y()), c.z()) / kRadPerDeg;
  if (t.p_CameraTarget_Camera.z() > 0.0) {
    t.normalised_xy = t.p_CameraTarget_Camera.head<2>() / t.p_CameraTarget_Camera.z();
  }
  // In the field: within the lens's field of view and on the sensor (a fisheye's circle
  // reaches past a 4:3 sensor's top and bottom edges).
  t.in_field = camera().project(t.p_CameraTarget_Camera, t.pixel_uv) && t.pixel_uv.x() >= 0.0 &&
               t.pixel_uv.y() >= 0.0 && t.pixel_uv.x() <= scenario_.camera.width - 1.0 &&
               t.pixel_uv.y() <= scenario_.camera.height - 1.0;
  // Occluded if a surface is hit before the target (a marker's own sphere does not count).
  const double own_radius = target.kind == TargetKind::kMarker ? target.marker.radius_m : 0.0;
  updateHiddenTargets();
  t.hidden = hiddenNow(target);
  const double hit = renderer_.castRay(truth_.p_BaseCamera_Base, offset_Base / distance);
  t.occluded = hit < distance - own_radius - 1e-3;
  return t;
}

}  // namespace vine::sim
