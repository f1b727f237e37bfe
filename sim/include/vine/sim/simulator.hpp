#pragma once
// The simulator: the true robot, its valves, its tip camera and its IMU, as a
// library. Lockstep and deterministic: time moves only in advanceTo()/step(), in fixed
// physics ticks (Scenario::physics_step_us, 1 ms by default), and the same scenario, seed
// and sequence of calls give the same bytes out. No clock, no threads, no files, no LCM.
//
// Each tick, in this order:
//   1. growth: alpha rises at the commanded rate while the main tube is within
//      [main_tube_min_kpa, main_tube_max_kpa] and alpha < alpha_max; never shrinks;
//   2. pneumatics (pneumatics.hpp): valves or regulators fill and vent the four chambers,
//      whose volumes grow with alpha;
//   3. camera spin beta: drifts while growing (rate + random walk) or follows a script;
//   4. sPAM hysteresis (play operator) when enabled;
//   5. the shape, every shape_period_us (200 Hz): DiscreteBackbone::solve (warm-started
//      Newton) under gravity and tip mass, and contact with the scene when enabled
//      (contact.hpp);
//   6. sensors: pressure readings every tick; an IMU sample on the imu_rate_hz grid.
// Camera frames are rendered on request (renderFrame), of the state at nowUs(): their readout
// ends then. With camera effects that expose over time (motion blur, rolling shutter:
// camera_effects.hpp) the camera pose of every tick is kept, as far back as a frame's
// exposure and readout reach, and the renderer interpolates between ticks.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "vine/sim/discrete_backbone.hpp"
#include "vine/visp/fisheye_camera.hpp"
#include "vine/sim/pneumatics.hpp"
#include "vine/sim/random.hpp"
#include "vine/sim/renderer.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::sim {

inline constexpr double kStandardGravityMps2 = 9.80665;

/// Valve drive as valve_output_t: per valve in [-1, 1]; > 0 fills, < 0 vents, 0 closed.
struct ValveOutputs {
  std::array<double, kNumSpams> spam{};
  double main_tube = 0.0;
};

/// Open-loop pressure set-points, held by the simulator's own regulators [kPa gauge].
struct PressureSetpoints {
  Pressures spam_kpa = Pressures::Zero();
  double main_tube_kpa = 0.0;
};

/// What the pressure sensors read (noisy), as sensor_pressures_t.
struct SensorPressures {
  std::int64_t utime = 0;
  std::uint64_t sequence = 0;
  Pressures spam_kpa = Pressures::Zero();
  double main_tube_kpa = 0.0;
};

/// As growth_state_t.
struct GrowthState {
  std::int64_t utime = 0;
  double alpha = 0.0;
  double rate_per_s = 0.0;
  bool growing = false;
};

/// A BNO055-like sample from the IMU fixed to the camera. gravity is the gravitational
/// acceleration g (pointing down, toward the earth, 9.81 m/s^2) with white noise and a
/// constant bias, in the IMU's own frame (as the sensor reports it; VINE_SIM_IMU_RAW) and in
/// the camera frame (gravity_Camera = R_CameraImu gravity_Imu; VINE_IMU). q_WorldImu is
/// the noiseless orientation of the IMU in World (a BNO055 has its own heading reference).
struct ImuSample {
  std::int64_t utime = 0;
  std::uint64_t sequence = 0;
  Eigen::Vector3d gravity_Imu_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity_Camera_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WorldImu = Eigen::Quaterniond::Identity();
};

/// An 8-bit BGR frame (camera_image_t's channel order), row-major, width * height * 3.
struct CameraFrame {
  std::int64_t utime = 0;
  std::uint64_t sequence = 0;
  unsigned width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
};

/// The true state, for tests and plots.
struct GroundTruth {
  std::int64_t utime = 0;
  double alpha = 0.0;
  double alpha_rate_per_s = 0.0;
  bool growing = false;
  double beta_rad = 0.0;
  TipPose tip;                                   // p_BaseTip_Base, R_BaseTip
  Eigen::Matrix3d R_BaseCamera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BaseCamera_Base = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p_BaseNode_Base;  // the discretised backbone, N + 1 nodes
  Pressures spam_pressure_kpa = Pressures::Zero();        // in the chambers
  Pressures stiffness_pressure_kpa = Pressures::Zero();   // setting K_i (after hysteresis)
  double main_tube_pressure_kpa = 0.0;
  Eigen::Vector3d gravity_Camera_mps2 = Eigen::Vector3d::Zero();  // noiseless
  ShapeSolveReport shape;
  std::vector<ContactPoint> contacts;  // samples touching the scene (contact.enabled)
};

