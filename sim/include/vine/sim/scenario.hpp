#pragma once
// What the simulator simulates: the true robot and its physics, the tip camera, the
// scene, the targets and the operator's script. Plain structs with in-class defaults and
// validate() methods that throw vine::InvalidInput naming the YAML key ("growth.rate_per_s:
// must be >= 0"); vine/sim/scenario_yaml.hpp loads them and adds the file and line.
//
// Frames (DESIGN.md sec. 2):
//   World  - z up, gravity (0, 0, -9.81) m/s^2; the scene (planes, boxes, ...) is given here.
//   Base   - the backbone base: +z the growth direction at the base, +x toward psi = 0;
//            placed in World by base_pose. Targets are given in Base.
//   Tip    - the constant-curvature tip frame of libvine, here the last discrete segment's.
//   Camera - ViSP axes (x right, y down, z optical axis) = Tip rotated by beta about z:
//            R_TipCamera = Rz(beta), so that cV_f = Rz(beta)^T as in Eq. 36.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vine/kannala_brandt_camera.hpp"
#include "vine/kinematics.hpp"  // Pressures
#include "vine/robot_parameters.hpp"
#include "vine/sim/camera_effects.hpp"
#include "vine/sim/contact_options.hpp"

namespace vine::sim {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Linear RGB reflectance or emission, each in [0, 1].
struct Rgb {
  float r = 0.5f, g = 0.5f, b = 0.5f;
};

// ------------------------------------------------------------------------------------------
// Physics of the true robot beyond the kinematic robot file ("physics" file,
// config/robots/*_physics.yaml). The robot file schema (config/robot.yaml) is fixed.

/// One pneumatic chamber (an sPAM or the main tube) and its flow-limited proportional valve.
/// Volume V = dead_volume + volume_per_length * alpha * l_eq: it grows with the everted
/// length, so a longer robot fills more slowly (Fig. 16).
struct ChamberParameters {
  double dead_volume_l = 0.02;               // tubing, fittings [litre]
  double volume_per_length_l_per_m = 0.31;   // chamber volume per metre of robot [l/m]
  double valve_max_flow_nl_per_min = 3.0;    // fully open, supply to atmosphere [normal l/min]
  double regulator_band_kpa = 0.25;          // set-point mode: valve fully open at this error
};

struct PneumaticParameters {
  double supply_kpa = 70.0;                  // gauge pressure upstream of the fill valves
  double atmosphere_kpa = 101.325;           // absolute
  double critical_pressure_ratio = 0.528;    // ISO 6358 b: choked flow below it
  ChamberParameters spam;                    // all three sPAMs alike
  ChamberParameters main_tube{0.05, 1.8, 20.0, 0.5};
  double substep_s = 2.5e-4;                 // explicit integration step of the chambers
};

struct MassParameters {
  double backbone_kg_per_m = 0.012;  // backbone + sPAMs + air, per metre of everted length
  double tip_kg = 0.004;             // tip camera, IMU and cap
};

/// sPAM force effects beyond Eqs. 2-3 (switched on by Effects).
struct SpamForceParameters {
  // Saturation: tension T = T_max tanh(K_i e / T_max) for stretch e > 0 and T = 0 for e < 0
  // (an sPAM pulls, never pushes), with T_max = max_tension_per_kpa_n * p_i (from Eq. 1,
  // F = -p dV/dL, a muscle's force is bounded by its pressure times an area: 0.45 N/kPa is
  // the cross-section of a 2.4 cm tube).
  double max_tension_per_kpa_n = 0.45;
  // Hysteresis: the pressure that sets K_i = k_i p_i follows the chamber pressure through a
  // play (backlash) operator of this full width, narrowing to none at zero gauge pressure
  // (band [max(0, p - w/2), p + min(w/2, p)]: a slack sPAM has no tension).
  double hysteresis_kpa = 0.4;
};

/// Newton minimisation of the discretised potential energy (see discrete_backbone.hpp).
struct SolverParameters {
  double gradient_tolerance = 1e-8;   // max |dE/dx| at convergence [N or N m]
  int max_iterations = 40;
  double hessian_refresh_ratio = 0.25;  // refresh the cached Hessian when |g| falls less
};

struct RobotPhysics {
  int segments = 16;  // N of Eqs. 10-12
  MassParameters mass;
  SpamForceParameters spam_force;
  PneumaticParameters pneumatics;
  SolverParameters solver;

