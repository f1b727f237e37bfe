#include "family_draws.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vine/angles.hpp"
#include "vine/kinematics.hpp"
#include "vine/sim/backbone_load.hpp"
#include "vine/sim/discrete_backbone.hpp"

namespace vine::experiments {
namespace {

constexpr double kGravityMps2 = 9.81;

std::string rangeLabel(double v, const std::vector<double>& edges, const std::string& unit) {
  std::ostringstream out;
  std::size_t k = 0;
  while (k < edges.size() && v >= edges[k]) ++k;
  if (k == 0) {
    out << "< " << edges.front() << unit;
  } else if (k == edges.size()) {
    out << ">= " << edges.back() << unit;
  } else {
    out << edges[k - 1] << "-" << edges[k] << unit;
  }
  return out.str();
}

// ---- the model robot -------------------------------------------------------------------------

/// sPAM 1 alone at the pressure limit: the model's bend at alpha = 1 [deg].
double singleSpamBendDeg(const RobotParameters& robot) {
  const Pressures p(robot.limits.max_pressure_kpa, 0.0, 0.0);
  return KinematicsModel(robot).arcParameters(1.0, p).theta_rad * kDegPerRad;
}

/// Bisection for the x in [lo, hi] where the model's single-sPAM bend reaches bend_deg; `set`
/// puts x into the robot (the bend grows with x).
template <typename Set>
void bisectForBend(RobotParameters& robot, double bend_deg, double lo, double hi, Set set) {
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    set(mid);
    (singleSpamBendDeg(robot) < bend_deg ? lo : hi) = mid;
  }
  set(0.5 * (lo + hi));
}

/// The sPAMs' common contraction strain (l_i_eq = (1 - strain) l_eq) that bends the model
/// `bend_deg` with sPAM 1 alone at the limit. The strain stays at least kMinStrain, since
/// the true robot's lengths are drawn within a few percent of the model's and each of its
/// sPAMs must still contract; a softer sPAM gives the bend then.
void setContractionForBend(RobotParameters& robot, double bend_deg) {
  constexpr double kMinStrain = 0.06;
  auto strain = [&](double e) {
    for (SpamParameters& spam : robot.spams) spam.equilibrium_length_m = (1.0 - e) * robot.backbone.equilibrium_length_m;
  };
  bisectForBend(robot, bend_deg, kMinStrain, 0.6, strain);
  if (singleSpamBendDeg(robot) <= bend_deg * 1.001) return;
  std::array<double, kNumSpams> k{};
  for (int i = 0; i < kNumSpams; ++i) k[i] = robot.spams[i].stiffness_per_kpa_n_per_m;
  bisectForBend(robot, bend_deg, 1e-4, 1.0, [&](double scale) {
    for (int i = 0; i < kNumSpams; ++i) robot.spams[i].stiffness_per_kpa_n_per_m = scale * k[i];
  });
}

/// The tube's sag under gravity alone, straight out horizontally at alpha = 1 [deg].
double horizontalSagDeg(const RobotParameters& robot, const sim::RobotPhysics& physics) {
  sim::DiscreteBackbone backbone(robot, physics, true);
  sim::BackboneLoad load;
  load.gravity_Base_mps2 = Eigen::Vector3d(0.0, kGravityMps2, 0.0);
  load.backbone_kg_per_m = physics.mass.backbone_kg_per_m;
  load.tip_kg = physics.mass.tip_kg;
  backbone.solve(1.0, Pressures::Zero(), load);
  const double cosine = std::clamp(backbone.tipPose().R_BaseTip(2, 2), -1.0, 1.0);
  return std::acos(cosine) * kDegPerRad;
}

void scaleStiffnesses(RobotParameters& robot, double factor) {
  robot.backbone.axial_stiffness_n_per_m *= factor;
  robot.backbone.bending_stiffness_nm_per_rad *= factor;
  for (SpamParameters& spam : robot.spams) spam.stiffness_per_kpa_n_per_m *= factor;
}

/// An sPAM's tension per kPa with the robot straight at its rest length (k_i (l_eq - l_i_eq)).
double straightTensionPerKpa(const RobotParameters& robot) {
  double sum = 0.0;
  for (const SpamParameters& spam : robot.spams) {
    sum += spam.stiffness_per_kpa_n_per_m * (robot.backbone.equilibrium_length_m - spam.equilibrium_length_m);
  }
  return sum / kNumSpams;
}

void drawLayout(Draw& draw, double spacing_error_max_deg, RobotParameters& robot, FamilyClasses& classes) {
  double psi_deg = draw.uniform(0.0, 360.0), worst_error_deg = 0.0;
  robot.spams[0].angle_rad = psi_deg * kRadPerDeg;
  for (int i = 1; i < kNumSpams; ++i) {
    const double error_deg = draw.uniform(-spacing_error_max_deg, spacing_error_max_deg);
    worst_error_deg = std::max(worst_error_deg, std::abs(error_deg));
    psi_deg += 120.0 + error_deg;
    robot.spams[i].angle_rad = std::remainder(psi_deg, 360.0) * kRadPerDeg;
  }
  classes.push_back({"spam_layout", worst_error_deg < 5.0 ? "within 5 deg of 120" : "5-15 deg off 120"});
}

}  // namespace

