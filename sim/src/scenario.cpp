#include "vine/sim/scenario.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "vine/angles.hpp"
#include "vine/config_error.hpp"

namespace vine::sim {
namespace {

[[noreturn]] void fail(const std::string& key, const std::string& message) {
  throw ConfigError(key, message);
}

void requireFinite(double value, const std::string& key) {
  if (!std::isfinite(value)) fail(key, "must be finite");
}

void requirePositive(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0) fail(key, "must be finite and > 0");
}

void requireNonNegative(double value, const std::string& key) {
  if (!std::isfinite(value) || value < 0.0) fail(key, "must be finite and >= 0");
}

void requireFinite(const Eigen::Vector3d& v, const std::string& key) {
  if (!v.allFinite()) fail(key, "must be finite");
}

void requireUnitInterval(const Rgb& c, const std::string& key) {
  for (float channel : {c.r, c.g, c.b}) {
    if (!(channel >= 0.0f && channel <= 1.0f)) fail(key, "each channel must be in [0, 1]");
  }
}

void requireDirection(const Eigen::Vector3d& v, const std::string& key) {
  if (!v.allFinite() || v.norm() < 1e-9) fail(key, "must be a finite non-zero vector");
}

void validateChamber(const ChamberParameters& c, const std::string& key) {
  requirePositive(c.dead_volume_l, key + ".dead_volume_l");
  requireNonNegative(c.volume_per_length_l_per_m, key + ".volume_per_length_l_per_m");
  requirePositive(c.valve_max_flow_nl_per_min, key + ".valve_max_flow_nl_per_min");
  requirePositive(c.regulator_band_kpa, key + ".regulator_band_kpa");
}

void validatePlane(const PlaneSpec& p, const std::string& key) {
  requireFinite(p.point_world_m, key + ".point_world_m");
  requireDirection(p.normal_world, key + ".normal_world");
  requireDirection(p.axis_world, key + ".axis_world");
  const Eigen::Vector3d n = p.normal_world.normalized();
  if (p.axis_world.normalized().cross(n).norm() < 1e-3) fail(key + ".axis_world", "must not be parallel to normal_world");
  if (!(p.half_size_m[0] > 0.0 && p.half_size_m[1] > 0.0)) fail(key + ".half_size_m", "must be > 0 (or .inf)");
  requireUnitInterval(p.rgb, key + ".rgb");
  requireUnitInterval(p.checker_rgb, key + ".checker_rgb");
  requireNonNegative(p.checker_m, key + ".checker_m");
}

void validateLight(const LightSpec& l, const std::string& key, const std::string& position_key) {
  requireFinite(l.position_m, key + "." + position_key);
  requirePositive(l.radius_m, key + ".radius_m");
  requirePositive(l.intensity, key + ".intensity");
  requireUnitInterval(l.rgb, key + ".rgb");
}

void validateMarker(const MarkerSpec& m, const std::string& key, const std::string& position_key) {
  requireFinite(m.position_m, key + "." + position_key);
  requirePositive(m.radius_m, key + ".radius_m");
  requireUnitInterval(m.rgb, key + ".rgb");
}

void validateTarget(const TargetSpec& t, const std::string& key) {
  requireFinite(t.position_m, key + ".position_m");
  requirePositive(t.reach_radius_m, key + ".reach_radius_m");
  if (t.switch_rule == SwitchRule::kAtTime) requireNonNegative(t.switch_at_s, key + ".switch_at_s");
  for (std::size_t k = 0; k < t.hidden_intervals.size(); ++k) {
    const TimeInterval& h = t.hidden_intervals[k];
    const std::string item = key + ".hidden_intervals[" + std::to_string(k) + "]";
    requireNonNegative(h.from_s, item + ".from_s");
    requireFinite(h.to_s, item + ".to_s");
    if (!(h.to_s > h.from_s)) fail(item + ".to_s", "must be > from_s");
    if (k > 0 && h.from_s < t.hidden_intervals[k - 1].to_s) fail(item + ".from_s", "intervals must increase and not overlap");
  }
  if (t.kind == TargetKind::kLight) validateLight(t.light, key, "position_m");
  if (t.kind == TargetKind::kMarker) validateMarker(t.marker, key, "position_m");
  if (t.kind == TargetKind::kPoint && !t.hidden_intervals.empty()) {
    fail(key + ".hidden_intervals", "a point of the scene cannot be hidden (use a marker or a light)");
  }
}

void validateSpin(const SpinModel& s) {
  requireFinite(s.initial_deg, "spin.initial_deg");
  requireFinite(s.rate_deg_per_s, "spin.rate_deg_per_s");
  requireNonNegative(s.random_walk_deg_per_sqrt_s, "spin.random_walk_deg_per_sqrt_s");
  for (std::size_t i = 0; i < s.script.size(); ++i) {
    const std::string key = "spin.script[" + std::to_string(i) + "]";
    requireNonNegative(s.script[i].t_s, key + ".t_s");
    requireFinite(s.script[i].beta_deg, key + ".beta_deg");
    if (i > 0 && s.script[i].t_s <= s.script[i - 1].t_s) fail(key + ".t_s", "times must increase");
  }
}

void validateOpenLoop(const OpenLoopSpec& o, const RobotParameters& truth) {
  if (!o.enabled) return;
  for (int i = 0; i < kNumSpams; ++i) {
    const double p = o.spam_pressures_kpa[i];
    if (!std::isfinite(p) || p < 0.0 || p > truth.limits.max_pressure_kpa) {
      fail("open_loop.spam_pressures_kpa", "each must be in [0, limits.max_pressure_kpa] of the truth robot");
    }
  }
  if (!o.has_sweep) return;
  const SweepSpec& s = o.sweep;
  for (int spam : s.spams) {
    if (spam < 0 || spam >= kNumSpams) fail("open_loop.sweep.spams", "must be two sPAM numbers in 1..3");
  }
  if (s.spams[0] == s.spams[1]) fail("open_loop.sweep.spams", "must be two different sPAMs");
  requireNonNegative(s.offset_kpa, "open_loop.sweep.offset_kpa");
  requireNonNegative(s.amplitude_kpa, "open_loop.sweep.amplitude_kpa");
  if (s.amplitude_kpa > s.offset_kpa) fail("open_loop.sweep.amplitude_kpa", "must be <= offset_kpa (pressures stay >= 0)");
  if (s.offset_kpa + s.amplitude_kpa > truth.limits.max_pressure_kpa) {
    fail("open_loop.sweep.amplitude_kpa", "offset + amplitude exceeds limits.max_pressure_kpa");
  }
  if (s.frequencies_hz.empty()) fail("open_loop.sweep.frequencies_hz", "must list at least one frequency");
  for (double f : s.frequencies_hz) requirePositive(f, "open_loop.sweep.frequencies_hz");
  requirePositive(s.cycles_per_frequency, "open_loop.sweep.cycles_per_frequency");
  requireNonNegative(s.settle_s, "open_loop.sweep.settle_s");
}

}  // namespace

