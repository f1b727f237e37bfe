#pragma once
// A simulated vine for the servo tests: libvine's kinematics, first-order pressure dynamics
// (cutoff ~0.5 Hz, Sec. V-C), growth, a tip camera that may spin about its optical axis
// (R_TipCam = Rz(beta), Eq. 36), far targets projected into it, an IMU on the camera, and a
// tracker that reports the servo's current target. Ground truth is exposed. Seeded noise.
#include <Eigen/Core>
#include <deque>
#include <functional>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "vine/kinematics.hpp"
#include "vine/kannala_brandt_camera.hpp"
#include "vine/servo/image_jacobian.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::servo::testing {

/// The camera these tests were written with: a 640x480, 170 degree equidistant fisheye
/// (r_d = theta: 85 deg at 320 px from the principal point (320, 240)), stated here rather
/// than taken from KannalaBrandtCamera's defaults (the shipped tip camera's).
inline KannalaBrandtCamera equidistantFisheye() {
  KannalaBrandtCamera camera;
  camera.px = camera.py = 215.7;
  camera.u0 = 320.0;
  camera.v0 = 240.0;
  camera.kb_coefficients = {0.0, 0.0, 0.0, 0.0, 0.0};
  return camera;
}

struct PlantOptions {
  RobotParameters robot = RobotParameters::paperDefault();
  double pressure_cutoff_hz = 0.5;  // tau = 1 / (2 pi f_c)
  double alpha = 1.0;
  double alpha_rate_per_s = 0.0;
  double beta_rad = 0.0;
  double spin_rate_rad_per_s = 0.0;
  Eigen::Vector3d gravity_Base = Eigen::Vector3d::UnitY();  // horizontal base: image down
  double feature_noise = 0.0;  // normalised, per coordinate, per frame
  double imu_noise = 0.0;      // on the unit gravity direction, per axis
  std::uint64_t seed = 1;
  KannalaBrandtCamera camera = equidistantFisheye();
};

class SimulatedVine {
 public:
  explicit SimulatedVine(const PlantOptions& options);

  /// Holds `setpoint_kpa` for dt_s: p -> p_cmd + (p - p_cmd) exp(-dt / tau) (exact).
  void advance(double dt_s, const Pressures& setpoint_kpa);

  void setGrowthRate(double alpha_rate_per_s) { options_.alpha_rate_per_s = alpha_rate_per_s; }
  void setSpinRate(double spin_rate_rad_per_s) {
    options_.spin_rate_rad_per_s = spin_rate_rad_per_s;
  }

  Eigen::Matrix3d R_BaseTip() const;
  Eigen::Matrix3d R_BaseCam() const;
  /// Ground truth: the angle between the optical axis and a far target's direction.
  double offAxisAngleRad(const Eigen::Vector3d& d_Base) const;

  FeatureInput feature(const Eigen::Vector3d& d_Base, int target_id, std::int64_t sequence,
                       std::int64_t frame_utime_us);
  ImuInput imu(std::int64_t sequence, std::int64_t utime_us);
  PressureStateInput pressureState(std::int64_t utime_us) const;
  GrowthInput growth(std::int64_t utime_us) const;

  const Pressures& pressures() const { return pressures_kpa_; }
  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  const KinematicsModel& model() const { return model_; }

 private:
  PlantOptions options_;
  KinematicsModel model_;
  Pressures pressures_kpa_ = Pressures::Zero();
  double alpha_;
  double beta_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// A far target `off_axis_rad` from base +z (the straight robot's optical axis), toward the
/// base azimuth `azimuth_rad`.
Eigen::Vector3d directionOffAxis(double off_axis_rad, double azimuth_rad);

struct LoopOptions {
  double frame_period_s = 1.0 / 30.0;
  int latency_frames = 1;  // the tracker's frame arrives this many frames late
  bool send_imu = true;
  bool send_pressure_state = true;
  bool send_growth = true;
};

/// One row per frame.
struct LoopTrace {
  std::vector<double> t_s;
  std::vector<double> error_rad;  // ground truth, current target
  std::vector<ServoState> state;
  std::vector<Pressures> setpoint_kpa;
  std::vector<double> beta_error_rad;  // estimate - truth (wrapped)
};

/// Runs a servo against the plant at the camera rate: per frame the plant is measured, the
/// servo steps, and the plant advances under the new set-point.
class ClosedLoop {
 public:
  ClosedLoop(SimulatedVine& plant, ServoController& servo, const LoopOptions& options = {});

  /// The tracker knows this target (id -> far direction in the base frame).
  void setTarget(int target_id, const Eigen::Vector3d& d_Base) { targets_[target_id] = d_Base; }
  /// The tracker loses (true) or finds again (false) the target: frames with valid = false.
  void setTargetLost(bool lost) { target_lost_ = lost; }

  /// Every step's (now, inputs) is appended here, for replay (nullptr: off).
  void recordInto(std::vector<std::pair<std::int64_t, ServoInputs>>* sink) { sink_ = sink; }

  /// Runs for duration_s; `command(t_s)` may return an operator command for a frame.
  LoopTrace run(double duration_s,
                const std::function<OperatorCommand(double)>& command = nullptr);

  /// Runs until the servo leaves kCalibrating/kIdle (or max_s). Returns the time taken.
  double runUntilCalibrated(double max_s);

  double now_s() const { return 1e-6 * static_cast<double>(now_us_); }

 private:
  ServoInputs measure();
  double currentTargetError() const;

  SimulatedVine& plant_;
  ServoController& servo_;
  LoopOptions options_;
  std::map<int, Eigen::Vector3d> targets_;
  std::deque<FeatureInput> in_flight_;
  bool target_lost_ = false;
  std::vector<std::pair<std::int64_t, ServoInputs>>* sink_ = nullptr;
  std::int64_t now_us_ = 0;
  std::int64_t sequence_ = 0;
};

/// The time after which the error stays below `threshold` to the end (t_s[0] if always;
/// +infinity if it is still above at the end).
double settlingTime(const LoopTrace& trace, double threshold);

}  // namespace vine::servo::testing
