#include "vine/tools/operator_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <thread>

#include "vine/app/process_loop.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::tools {
namespace {

constexpr int kVentResendMs = 50;

// Publishes one message numbered by its utime; returns it.
template <typename T>
std::int64_t publishNow(bus::MessageBus& bus, const char* channel, T message) {
  message.utime = app::wallClockUtime();
  message.sequence = message.utime;
  bus::publish(bus, channel, message);
  return message.utime;
}

// "grow: --rate must be >= 0 (alpha per second)"
void requireNonNegative(double value, const std::string& option, const std::string& unit) {
  if (!std::isfinite(value)) throw InvalidInput(option + " must be a finite number (" + unit + ")");
  if (value < 0.0) throw InvalidInput(option + " must be >= 0 (" + unit + ")");
}

}  // namespace

void GrowRequest::validate() const {
  requireNonNegative(rate_per_s, "grow: --rate", "alpha per second");
  requireNonNegative(duration_s, "grow: --duration", "s");
  requireNonNegative(when_aligned_s, "grow: --when-aligned", "s");
}

void VentRequest::validate() const {
  if (!std::isfinite(confirm_timeout_ms) || confirm_timeout_ms <= 0.0) {
    throw InvalidInput("vent: --confirm-timeout must be > 0 ms");
  }
}

void ManualRequest::validate() const {
  if (!std::isfinite(heading_rate_x) || !std::isfinite(heading_rate_y)) {
    throw InvalidInput("manual: --heading-rate must be finite numbers");
  }
  requireNonNegative(duration_s, "manual: --duration", "s");
}

template <typename T>
std::int64_t OperatorCommands::send(const char* channel, const T& message, nlohmann::json report) {
  const std::int64_t sequence = publishNow(bus_, channel, message);
  report["channel"] = channel;
  report["utime"] = sequence;
  report_(report);
  return sequence;
}

void OperatorCommands::designatePixel(double u_px, double v_px) {
  vine_lcm::designation_t d{};
  d.kind = vine_lcm::designation_t::KIND_PIXEL;
  d.pixel_uv[0] = u_px;
  d.pixel_uv[1] = v_px;
  send(bus::channels::kDesignation, d, {{"designate", {{"pixel_uv", {u_px, v_px}}}}});
}

void OperatorCommands::designateObject(int target_id) {
  if (target_id < 0) throw InvalidInput("designate: --target-id must be >= 0");
  vine_lcm::designation_t d{};
  d.kind = vine_lcm::designation_t::KIND_OBJECT;
  d.target_id = target_id;
  send(bus::channels::kDesignation, d, {{"designate", {{"target_id", target_id}}}});
}

void OperatorCommands::stopGrowing() {
  vine_lcm::growth_command_t g{};
  send(bus::channels::kGrowthCommand, g, {{"grow", {{"rate_per_s", 0.0}}}});
}

// Resuming growth after a stop (a watchdog vent, the servo's loss of its target): only once
// the servo is aligned again. Waits up to `wait_s` for a VINE_SERVO_STATUS in STATE_ALIGNED,
// printing the states seen; false if none came.
bool OperatorCommands::waitUntilAligned(double wait_s) {
  std::int8_t last_state = -1;
  bool aligned = false;
  bus::Subscription<vine_lcm::servo_status_t> status(bus_, bus::channels::kServoStatus, [&](const vine_lcm::servo_status_t& m) {
    if (m.state != last_state) std::cerr << "vine op grow: servo state " << static_cast<int>(m.state) << std::endl;
    last_state = m.state;
    aligned |= m.state == vine_lcm::servo_status_t::STATE_ALIGNED;
  });
  app::installStopSignals();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!aligned && !app::stopRequested() && std::chrono::steady_clock::now() < end) bus_.dispatchMicros(20'000);
  return aligned;
}