void RobotPhysics::validate() const {
  if (segments < 1 || segments > 256) fail("segments", "must be in 1..256");
  requireNonNegative(mass.backbone_kg_per_m, "mass.backbone_kg_per_m");
  requireNonNegative(mass.tip_kg, "mass.tip_kg");
  requirePositive(spam_force.max_tension_per_kpa_n, "spam_force.max_tension_per_kpa_n");
  requireNonNegative(spam_force.hysteresis_kpa, "spam_force.hysteresis_kpa");
  requirePositive(pneumatics.supply_kpa, "pneumatics.supply_kpa");
  requirePositive(pneumatics.atmosphere_kpa, "pneumatics.atmosphere_kpa");
  if (!(pneumatics.critical_pressure_ratio > 0.0 && pneumatics.critical_pressure_ratio < 0.99)) {
    fail("pneumatics.critical_pressure_ratio", "must be in (0, 0.99)");
  }
  validateChamber(pneumatics.spam, "pneumatics.spam");
  validateChamber(pneumatics.main_tube, "pneumatics.main_tube");
  if (!(pneumatics.substep_s > 0.0 && pneumatics.substep_s <= 1e-3)) fail("pneumatics.substep_s", "must be in (0, 0.001]");
  requirePositive(solver.gradient_tolerance, "solver.gradient_tolerance");
  if (solver.max_iterations < 1) fail("solver.max_iterations", "must be >= 1");
  if (!(solver.hessian_refresh_ratio > 0.0 && solver.hessian_refresh_ratio < 1.0)) {
    fail("solver.hessian_refresh_ratio", "must be in (0, 1)");
  }
}

