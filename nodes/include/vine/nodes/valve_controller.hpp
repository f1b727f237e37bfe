#pragma once
// The pressure controller (paper Sec. II/IV: valves hold the sPAM set-points the servo
// makes): per-sPAM PI loops at 500 Hz and main-tube regulation, with the safety the whole
// system relies on (DESIGN.md section 4):
//   - every set-point is clamped to its limits (sPAMs [0, max_pressure_kpa], main tube
//     [0, main_tube_max_kpa]) and the clamp is flagged; a non-finite command is dropped and
//     counted and does not feed the watchdog;
//   - a fill valve never opens while its pressure is at or above its limit, and a pressure
//     above limit + overpressure_margin_kpa vents that valve;
//   - watchdog: no valid command for hold_after_ms holds the last set-points; for
//     vent_after_ms vents the sPAMs and stops growth (main tube to main_tube_safe_kpa, below
//     the eversion threshold, and a zero growth command);
//   - the emergency vent acts at once and stays until a reset message;
//   - no sensor reading for sensor_timeout_ms, or a valve link that takes no output
//     (ValveBackend::linkStalled), vents the sPAMs and closes the main tube.
// Stepped by step(now_us); time comes in, no clock inside.
#include <cstdint>
#include <memory>
#include <optional>

#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/rate_schedule.hpp"
#include "vine/nodes/valve_backend.hpp"
#include "vine/robot_parameters.hpp"

namespace vine::nodes {

struct PiGains {
  double kp_per_kpa = 0.4;     // valve drive per kPa of error
  double ki_per_kpa_s = 0.8;   // valve drive per kPa*s of integrated error
  // An integral that opposes an error larger than this is dropped: a set-point that moved
  // faster than the chamber could follow (venting near ambient is slow) and then reversed
  // must not be fought by the integral it wound up (noise-sized errors keep it).
  double integral_reset_kpa = 0.1;
};

struct ValveControllerOptions {
  double loop_rate_hz = 500.0;
  double state_rate_hz = 100.0;
  double hold_after_ms = 250.0;      // watchdog: hold the last set-points
  double vent_after_ms = 1000.0;     // watchdog: vent the sPAMs, stop growth
  double sensor_timeout_ms = 50.0;   // no reading for this long: fault, vent sPAMs
  double overpressure_margin_kpa = 1.0;
  double main_tube_safe_kpa = 5.0;   // after the vent timeout: below eversion (6.9 kPa)
  PiGains spam_gains;
  PiGains main_tube_gains;
  RobotLimits limits;                // from the robot file

  /// Throws vine::InvalidInput naming the field.
  void validate() const;
};

enum class WatchdogState : std::int8_t { kOk = 0, kHolding = 1, kVented = 2, kEmergency = 3 };

struct ValveControllerState {
  std::array<double, 3> setpoint_spam_kpa{};
  double setpoint_main_tube_kpa = 0.0;
  std::optional<PressureReading> reading;
  ValveDrive drive;
  WatchdogState watchdog = WatchdogState::kVented;  // vented until the first valid command
  std::int32_t faults = 0;                          // pressure_state_t::FAULT_* bits
  std::int64_t last_command_sequence = -1;
  std::int64_t last_command_utime = 0;
  std::int64_t commands_accepted = 0;
  std::int64_t commands_dropped = 0;    // non-finite / malformed (bus counters included)
  std::int64_t commands_clamped = 0;
  std::int64_t duplicate_commands = 0;  // same sequence again: ignored
};

class ValveController {
 public:
  ValveController(const ValveControllerOptions& options, bus::MessageBus& bus,
                  ValveBackend& backend);

  /// One control period: apply received commands, watchdog, PI, write valves, maybe
  /// publish VINE_PRESSURE_STATE.
  void step(std::int64_t now_us);

  const ValveControllerState& state() const { return state_; }
  const ValveControllerOptions& options() const { return options_; }
  /// Messages dropped on every input: commands, emergency vents, sensor readings (backend).
  std::int64_t inputsDropped() const;

 private:
  void acceptCommand(const vine_lcm::pressure_command_t& command, std::int64_t now_us);
  void updateWatchdog(std::int64_t now_us);
  double regulate(int channel, double setpoint_kpa, double measured_kpa, double limit_kpa,
                  const PiGains& gains, double dt_s);
  void publishState(std::int64_t now_us);
  void stopGrowth(std::int64_t now_us);

  ValveControllerOptions options_;
  bus::MessageBus& bus_;
  ValveBackend& backend_;
  ValveControllerState state_;
  std::optional<vine_lcm::pressure_command_t> pending_command_;
  bool pending_emergency_ = false;
  bool pending_reset_ = false;
  std::array<double, 4> integral_{};  // PI integrators: sPAMs 0..2, main tube 3
  std::int64_t last_step_utime_ = -1;
  RateSchedule state_schedule_;
  std::int64_t last_valid_command_receipt_utime_ = -1;
  std::int64_t growth_stop_sequence_ = 0;
  bool growth_stopped_ = false;
  bus::Subscription<vine_lcm::pressure_command_t> commands_;
  bus::Subscription<vine_lcm::emergency_vent_t> emergency_;
};

}  // namespace vine::nodes