  void validate() const;  // keys as in the physics file ("pneumatics.spam.dead_volume_l")
};

// ------------------------------------------------------------------------------------------
// The scene: seen by the camera, and felt by the tube when contact.enabled (contact.hpp).

/// A plane through point_world_m with normal normal_world; a rectangle when half_size_m is
/// finite, measured along axis_world (in the plane) and normal x axis. Checker texture when
/// checker_m > 0.
struct PlaneSpec {
  std::string name;
  Eigen::Vector3d point_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitX();
  Eigen::Vector2d half_size_m{kInfinity, kInfinity};
  Rgb rgb;
  Rgb checker_rgb;
  double checker_m = 0.0;
};

struct BoxSpec {
  std::string name;
  Eigen::Vector3d center_world_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WorldBox = Eigen::Matrix3d::Identity();  // from rpy_deg in YAML
  Eigen::Vector3d half_size_m{0.1, 0.1, 0.1};
  Rgb rgb;
};

/// An open cylindrical tube from start to end (a tunnel to grow through), one thin wall.
struct TunnelSpec {
  std::string name;
  Eigen::Vector3d start_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_world_m = Eigen::Vector3d::UnitX();
  double radius_m = 0.1;
  Rgb rgb;                // outside
  Rgb inner_rgb;          // inside
  double ring_m = 0.0;    // stripe period along the axis (0: plain)
};

/// A point light: a bright blob (Gaussian in angle, at least blob_sigma_px wide) that
/// saturates the sensor when bright; hidden by anything nearer along the same pixel ray.
struct LightSpec {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // World for scene lights, Base for targets
  double radius_m = 0.01;
  double intensity = 20.0;  // peak radiance (1 = white surface in full light)
  Rgb rgb{1.0f, 1.0f, 1.0f};
};

/// A coloured sphere marking a designated object.
struct MarkerSpec {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // World for scene markers, Base for targets
  double radius_m = 0.03;
  Rgb rgb{0.9f, 0.1f, 0.1f};
};

struct SceneSpec {
  double ambient = 0.45;                 // diffuse light from everywhere
  double sun = 0.55;                     // directional light along sun_direction_world
  Eigen::Vector3d sun_direction_world{0.3, 0.2, -1.0};
  Rgb background_rgb{0.05f, 0.05f, 0.07f};
  double blob_sigma_px = 1.2;            // smallest light blob, in pixels at the image centre
  std::vector<PlaneSpec> planes;
  std::vector<BoxSpec> boxes;
  std::vector<TunnelSpec> tunnels;
  std::vector<LightSpec> lights;         // World frame
  std::vector<MarkerSpec> markers;       // World frame

  void validate() const;
};

// ------------------------------------------------------------------------------------------
// Targets and the operator's script.

/// kLight: a light (dot tracker); kMarker: a coloured textured ball (template tracker);
/// kPoint: a point of the scene itself with nothing of its own drawn there (a tunnel's mouth,
/// a doorway), followed by its appearance (template tracker), as the paper's Fig. 18 designates
/// the tunnel's entrance. A point cannot be hidden.
enum class TargetKind { kLight, kMarker, kPoint };
enum class SwitchRule { kNone, kAtTime, kWhenReached };

/// A time interval [from_s, to_s) of scenario time.
struct TimeInterval {
  double from_s = 0.0;
  double to_s = 0.0;
  bool contains(double t_s) const { return t_s >= from_s && t_s < to_s; }
};

/// A designated target. The operator designates targets in order; after target i the rule
/// decides when target i + 1 is designated (at a time, or when the tip is within
/// reach_radius_m of target i). During its hidden intervals the target is not rendered (as
/// if covered: a light switched off, a ball behind a screen), so the tracker loses it.
struct TargetSpec {
  std::string name;
  TargetKind kind = TargetKind::kLight;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // Base frame
  double reach_radius_m = 0.05;
  SwitchRule switch_rule = SwitchRule::kNone;
  double switch_at_s = 0.0;
  std::vector<TimeInterval> hidden_intervals;  // increasing, not overlapping
  bool hiddenAt(double t_s) const;
  LightSpec light;    // appearance when kind == kLight (position copied from position_m)
  MarkerSpec marker;  // appearance when kind == kMarker
};

/// Growth commanded by the operator: rate_per_s from start_s to stop_s.
struct GrowthSchedule {
  double initial_alpha = 0.5;
  double rate_per_s = 0.0;
  double start_s = 0.0;
  double stop_s = kInfinity;
  double main_tube_kpa = 13.8;  // initial main-tube pressure and the open-loop set-point
};

struct SpinKeyframe {
  double t_s = 0.0;
  double beta_deg = 0.0;
};

/// Camera spin beta about the optical axis: drifts only while the robot grows (rate and
/// random walk), or follows a script (piecewise linear in time) when one is given.
struct SpinModel {
  double initial_deg = 0.0;
  double rate_deg_per_s = 0.0;
  double random_walk_deg_per_sqrt_s = 0.0;
  std::vector<SpinKeyframe> script;
};

struct NoiseOptions {
  double pressure_kpa = 0.05;          // white noise on each pressure reading (1 sigma)
  double pressure_quantum_kpa = 0.0;   // ADC step (0: none)
  double imu_mps2 = 0.03;              // white noise on each gravity component
  double imu_bias_mps2 = 0.05;         // constant bias per axis, drawn once from the seed
  double camera_read_dn = 1.5;         // read noise [DN]
  double camera_shot_dn = 0.25;        // shot noise variance per DN of signal