void SceneSpec::validate() const {
  requireNonNegative(ambient, "scene.ambient");
  requireNonNegative(sun, "scene.sun");
  requireDirection(sun_direction_world, "scene.sun_direction_world");
  requireUnitInterval(background_rgb, "scene.background_rgb");
  requirePositive(blob_sigma_px, "scene.blob_sigma_px");
  for (std::size_t i = 0; i < planes.size(); ++i) validatePlane(planes[i], "scene.planes[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const std::string key = "scene.boxes[" + std::to_string(i) + "]";
    requireFinite(boxes[i].center_world_m, key + ".center_world_m");
    if (!(boxes[i].half_size_m.array() > 0.0).all() || !boxes[i].half_size_m.allFinite()) {
      fail(key + ".half_size_m", "must be finite and > 0");
    }
    requireUnitInterval(boxes[i].rgb, key + ".rgb");
  }
  for (std::size_t i = 0; i < tunnels.size(); ++i) {
    const std::string key = "scene.tunnels[" + std::to_string(i) + "]";
    requireFinite(tunnels[i].start_world_m, key + ".start_world_m");
    requireFinite(tunnels[i].end_world_m, key + ".end_world_m");
    if ((tunnels[i].end_world_m - tunnels[i].start_world_m).norm() < 1e-6) fail(key + ".end_world_m", "must differ from start_world_m");
    requirePositive(tunnels[i].radius_m, key + ".radius_m");
    requireNonNegative(tunnels[i].ring_m, key + ".ring_m");
    requireUnitInterval(tunnels[i].rgb, key + ".rgb");
    requireUnitInterval(tunnels[i].inner_rgb, key + ".inner_rgb");
  }
  for (std::size_t i = 0; i < lights.size(); ++i) {
    validateLight(lights[i], "scene.lights[" + std::to_string(i) + "]", "position_world_m");
  }
  for (std::size_t i = 0; i < markers.size(); ++i) {
    validateMarker(markers[i], "scene.markers[" + std::to_string(i) + "]", "position_world_m");
  }
}

void NoiseOptions::validate() const {
  requireNonNegative(pressure_kpa, "noise.pressure_kpa");
  requireNonNegative(pressure_quantum_kpa, "noise.pressure_quantum_kpa");
  requireNonNegative(imu_mps2, "noise.imu_mps2");
  requireNonNegative(imu_bias_mps2, "noise.imu_bias_mps2");
  requireNonNegative(camera_read_dn, "noise.camera_read_dn");
  requireNonNegative(camera_shot_dn, "noise.camera_shot_dn");
}

void CameraEffects::validate(double frame_period_s) const {
  const auto within = [](double value, double lo, double hi) { return std::isfinite(value) && value >= lo && value <= hi; };
  if (!within(exposure_s, 0.0, frame_period_s)) {
    fail("camera_effects.exposure_s", "must be in [0, 1 / camera rate_hz] s (a camera exposes at most a frame period)");
  }
  if (motion_blur_samples < 1 || motion_blur_samples > kMaxMotionBlurSamples) {
    fail("camera_effects.motion_blur_samples", "must be in 1.." + std::to_string(kMaxMotionBlurSamples));
  }
  if (motionBlur() && !(exposure_s > 0.0)) {
    fail("camera_effects.motion_blur_samples", "must be 1 when exposure_s is 0 (nothing moves during no exposure)");
  }
  if (!(std::isfinite(vignetting) && vignetting >= 0.0 && vignetting < 1.0)) fail("camera_effects.vignetting", "must be in [0, 1)");
  requirePositive(auto_exposure_time_constant_s, "camera_effects.auto_exposure_time_constant_s");
  if (!(std::isfinite(auto_exposure_target_dn) && auto_exposure_target_dn > 0.0 && auto_exposure_target_dn < 255.0)) {
    fail("camera_effects.auto_exposure_target_dn", "must be in (0, 255) DN");
  }
  if (jpeg_quality < 0 || jpeg_quality > 100) fail("camera_effects.jpeg_quality", "must be in 0..100 (0: no compression)");
  if (!within(rolling_shutter_readout_s, 0.0, frame_period_s)) {
    fail("camera_effects.rolling_shutter_readout_s", "must be in [0, 1 / camera rate_hz] s (a frame is read out within its period)");
  }
}