// While growing for `duration_s`: a stop from anyone else (the valves' watchdog, the servo) is
// reported, and ends the wait (growth has stopped; resume with --when-aligned).
bool OperatorCommands::growFor(double duration_s, std::int64_t own_sequence) {
  bool stopped = false;
  bus::Subscription<vine_lcm::growth_command_t> stops(bus_, bus::channels::kGrowthCommand, [&](const vine_lcm::growth_command_t& m) {
    const bool a_stop = m.kind == vine_lcm::growth_command_t::KIND_RATE && m.rate_per_s == 0.0;  // not the servo's hold/release
    if (!a_stop || m.sequence == own_sequence) return;
    std::cerr << "vine op grow: growth stopped by another sender (VINE_GROWTH_CMD rate 0, utime " << m.utime
              << "); resume with `vine op grow --when-aligned S`" << std::endl;
    stopped = true;
  });
  app::installStopSignals();  // Ctrl-C ends the growth early, and still stops it
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  while (!stopped && !app::stopRequested() && std::chrono::steady_clock::now() < end) bus_.dispatchMicros(5'000);
  return !stopped;
}

bool OperatorCommands::grow(const GrowRequest& r) {
  r.validate();
  if (r.when_aligned_s > 0.0 && !waitUntilAligned(r.when_aligned_s)) {
    std::cerr << "vine op grow: the servo was not aligned within " << r.when_aligned_s << " s: growth not resumed" << std::endl;
    return false;
  }
  vine_lcm::growth_command_t g{};
  g.rate_per_s = r.rate_per_s;
  const std::int64_t sequence = send(bus::channels::kGrowthCommand, g, {{"grow", {{"rate_per_s", r.rate_per_s}}}});
  if (r.duration_s <= 0.0) return true;
  const bool completed = growFor(r.duration_s, sequence);
  stopGrowing();
  return completed;
}

bool OperatorCommands::vent(const VentRequest& request) {
  request.validate();
  const bool reset = request.reset;
  const double confirm_timeout_ms = request.confirm_timeout_ms;
  std::int64_t first_sent_utime = 0;
  std::optional<std::int64_t> confirmed_utime;
  bus::Subscription<vine_lcm::pressure_state_t> states(bus_, bus::channels::kPressureState, [&](const vine_lcm::pressure_state_t& s) {
    const bool emergency = s.watchdog == vine_lcm::pressure_state_t::WATCHDOG_EMERGENCY;
    if (!confirmed_utime && first_sent_utime > 0 && s.utime >= first_sent_utime && emergency != reset) {
      confirmed_utime = app::wallClockUtime();
    }
  });
  vine_lcm::emergency_vent_t v{};
  v.reset = reset;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::microseconds(static_cast<std::int64_t>(confirm_timeout_ms * 1e3));
  int sent = 0;
  auto next_send = start;
  while (!confirmed_utime && Clock::now() < deadline) {
    if (Clock::now() >= next_send) {
      const std::int64_t utime = publishNow(bus_, bus::channels::kEmergencyVent, v);
      if (sent++ == 0) first_sent_utime = utime;
      next_send += std::chrono::milliseconds(kVentResendMs);
    }
    const auto wait = std::min(next_send, deadline) - Clock::now();
    bus_.dispatchMicros(std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::microseconds>(wait).count()));
  }
  nlohmann::json report = {{"vent", {{"reset", reset}}}, {"channel", bus::channels::kEmergencyVent},
                           {"utime", first_sent_utime}, {"sent", sent}, {"confirmed", confirmed_utime.has_value()}};
  if (confirmed_utime) report["confirmed_after_ms"] = (*confirmed_utime - first_sent_utime) * 1e-3;
  report_(report);
  if (!confirmed_utime) {
    std::cerr << "vine op vent: NOT confirmed: no VINE_PRESSURE_STATE showed the " << (reset ? "reset" : "vent")
              << " within " << confirm_timeout_ms << " ms (" << sent << " sent). Is vine-valves running, on this "
              << "--lcm-url, with this bus key?" << std::endl;
  }
  return confirmed_utime.has_value();
}

void OperatorCommands::manual(const ManualRequest& request) {
  request.validate();
  const bool enable = request.enable;
  const double duration_s = request.duration_s;
  vine_lcm::manual_command_t m{};
  m.enable = enable;
  m.heading_rate_xy[0] = enable ? request.heading_rate_x : 0.0;
  m.heading_rate_xy[1] = enable ? request.heading_rate_y : 0.0;
  const nlohmann::json report = {{"manual", {{"enable", m.enable}, {"heading_rate_xy", m.heading_rate_xy}}}};
  send(bus::channels::kManual, m, report);
  if (!enable || duration_s <= 0.0) return;
  app::installStopSignals();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  while (!app::stopRequested() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    send(bus::channels::kManual, m, report);
  }
}

void OperatorCommands::servoCommand(std::int8_t command, const std::string& name) {
  vine_lcm::operator_command_t c{};
  c.command = command;
  send(bus::channels::kOperator, c, {{"servo", name}});
}

}  // namespace vine::tools
