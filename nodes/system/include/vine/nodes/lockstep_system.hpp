#pragma once
// The whole system in one process over the in-memory bus on a simulated clock: the same
// node classes as the separate processes (simulator, valve controller with its sim backend,
// IMU with its sim source, tracker, servo), stepped in a fixed order every 1 ms tick,
// deterministic and faster than real time. Every message is recorded (channel, time, bytes)
// for the LCM log and the summary.
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vine/bus/lossy_bus.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/visp/feature_tracker.hpp"
#include "vine/sim/scenario.hpp"
#include "vine/sim/scenario_operator.hpp"
#include "vine/sim/simulator.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::nodes {

struct RecordedMessage {
  std::int64_t utime;
  std::string channel;
  std::vector<std::uint8_t> bytes;
};

struct TargetOutcome {
  std::string name;
  bool reached = false;
  double time_s = -1.0;            // first time the true tip came within reach_radius_m [s of scenario time]
  double closest_approach_m = 1e9;
};

struct RunSummary {
  std::vector<TargetOutcome> targets;
  double final_angular_error_deg = 0.0;
  double final_pixel_error_px = 0.0;
  double max_pressure_kpa = 0.0;   // largest sPAM set-point the valve controller accepted
  bool calibration_ok = false;
  std::string calibration_failure;  // the last refusal's sentence (JacobianCalibrator::failureSentence), if any
  int calibration_attempts = 0;     // start-up, retries after growth, recalibrations
  servo::ImageJacobian calibrated_jacobian = servo::ImageJacobian::Zero();
  std::map<std::string, std::int64_t> messages_per_channel;
  std::map<std::string, std::int64_t> drops_per_channel;
  std::map<std::string, bus::ChannelLoss> bus_loss_per_channel;  // what LockstepOptions::loss dropped and delayed
  double calibration_s = 0.0;      // the start-up phase before the scenario's duration
  double simulated_s = 0.0;
  double wall_s = 0.0;
  bool allReached() const;
};

struct LockstepOptions {
  servo::ServoOptions servo;
  double main_tube_kpa = 10.0;
  std::int64_t tick_us = 1000;
  std::int64_t servo_period_us = 1000;  // the servo steps every this often (a multiple of tick_us)
  bool record = true;                 // keep every message for the log
  bool record_images = false;         // camera frames too (about 0.9 MB each)
  std::int64_t start_utime = 1'000'000;
  /// Sec. IV-D: calibrate the image Jacobian at start-up with growth held, then run the
  /// scenario's duration. 0 disables the phase (the servo calibrates inside the scenario).
  double max_calibration_s = 90.0;
  /// The tracker for coloured-marker targets (lights get the dot tracker, points of the
  /// scene the template tracker).
  visp::TrackerKind marker_tracker = visp::TrackerKind::kColour;
  /// A lossy bus between every node (bus/lossy_bus.hpp); the log records what was delivered.
  bus::LossOptions loss;
  /// Every feature reaches the servo this long after the tracker published it, as over the
  /// processes' loop (frame to command); negative: servo.gains.loop_delay_s (the measured
  /// delay the gains are chosen for), 0: none.
  std::int64_t feature_delay_us = -1;
};

class LockstepSystem {
 public:
  LockstepSystem(const sim::Scenario& scenario, const LockstepOptions& options);
  ~LockstepSystem();
  /// Runs the scenario's duration; `on_tick(now_us)` after each tick (may be empty).
  RunSummary run(const std::function<void(std::int64_t)>& on_tick = {});
  const std::vector<RecordedMessage>& recorded() const { return recorded_; }
  bus::MessageBus& bus();
  /// The simulated world (ground truth: the backbone, targets) and the scenario's operator.
  sim::Simulator& simulator();
  const sim::Simulator& simulator() const;
  const sim::ScenarioOperator& scenarioOperator() const;

 private:
  struct Nodes;
  struct DelayedFeature {
    std::int64_t due_us;
    vine_lcm::image_feature_t feature;
  };
  void deliverDelayedFeatures();
  void trackTargets(RunSummary& summary);
  void finishSummary(RunSummary& summary);
  sim::Scenario scenario_;
  LockstepOptions options_;
  std::unique_ptr<Nodes> nodes_;
  std::vector<RecordedMessage> recorded_;
  std::map<std::string, std::int64_t> message_counts_;
  std::int64_t feature_delay_us_ = 0;
  std::deque<DelayedFeature> features_in_flight_;
  std::int64_t now_us_ = 0;
};

/// Writes recorded messages as an LCM event log (readable by lcm-logplayer, lcm.EventLog).
void writeLcmLog(const std::vector<RecordedMessage>& messages, const std::string& path);

}  // namespace vine::nodes