void Scenario::validate() const {
  if (name.empty()) fail("name", "must not be empty");
  try {
    truth.validate();
  } catch (const InvalidInput& e) {
    fail("truth", e.what());
  }
  try {
    physics.validate();
  } catch (const InvalidInput& e) {
    fail("physics", e.what());
  }
  try {
    camera.validate();
  } catch (const InvalidInput& e) {
    fail("camera", e.what());
  }
  requireFinite(base_pose.p_WorldBase_World, "base_pose.position_m");
  if (!base_pose.R_WorldBase.allFinite()) fail("base_pose.rpy_deg", "must be finite");
  requireNonNegative(duration_s, "duration_s");
  const RobotLimits& lim = truth.limits;
  if (!(growth.initial_alpha >= lim.alpha_min && growth.initial_alpha <= lim.alpha_max)) {
    fail("growth.initial_alpha", "must be within the truth robot's [alpha_min, alpha_max]");
  }
  requireNonNegative(growth.rate_per_s, "growth.rate_per_s");
  requireNonNegative(growth.start_s, "growth.start_s");
  if (!(growth.stop_s >= growth.start_s)) fail("growth.stop_s", "must be >= growth.start_s");
  if (!(growth.main_tube_kpa >= 0.0 && growth.main_tube_kpa <= 2.0 * lim.main_tube_max_kpa)) {
    fail("growth.main_tube_kpa", "must be in [0, 2 limits.main_tube_max_kpa]");
  }
  validateSpin(spin);
  for (std::size_t i = 0; i < targets.size(); ++i) validateTarget(targets[i], "targets[" + std::to_string(i) + "]");
  scene.validate();
  noise.validate();
  validateOpenLoop(open_loop, truth);
  contact.validate();
  camera_effects.validate(1.0 / camera.rate_hz);
  for (int i = 0; i < kNumSpams; ++i) {
    const double p = initial_spam_pressures_kpa[i];
    if (!std::isfinite(p) || p < 0.0 || p > truth.limits.max_pressure_kpa) {
      fail("initial_spam_pressures_kpa", "each must be in [0, limits.max_pressure_kpa] of the truth robot");
    }
  }
  if (physics_step_us < 50 || physics_step_us > 10000) fail("physics_step_us", "must be in 50..10000");
  if (shape_period_us < physics_step_us || shape_period_us % physics_step_us != 0 || shape_period_us > 100000) {
    fail("shape_period_us", "must be a multiple of physics_step_us, at most 100000");
  }
  requirePositive(imu_rate_hz, "imu_rate_hz");
  if (!R_CameraImu.allFinite() || !R_CameraImu.isUnitary(1e-9)) fail("imu_mount_rpy_deg", "must be a finite rotation");
  if (imu_rate_hz > 1e6 / static_cast<double>(physics_step_us)) fail("imu_rate_hz", "must not exceed the physics rate");
}

bool TargetSpec::hiddenAt(double t_s) const {
  for (const TimeInterval& h : hidden_intervals) {
    if (h.contains(t_s)) return true;
  }
  return false;
}

Eigen::Matrix3d rotationFromRpyDeg(const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d r = rpy_deg * (kPi / 180.0);
  return (Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpyDegFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw) * (180.0 / kPi);
}

}  // namespace vine::sim