void drawModelRobot(Draw& draw, const ModelRobotDraw& o, sim::Scenario& s, FamilyClasses& classes) {
  const RobotParameters base = s.robot;
  RobotParameters& robot = s.robot;
  const double length_m = draw.uniformIn(o.length_m), diameter_m = draw.uniformIn(o.diameter_m);
  const double length_ratio = base.backbone.equilibrium_length_m / length_m;  // Eqs. 21-23's 1/alpha
  const double diameter_ratio = diameter_m / base.backbone.diameter_m;
  robot.backbone.equilibrium_length_m = length_m;
  robot.backbone.diameter_m = diameter_m;
  robot.backbone.axial_stiffness_n_per_m *= length_ratio * draw.logUniformIn(o.stiffness_factor);
  robot.backbone.bending_stiffness_nm_per_rad *=
      length_ratio * std::pow(diameter_ratio, 3) * draw.logUniformIn(o.stiffness_factor);
  const double spam_factor = draw.logUniformIn(o.stiffness_factor);  // three sPAMs built alike
  for (SpamParameters& spam : robot.spams) spam.stiffness_per_kpa_n_per_m *= length_ratio * spam_factor;
  drawLayout(draw, o.spacing_error_max_deg, robot, classes);
  setContractionForBend(robot, draw.uniformIn(o.max_bend_deg));
  // The physics of a tube of this size: mass with the membrane's circumference, chamber
  // volumes with the cross-section; the sPAMs' saturation as far below the linear tension as
  // on the base robot.
  sim::RobotPhysics& physics = s.physics;
  const sim::RobotPhysics base_physics = physics;
  physics.mass.backbone_kg_per_m *= diameter_ratio;
  physics.pneumatics.main_tube.volume_per_length_l_per_m *= diameter_ratio * diameter_ratio;
  const double sag_bound_deg = draw.uniformIn(o.max_sag_deg);
  auto saturate = [&] {
    physics.spam_force.max_tension_per_kpa_n =
        base_physics.spam_force.max_tension_per_kpa_n * straightTensionPerKpa(robot) / straightTensionPerKpa(base);
  };
  saturate();
  for (int i = 0; i < 12; ++i) {
    const double sag_deg = horizontalSagDeg(robot, physics);
    if (sag_deg <= sag_bound_deg) break;
    scaleStiffnesses(robot, std::min(4.0, 1.05 * sag_deg / sag_bound_deg));
    saturate();
  }
  robot.validate();
  classes.push_back({"robot_length", rangeLabel(length_m, {0.6, 1.2}, " m")});
}

// ---- the camera ------------------------------------------------------------------------------