  void validate() const;
};

struct Effects {
  bool gravity = true;
  bool tip_mass = true;
  bool spam_saturation = false;
  bool hysteresis = false;
};

/// Antagonistic sinusoidal sweep on two sPAMs (Fig. 16): p_a = offset + amplitude sin(w t),
/// p_b = offset - amplitude sin(w t), cycles_per_frequency full cycles per frequency, after
/// settle_s at the offset.
struct SweepSpec {
  std::array<int, 2> spams{0, 1};  // 0-based here; 1-based in YAML
  double offset_kpa = 5.0;
  double amplitude_kpa = 4.0;
  std::vector<double> frequencies_hz;
  double cycles_per_frequency = 3.0;
  double settle_s = 5.0;
};

/// Open-loop pressure set-points from the operator (Figs. 15, 16): constant or a sweep.
struct OpenLoopSpec {
  bool enabled = false;
  Pressures spam_pressures_kpa = Pressures::Zero();
  bool has_sweep = false;
  SweepSpec sweep;
};

struct BasePose {
  Eigen::Vector3d p_WorldBase_World = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WorldBase = Eigen::Matrix3d::Identity();  // Rz(yaw) Ry(pitch) Rx(roll)
};

struct Scenario {
  std::string name;
  std::string source;          // the scenario file (for messages)
  std::string robot_path;      // the controller's model
  RobotParameters robot;
  std::string truth_path;      // the true robot
  RobotParameters truth;
  std::string physics_path;
  RobotPhysics physics;
  std::string camera_path;
  KannalaBrandtCamera camera;  // the tip camera (its own file: YAML or ViSP XML)
  BasePose base_pose;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  GrowthSchedule growth;
  SpinModel spin;
  std::vector<TargetSpec> targets;
  SceneSpec scene;
  NoiseOptions noise;
  Effects effects;
  OpenLoopSpec open_loop;
  ContactOptions contact;      // the `contact:` block (contact_options.hpp)
  CameraEffects camera_effects;  // the `camera_effects:` block (camera_effects.hpp)
  Pressures initial_spam_pressures_kpa = Pressures::Zero();  // chambers at t = 0
  std::int64_t physics_step_us = 1000;  // lockstep tick (pneumatics, growth, spin, sensors)
  std::int64_t shape_period_us = 5000;  // shape solves (a multiple of the tick): 200 Hz, far
                                        // above the bending bandwidth (< 0.5 Hz, Fig. 16)
  double imu_rate_hz = 100.0;
  // How the IMU sits on the camera (config/imu.yaml's R_CameraImu; YAML imu_mount_rpy_deg).
  Eigen::Matrix3d R_CameraImu = Eigen::Matrix3d::Identity();

  /// Throws vine::InvalidInput naming the key ("targets[1].reach_radius_m: ...").
  void validate() const;
};

/// R = Rz(yaw) Ry(pitch) Rx(roll), angles in degrees.
Eigen::Matrix3d rotationFromRpyDeg(const Eigen::Vector3d& rpy_deg);
/// Its inverse (pitch in [-90, 90] deg; away from pitch +-90 deg, where roll and yaw merge).
Eigen::Vector3d rpyDegFromRotation(const Eigen::Matrix3d& R);

}  // namespace vine::sim