/// Where a target appears to the tip camera, now.
struct TargetTruth {
  Eigen::Vector3d p_CameraTarget_Camera = Eigen::Vector3d::Zero();
  double off_axis_deg = 0.0;            // angle between the optical axis and the bearing
  bool in_field = false;                // in front, within the field of view and on the sensor
  bool occluded = false;                // a surface lies between the camera and the target
  bool hidden = false;                  // in one of the target's hidden intervals
  Eigen::Vector2d normalised_xy = Eigen::Vector2d::Zero();  // X/Z, Y/Z (when in front)
  Eigen::Vector2d pixel_uv = Eigen::Vector2d::Zero();       // vpMeterPixelConversion (in field)
  double distance_from_tip_m = 0.0;
};

class Simulator {
 public:
  /// Validates the scenario (throws vine::InvalidInput naming the key).
  explicit Simulator(const Scenario& scenario);

  // ---- time ----
  std::int64_t nowUs() const { return now_us_; }
  std::int64_t physicsStepUs() const { return step_us_; }
  /// Runs every physics tick that ends at or before now_us (earlier times: nothing).
  void advanceTo(std::int64_t now_us);
  /// advanceTo(requested time + dt_s); requested times accumulate without rounding drift.
  void step(double dt_s);

  // ---- inputs (held until changed; each switches the pneumatic mode) ----
  /// Drive mode: openings in [-1, 1] (clamped). Throws vine::InvalidInput if not finite.
  void setValveOutputs(const ValveOutputs& outputs);
  /// Set-point mode: the simulator's regulators hold these. Throws if not finite or < 0.
  void setPressureSetpoints(const PressureSetpoints& setpoints);
  /// Commanded growth rate d alpha / dt >= 0 (throws otherwise).
  void setGrowthRate(double rate_per_s);
  /// The scenario's clock starts at simulator time `sim_us` (default 0; later after a start-up
  /// phase, see ScenarioOperator::start): targets' hidden_intervals are scenario times.
  /// nullopt: not started yet (a start-up phase is running; no target is hidden).
  void setScenarioStartUs(std::optional<std::int64_t> sim_us) { scenario_start_us_ = sim_us; }

  // ---- outputs ----
  const SensorPressures& sensorPressures() const { return sensor_; }
  const GrowthState& growthState() const { return growth_; }
  const ImuSample& latestImu() const { return imu_ring_[(imu_count_ + kImuRing - 1) % kImuRing]; }
  std::uint64_t imuSampleCount() const { return imu_count_; }
  /// Appends the samples with sequence > after_sequence still held (the last 64) to `out`.
  std::size_t imuSamplesSince(std::uint64_t after_sequence, std::vector<ImuSample>& out) const;
  /// Renders the tip camera's view now, with the scenario's camera effects (camera noise from
  /// the camera's own stream).
  void renderFrame(CameraFrame& frame);
  const GroundTruth& groundTruth() const { return truth_; }
  /// True bearing and pixel of scenario target `index` (computed on demand).
  TargetTruth targetTruth(std::size_t index);

  const Scenario& scenario() const { return scenario_; }
  const visp::FisheyeCamera& camera() const { return renderer_.camera(); }
  const DiscreteBackbone& backbone() const { return backbone_; }
  Renderer& renderer() { return renderer_; }

 private:
  static constexpr std::size_t kImuRing = 64;

  void tick();
  std::optional<std::int64_t> scenario_start_us_ = 0;
  bool hiddenNow(const TargetSpec& target) const;
  void updateHiddenTargets();  // the renderer hides targets in their hidden intervals
  bool growthAllowed() const;
  void updateSpin(double dt_s, bool growing);
  void updateStiffnessPressures();
  void solveShape();
  void readPressureSensors();
  void sampleImu();
  void updateTruth();
  Eigen::Vector3d gravity_Camera_mps2() const;

  Scenario scenario_;
  std::int64_t step_us_;
  std::int64_t imu_period_us_;
  std::int64_t now_us_ = 0;
  std::int64_t requested_us_ = 0;
  std::int64_t next_imu_us_ = 0;

  Pneumatics pneumatics_;
  DiscreteBackbone backbone_;
  Renderer renderer_;
  CameraPoseHistory camera_poses_;  // one per tick, as far back as camera_effects reach
  BackboneLoad load_;
  Eigen::Vector3d gravity_World_mps2_{0.0, 0.0, -kStandardGravityMps2};

  double alpha_;
  double growth_command_per_s_ = 0.0;
  double beta_rad_;
  Pressures stiffness_pressure_kpa_ = Pressures::Zero();
  RandomStream pressure_noise_, imu_noise_, camera_noise_, spin_noise_;
  Eigen::Vector3d imu_bias_mps2_ = Eigen::Vector3d::Zero();

  SensorPressures sensor_;
  GrowthState growth_;
  std::array<ImuSample, kImuRing> imu_ring_{};
  std::uint64_t imu_count_ = 0;
  std::uint64_t frame_count_ = 0;
  GroundTruth truth_;
};

}  // namespace vine::sim