namespace {

/// Kannala-Brandt k1..k4 of a pinhole (r_d = tan theta) by least squares over [0, theta_max]:
/// r_d / theta - 1 = k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8.
std::array<double, 5> pinholeCoefficients(double theta_max_rad) {
  constexpr int kSamples = 64;
  Eigen::Matrix<double, kSamples, 4> A;
  Eigen::Matrix<double, kSamples, 1> b;
  for (int i = 0; i < kSamples; ++i) {
    const double theta = theta_max_rad * (i + 1) / kSamples, t2 = theta * theta;
    A.row(i) << t2, t2 * t2, t2 * t2 * t2, t2 * t2 * t2 * t2;
    b[i] = std::tan(theta) / theta - 1.0;
  }
  const Eigen::Vector4d k = A.colPivHouseholderQr().solve(b);
  return {k[0], k[1], k[2], k[3], 0.0};
}

}  // namespace

namespace {

void drawCameraEffects(Draw& draw, const CameraEffectsDraw& o, double frame_period_s, sim::CameraEffects& effects,
                       FamilyClasses& classes) {
  auto effect = [&](const char* name, double probability) {
    const bool on = draw.chance(probability);
    classes.push_back({name, on ? "on" : "off"});
    return on;
  };
  if (effect("motion_blur", o.motion_blur_probability)) {
    effects.motion_blur_samples = o.motion_blur_samples;
    effects.exposure_s = draw.uniformIn(o.exposure_fraction) * frame_period_s;
  }
  if (effect("vignetting", o.vignetting_probability)) effects.vignetting = draw.uniformIn(o.vignetting);
  if (effect("auto_exposure", o.auto_exposure_probability)) {
    effects.auto_exposure = true;
    effects.auto_exposure_time_constant_s = draw.uniformIn(o.auto_exposure_time_constant_s);
    effects.auto_exposure_target_dn = draw.uniformIn(o.auto_exposure_target_dn);
  }
  if (effect("jpeg", o.jpeg_probability)) effects.jpeg_quality = static_cast<int>(std::lround(draw.uniformIn(o.jpeg_quality)));
  if (effect("rolling_shutter", o.rolling_shutter_probability)) {
    effects.rolling_shutter_readout_s = draw.uniformIn(o.rolling_shutter_readout_fraction) * frame_period_s;
  }
  effects.validate(frame_period_s);
}

}  // namespace

void drawCamera(Draw& draw, const CameraDraw& o, sim::Scenario& s, FamilyClasses& classes) {
  KannalaBrandtCamera& camera = s.camera;
  const std::int64_t physics_step_us = s.physics_step_us;
  const Resolution& r = o.resolutions[static_cast<std::size_t>(draw.integer(0, static_cast<int>(o.resolutions.size()) - 1))];
  camera.width = static_cast<unsigned>(r.width_px);
  camera.height = static_cast<unsigned>(r.height_px);
  camera.u0 = 0.5 * (r.width_px - 1);
  camera.v0 = 0.5 * (r.height_px - 1);
  const double half_width_px = 0.5 * r.width_px, half_diagonal_px = 0.5 * std::hypot(r.width_px, r.height_px);
  const bool fisheye = draw.chance(o.fisheye_probability);
  std::ostringstream name;
  if (fisheye) {  // equidistant: the field across the width
    const double fov_deg = draw.uniformIn(o.fisheye_fov_deg);
    camera.px = camera.py = half_width_px / (0.5 * fov_deg * kRadPerDeg);
    camera.kb_coefficients = {0.0, 0.0, 0.0, 0.0, 0.0};
    camera.fov_deg = fov_deg;
    name << "fisheye_" << std::lround(fov_deg) << "deg";
  } else {  // the field across the width drawn; every pixel imaged (the diagonal's field)
    const double fov_deg = draw.uniformIn(o.pinhole_fov_deg);
    camera.px = camera.py = half_width_px / std::tan(0.5 * fov_deg * kRadPerDeg);
    const double diagonal_half_rad = std::atan(half_diagonal_px / camera.px);
    const double fitted_half_rad = std::min(1.04 * diagonal_half_rad, 89.0 * kRadPerDeg);
    camera.kb_coefficients = pinholeCoefficients(fitted_half_rad);
    camera.fov_deg = 2.0 * fitted_half_rad * kDegPerRad;
    name << "pinhole_" << std::lround(fov_deg) << "deg";
  }
  const double period_ticks = std::max(1.0, std::round(1e6 / draw.uniformIn(o.rate_hz) / physics_step_us));
  camera.rate_hz = 1e6 / (period_ticks * physics_step_us);
  camera.exposure = draw.uniformIn(o.exposure);
  name << "_" << r.width_px << "x" << r.height_px;
  camera.name = name.str();
  camera.validate();
  classes.push_back({"camera", fisheye ? "fisheye" : "pinhole"});
  classes.push_back({"resolution", rangeLabel(r.width_px, {640, 1280}, " px wide")});
  classes.push_back({"frame_rate", rangeLabel(camera.rate_hz, {25.0, 45.0}, " Hz")});
  if (o.draws_effects) drawCameraEffects(draw, o.effects, 1.0 / camera.rate_hz, s.camera_effects, classes);
}

