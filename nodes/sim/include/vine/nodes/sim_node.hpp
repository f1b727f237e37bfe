#pragma once
// The simulator as a process node: valve outputs (VINE_VALVE_OUTPUT) and growth commands
// (VINE_GROWTH_CMD: a rate latches and lifts any hold; a hold stops growth until released) in; sensor pressures (500 Hz), raw IMU in the IMU frame (100 Hz),
// growth state (100 Hz), camera frames (30 Hz) and ground truth out, and the scenario
// operator's designations (VINE_DESIGNATION: KIND_PIXEL at the target's pixel when the camera
// shows it, as a click would; KIND_OBJECT otherwise). It owns all the physics, pneumatics
// included (DESIGN.md section 4).
//
// The operator clicks again. A click is one pixel at one moment: a target designated while
// the last one's glare hides it, or lost and then seen elsewhere, is not where it was clicked
// when the tracker looks for it again. As a person watching the camera would, the operator
// designates the current target once more (a new sequence, its pixel now) whenever the servo
// has reported it lost (STATE_TARGET_LOST or STATE_SEARCHING) for redesignate_after_s and the
// camera shows it (docs/evaluate.md: 5 of 99 generated runs never acquired a second light).
//
// The valve board's own watchdog (docs/valve_board_protocol.md): once valve outputs have
// arrived, none for board_watchdog_ms closes every fill valve and opens every sPAM vent (the
// main tube's valves close), as the board does when its host stops.
//
// Growth stops (a rate 0 on VINE_GROWTH_CMD: the valves' watchdog vent, the servo on target
// loss, `vine op stop`) are not latched for ever: the scenario's operator is told (the stop
// itself) and resumes its growth schedule once the servo is aligned again (VINE_SERVO_STATUS
// enters STATE_ALIGNED after the stop). A growth command with a rate > 0 (`vine op grow`)
// sets that rate instead of the scenario's and also lifts a stop. The servo's KIND_HOLD (while
// it calibrates, Sec. IV-D) stops growth until its KIND_RELEASE or a newer rate (the operator's
// newest word decides).
#include <memory>
#include <optional>

#include "vine/bus/growth_words.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/rate_schedule.hpp"
#include "vine/sim/scenario_operator.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::nodes {

struct SimNodeOptions {
  double frame_rate_hz = 30.0;
  double growth_state_rate_hz = 100.0;
  double truth_rate_hz = 30.0;
  double body_rate_hz = 10.0;  // VINE_SIM_BODY: backbone nodes and contacts (sim_body_t)
  double designation_rate_hz = 1.0;  // the current designation again (same sequence): late starters get it
  bool publish_frames = true;
  bool grey_frames = false;  // one byte per pixel: a third of the bandwidth (multicast)
  double board_watchdog_ms = 100.0;  // the valve board's own watchdog (0: none)
  double redesignate_after_s = 1.0;  // the servo lost the target this long: click it again (0: never)
};

class SimNode {
 public:
  SimNode(const SimNodeOptions& options, const sim::Scenario& scenario, bus::MessageBus& bus);
  /// Advances the simulator to now_us (relative to the scenario's start) and publishes.
  void step(std::int64_t now_us);
  sim::Simulator& simulator() { return simulator_; }
  const sim::ScenarioOperator& scenarioOperator() const { return operator_; }
  std::int64_t framesPublished() const { return frame_sequence_; }
  /// Holds the scenario (start-up calibration, Sec. IV-D): while held the operator does not
  /// act (no growth, no target switches, the first target designated); on release the
  /// scenario's clock starts, so its times (growth start_s, switch_at_s) count from then.
  void holdScenario(bool hold);
  /// A start-up calibration's outcome (VINE_JACOBIAN_CALIBRATION): accepted releases a held
  /// scenario at once; a refusal releases it only if the servo does not try again at once
  /// (calibration.retries_at_once): not calibrating again within kRetryWait_s.
  void onCalibrationResult(bool ok);
  static constexpr double kRetryWait_s = 1.0;
  /// Messages on VINE_VALVE_OUTPUT, VINE_GROWTH_CMD and VINE_SERVO_STATUS dropped (malformed or invalid).
  std::int64_t inputsDropped() const {
    return valves_.counters().dropped() + growth_.counters().dropped() + servo_status_.counters().dropped();
  }
  bool scenarioHeld() const { return hold_scenario_; }
  /// A growth stop is in force (until the servo is aligned again or a rate > 0 arrives).
  bool growthStopped() const { return growth_stopped_; }
  /// The servo holds growth (KIND_HOLD, start-up calibration) until KIND_RELEASE or a rate.
  bool growthHeld() const { return growth_held_; }
  /// The valve board's watchdog has opened the vents (no valve outputs for board_watchdog_ms).
  bool boardWatchdogTripped() const { return board_watchdog_tripped_; }
  std::int64_t growthStops() const { return growth_stops_; }
  std::int64_t growthResumes() const { return growth_resumes_; }
  /// Designations of the current target made again because the servo had lost it.
  std::int64_t redesignations() const { return redesignations_; }

 private:
  void publishSensors(std::int64_t now_us);
  void publishImu();
  void publishFrame(std::int64_t now_us);
  void publishTruth(std::int64_t now_us);
  void publishBody(std::int64_t now_us);
  void publishDesignation(std::int64_t now_us);
  void designateAgainIfLost(std::int64_t now_us);
  void releaseAfterFinalRefusal(std::int64_t now_us);
  void onGrowthCommand(const vine_lcm::growth_command_t& m);
  void onServoStatus(const vine_lcm::servo_status_t& m);
  void boardWatchdog(std::int64_t now_us);

  SimNodeOptions options_;
  sim::Scenario scenario_;
  sim::Simulator simulator_;
  sim::ScenarioOperator operator_;
  bus::MessageBus& bus_;
  RateSchedule frames_, growth_state_, truth_, designation_, body_;
  std::uint64_t last_imu_sequence_ = 0;
  std::int64_t sensor_sequence_ = 0, frame_sequence_ = 0;
  std::int64_t last_designated_ = -2;
  std::int64_t designation_sequence_ = 0;
  std::int64_t start_us_ = -1;
  std::optional<double> growth_override_per_s_;  // a rate > 0 from VINE_GROWTH_CMD
  bool growth_stopped_ = false;                  // a rate 0 from VINE_GROWTH_CMD, until aligned
  bool servo_was_aligned_ = false;
  std::int64_t lost_since_us_ = -1;              // since when (sim time), or since the last click
  std::int64_t redesignations_ = 0;
  std::int64_t growth_stops_ = 0, growth_resumes_ = 0;
  bool valve_output_received_ = false;           // since the last step
  std::int64_t last_valve_output_us_ = -1;
  bool board_watchdog_tripped_ = false;
  bus::GrowthWordFilter growth_words_;            // the servo repeats its words: each applied once
  bool growth_held_ = false;                     // a KIND_HOLD from the servo, not yet released
  bool hold_scenario_ = false;
  std::int64_t refused_at_us_ = -1;  // a refusal while held: release unless a retry starts
  std::int64_t now_us_ = 0;
  std::int8_t servo_state_ = -1;     // the servo's newest VINE_SERVO_STATUS state
  std::vector<sim::ImuSample> imu_buffer_;
  sim::CameraFrame frame_;
  vine_lcm::camera_image_t image_message_;
  bus::Subscription<vine_lcm::valve_output_t> valves_;
  bus::Subscription<vine_lcm::growth_command_t> growth_;
  bus::Subscription<vine_lcm::servo_status_t> servo_status_;
};

}  // namespace vine::nodes
