#include "vine/nodes/valve_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/config_error.hpp"

namespace vine::nodes {
namespace {

using vine_lcm::pressure_state_t;

void requirePositive(double value, const std::string& field) {
  if (!std::isfinite(value) || value <= 0.0) throw ConfigError(field, "must be finite and > 0");
}

// Clamps `value` into [low, high]; returns whether it had to.
bool clampInto(double& value, double low, double high) {
  const double clamped = std::clamp(value, low, high);
  const bool changed = clamped != value;
  value = clamped;
  return changed;
}

}  // namespace

void ValveControllerOptions::validate() const {
  requirePositive(loop_rate_hz, "loop_rate_hz");
  requirePositive(state_rate_hz, "state_rate_hz");
  requirePositive(hold_after_ms, "watchdog.hold_after_ms");
  requirePositive(vent_after_ms, "watchdog.vent_after_ms");
  if (vent_after_ms <= hold_after_ms) throw ConfigError("watchdog.vent_after_ms", "must be > watchdog.hold_after_ms");
  requirePositive(sensor_timeout_ms, "sensor_timeout_ms");
  requirePositive(overpressure_margin_kpa, "overpressure_margin_kpa");
  requirePositive(spam_gains.kp_per_kpa, "spam_gains.kp_per_kpa");
  requirePositive(main_tube_gains.kp_per_kpa, "main_tube_gains.kp_per_kpa");
  if (!(spam_gains.ki_per_kpa_s >= 0.0)) throw ConfigError("spam_gains.ki_per_kpa_s", "must be >= 0");
  if (!(main_tube_gains.ki_per_kpa_s >= 0.0)) throw ConfigError("main_tube_gains.ki_per_kpa_s", "must be >= 0");
  requirePositive(spam_gains.integral_reset_kpa, "spam_gains.integral_reset_kpa");
  requirePositive(main_tube_gains.integral_reset_kpa, "main_tube_gains.integral_reset_kpa");
  if (!(main_tube_safe_kpa >= 0.0) || main_tube_safe_kpa >= limits.main_tube_min_kpa) {
    throw ConfigError("main_tube_safe_kpa", "must be in [0, limits.main_tube_min_kpa) (no growth)");
  }
  RobotParameters robot = RobotParameters::paperDefault();
  robot.limits = limits;
  robot.validate();
}

ValveController::ValveController(const ValveControllerOptions& options, bus::MessageBus& bus,
                                 ValveBackend& backend)
    : options_(options),
      bus_(bus),
      backend_(backend),
      state_schedule_(options.state_rate_hz),
      commands_(bus, bus::channels::kPressureCommand,
                [this](const vine_lcm::pressure_command_t& c) { pending_command_ = c; }),
      emergency_(bus, bus::channels::kEmergencyVent, [this](const vine_lcm::emergency_vent_t& e) {
        (e.reset ? pending_reset_ : pending_emergency_) = true;
      }) {
  options_.validate();
}

void ValveController::acceptCommand(const vine_lcm::pressure_command_t& command,
                                    std::int64_t now_us) {
  if (command.sequence == state_.last_command_sequence) {
    ++state_.duplicate_commands;  // a repeat feeds no watchdog
    return;
  }
  const RobotLimits& lim = options_.limits;
  std::array<double, 3> spam{};
  bool clamped = false;
  for (int i = 0; i < 3; ++i) {
    spam[i] = command.spam_pressure_kpa[i];
    clamped |= clampInto(spam[i], 0.0, lim.max_pressure_kpa);
  }
  double main_tube = command.main_tube_pressure_kpa;
  clamped |= clampInto(main_tube, 0.0, lim.main_tube_max_kpa);
  if (clamped) {
    ++state_.commands_clamped;
    state_.faults |= pressure_state_t::FAULT_CLAMPED;
  } else {
    state_.faults &= ~pressure_state_t::FAULT_CLAMPED;
  }
  ++state_.commands_accepted;
  state_.last_command_sequence = command.sequence;
  state_.last_command_utime = command.utime;
  last_valid_command_receipt_utime_ = now_us;
  if (state_.watchdog == WatchdogState::kEmergency) return;  // only a reset leaves it
  state_.setpoint_spam_kpa = spam;
  state_.setpoint_main_tube_kpa = main_tube;
  state_.watchdog = WatchdogState::kOk;
  growth_stopped_ = false;
}

void ValveController::stopGrowth(std::int64_t now_us) {
  state_.setpoint_spam_kpa = {0.0, 0.0, 0.0};
  state_.setpoint_main_tube_kpa = std::min(state_.setpoint_main_tube_kpa, options_.main_tube_safe_kpa);
  if (growth_stopped_) return;
  growth_stopped_ = true;
  vine_lcm::growth_command_t stop{};  // kind: KIND_RATE (a stop)
  stop.utime = now_us;
  stop.sequence = ++growth_stop_sequence_;
  stop.rate_per_s = 0.0;
  bus::publish(bus_, bus::channels::kGrowthCommand, stop);
}

void ValveController::updateWatchdog(std::int64_t now_us) {
  if (pending_emergency_) {
    pending_emergency_ = false;
    state_.watchdog = WatchdogState::kEmergency;
  }
  if (pending_reset_) {
    pending_reset_ = false;
    if (state_.watchdog == WatchdogState::kEmergency) state_.watchdog = WatchdogState::kVented;
  }
  if (state_.watchdog == WatchdogState::kEmergency) return stopGrowth(now_us);
  if (last_valid_command_receipt_utime_ < 0) {  // never commanded: vented, nothing to stop
    state_.setpoint_spam_kpa = {0.0, 0.0, 0.0};
    state_.setpoint_main_tube_kpa = 0.0;
    return;
  }
  const double silent_ms = (now_us - last_valid_command_receipt_utime_) * 1e-3;
  if (silent_ms > options_.vent_after_ms) {
    state_.watchdog = WatchdogState::kVented;
    stopGrowth(now_us);
  } else if (silent_ms > options_.hold_after_ms) {
    state_.watchdog = WatchdogState::kHolding;  // keep regulating the last set-points
  }
}

double ValveController::regulate(int channel, double setpoint_kpa, double measured_kpa,
                                 double limit_kpa, const PiGains& gains, double dt_s) {
  if (measured_kpa > limit_kpa + options_.overpressure_margin_kpa) {
    state_.faults |= pressure_state_t::FAULT_OVERPRESSURE;
    integral_[channel] = 0.0;
    return -1.0;  // vent now
  }
  const double error_kpa = setpoint_kpa - measured_kpa;
  if (std::abs(error_kpa) > gains.integral_reset_kpa && integral_[channel] * error_kpa < 0.0) integral_[channel] = 0.0;
  const double unsaturated = gains.kp_per_kpa * error_kpa + gains.ki_per_kpa_s * integral_[channel];
  // Conditional integration (anti-windup): integrate only while the drive is not saturated
  // in the direction the error pushes.
  if (std::abs(unsaturated) < 1.0 || unsaturated * error_kpa < 0.0) integral_[channel] += error_kpa * dt_s;
  double drive = std::clamp(unsaturated, -1.0, 1.0);
  if (setpoint_kpa <= 0.0) drive = -1.0;                      // vented: hold the vent open
  if (measured_kpa >= limit_kpa) drive = std::min(drive, 0.0);  // never fill at the limit
  return drive;
}

void ValveController::step(std::int64_t now_us) {
  const double dt_s = last_step_utime_ < 0 ? 1.0 / options_.loop_rate_hz
                                           : std::max(0.0, (now_us - last_step_utime_) * 1e-6);
  last_step_utime_ = now_us;
  if (pending_command_) {
    acceptCommand(*pending_command_, now_us);
    pending_command_.reset();
  }
  updateWatchdog(now_us);
  backend_.poll(now_us);
  state_.reading = backend_.latestReading();
  state_.faults &= ~(pressure_state_t::FAULT_SENSOR_STALE | pressure_state_t::FAULT_OVERPRESSURE |
                     pressure_state_t::FAULT_LINK_STALLED);
  const bool stale = !state_.reading ||
                     (now_us - state_.reading->utime) * 1e-3 > options_.sensor_timeout_ms;
  if (backend_.linkStalled()) state_.faults |= pressure_state_t::FAULT_LINK_STALLED;
  if (stale || backend_.linkStalled()) {
    if (stale) state_.faults |= pressure_state_t::FAULT_SENSOR_STALE;
    state_.drive = ValveDrive{{-1.0, -1.0, -1.0}, 0.0};  // blind: vent sPAMs, main tube closed
    integral_.fill(0.0);
  } else {
    const RobotLimits& lim = options_.limits;
    for (int i = 0; i < 3; ++i) {
      state_.drive.spam[i] = regulate(i, state_.setpoint_spam_kpa[i], state_.reading->spam_kpa[i],
                                      lim.max_pressure_kpa, options_.spam_gains, dt_s);
    }
    state_.drive.main_tube = regulate(3, state_.setpoint_main_tube_kpa, state_.reading->main_tube_kpa,
                                      lim.main_tube_max_kpa, options_.main_tube_gains, dt_s);
  }
  backend_.write(state_.drive, now_us);
  if (state_schedule_.due(now_us)) publishState(now_us);
}

std::int64_t ValveController::inputsDropped() const {
  return commands_.counters().dropped() + emergency_.counters().dropped() + backend_.droppedReadings();
}

void ValveController::publishState(std::int64_t now_us) {
  state_.commands_dropped = commands_.counters().dropped();
  pressure_state_t m;
  m.utime = now_us;
  for (int i = 0; i < 3; ++i) {
    m.measured_spam_pressure_kpa[i] = state_.reading ? state_.reading->spam_kpa[i] : 0.0;
    m.setpoint_spam_pressure_kpa[i] = state_.setpoint_spam_kpa[i];
  }
  m.measured_main_tube_pressure_kpa = state_.reading ? state_.reading->main_tube_kpa : 0.0;
  m.setpoint_main_tube_pressure_kpa = state_.setpoint_main_tube_kpa;
  m.last_command_sequence = state_.last_command_sequence;
  m.last_command_utime = state_.last_command_utime;
  m.watchdog = static_cast<std::int8_t>(state_.watchdog);
  m.faults = state_.faults;
  m.commands_accepted = state_.commands_accepted;
  m.commands_dropped = state_.commands_dropped;
  m.commands_clamped = state_.commands_clamped;
  bus::publish(bus_, bus::channels::kPressureState, m);
}

}  // namespace vine::nodes