double inViewHalfAngleDeg(const KannalaBrandtCamera& camera) {
  const double half_px = 0.5 * std::min(camera.width, camera.height);
  const double r_d = half_px / std::max(camera.px, camera.py);
  double lo = 0.0, hi = 0.5 * camera.fov_deg * kRadPerDeg;  // r_d(theta) increases up to fov / 2
  if (distortedRadius(camera, hi, nullptr) <= r_d) return hi * kDegPerRad;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (distortedRadius(camera, mid, nullptr) < r_d ? lo : hi) = mid;
  }
  return lo * kDegPerRad;
}

// ---- the room --------------------------------------------------------------------------------

double drawRoom(Draw& draw, const RoomDraw& o, sim::Scenario& s, FamilyClasses& classes) {
  const double noise_scale = draw.logUniformIn(o.noise_scale);
  sim::NoiseOptions& n = s.noise;
  for (double* v : {&n.pressure_kpa, &n.imu_mps2, &n.imu_bias_mps2, &n.camera_read_dn, &n.camera_shot_dn}) *v *= noise_scale;
  classes.push_back({"noise", rangeLabel(noise_scale, {1.0, 2.0}, "x")});

  const LightingClass& lighting = o.lighting[static_cast<std::size_t>(draw.integer(0, static_cast<int>(o.lighting.size()) - 1))];
  s.scene.ambient = draw.uniformIn(lighting.ambient);
  s.scene.sun = draw.uniformIn(lighting.sun);
  const double light_factor = draw.uniformIn(lighting.light_intensity_factor);
  classes.push_back({"lighting", lighting.name});

  // The base axis raised by the pitch about the horizontal axis across it; the base lifted
  // so that the robot, sagging, clears the floor at full length.
  const double pitch_deg = o.base_pitch_deg[static_cast<std::size_t>(draw.integer(0, static_cast<int>(o.base_pitch_deg.size()) - 1))];
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), axis_World = s.base_pose.R_WorldBase.col(2);
  const Eigen::Vector3d across = up.cross(axis_World);
  if (across.norm() > 1e-9) {
    s.base_pose.R_WorldBase = Eigen::AngleAxisd(-pitch_deg * kRadPerDeg, across.normalized()).toRotationMatrix() *
                              s.base_pose.R_WorldBase;
  }
  const double length_m = s.robot.backbone.equilibrium_length_m;
  const double clear_height_m = 0.1 + length_m * (0.3 + std::sin(std::max(0.0, -pitch_deg) * kRadPerDeg));
  s.base_pose.p_WorldBase_World.z() = std::max(s.base_pose.p_WorldBase_World.z(), clear_height_m);
  std::ostringstream pitch;
  pitch << (pitch_deg > 0 ? "+" : "") << pitch_deg << " deg";
  classes.push_back({"base_pitch", pitch.str()});
  return light_factor;
}

}  // namespace vine::experiments
