// `vine op`: the operator's commands to a running robot over LCM (--lcm-url, else
// $LCM_DEFAULT_URL, else LCM's default): designate a target, grow and stop growing, the
// emergency vent, pause and resume the servo, steer it by hand. Each is signed with the bus
// key (--key-file, else $VINE_KEY_FILE; docs/security.md), publishes on its channel
// (docs/channels.md, docs/system.md) and prints what it sent as JSON. The vent repeats until
// VINE_PRESSURE_STATE shows it (exit 1 if not within --confirm-timeout). `vine key new FILE`
// makes a bus key.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "cli_support.hpp"
#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::cli {
namespace {

struct OpOptions {
  std::string lcm_url;
  std::string key_file;
  std::string pixel;
  int target_id = -1;
  double rate_per_s = 0.0;
  double duration_s = 0.0;
  double when_aligned_s = 0.0;  // grow: wait up to this long for the servo to be aligned (0: do not wait)
  bool reset = false;
  double confirm_timeout_ms = 500.0;
  std::string heading_rate;  // manual: "X,Y"
  bool manual_off = false;
};

// The operator's bus for one command: LCM, signing with the bus key if one is configured.
std::unique_ptr<app::ProcessBus> operatorBus(const OpOptions& o) {
  return std::make_unique<app::ProcessBus>(o.lcm_url, app::resolveKeyFile(o.key_file, ""));
}

// Publishes one message; operator tools number by utime.
template <typename T>
std::int64_t publishNow(bus::MessageBus& bus, const char* channel, T message) {
  message.utime = app::wallClockUtime();
  message.sequence = message.utime;
  bus::publish(bus, channel, message);
  return message.utime;
}

// Publishes and reports it; returns the sequence sent.
template <typename T>
std::int64_t send(bus::MessageBus& bus, const char* channel, const T& message, nlohmann::json report) {
  const std::int64_t sequence = publishNow(bus, channel, message);
  report["channel"] = channel;
  report["utime"] = sequence;
  printJson(report);
  return sequence;
}

template <typename T>
void sendOnce(const OpOptions& o, const char* channel, const T& message, const nlohmann::json& report) {
  const auto bus = operatorBus(o);
  send(bus->bus(), channel, message, report);
}

void designate(const OpOptions& o) {
  if (o.pixel.empty() == (o.target_id < 0)) throw InvalidInput("designate: give exactly one of --pixel U,V and --target-id N");
  vine_lcm::designation_t d{};
  if (!o.pixel.empty()) {
    const std::vector<double> uv = parseNumberList(o.pixel, "--pixel", {"u", "v"}, "a pixel U,V");
    d.kind = vine_lcm::designation_t::KIND_PIXEL;
    d.pixel_uv[0] = uv[0];
    d.pixel_uv[1] = uv[1];
    sendOnce(o, bus::channels::kDesignation, d, {{"designate", {{"pixel_uv", uv}}}});
  } else {
    d.kind = vine_lcm::designation_t::KIND_OBJECT;
    d.target_id = o.target_id;
    sendOnce(o, bus::channels::kDesignation, d, {{"designate", {{"target_id", o.target_id}}}});
  }
}

std::int64_t growAt(bus::MessageBus& bus, double rate_per_s) {
  vine_lcm::growth_command_t g{};
  g.rate_per_s = rate_per_s;
  return send(bus, bus::channels::kGrowthCommand, g, {{"grow", {{"rate_per_s", rate_per_s}}}});
}

// Resuming growth after a stop (a watchdog vent, the servo's loss of its target): only once
// the servo is aligned again. Waits up to `wait_s` for a VINE_SERVO_STATUS in STATE_ALIGNED,
// printing the states seen; false if none came.
bool waitUntilAligned(bus::MessageBus& bus, double wait_s) {
  std::int8_t last_state = -1;
  bool aligned = false;
  bus::Subscription<vine_lcm::servo_status_t> status(bus, bus::channels::kServoStatus, [&](const vine_lcm::servo_status_t& m) {
    if (m.state != last_state) std::cerr << "vine op grow: servo state " << static_cast<int>(m.state) << std::endl;
    last_state = m.state;
    aligned |= m.state == vine_lcm::servo_status_t::STATE_ALIGNED;
  });
  app::installStopSignals();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!aligned && !app::stopRequested() && std::chrono::steady_clock::now() < end) bus.dispatchMicros(20'000);
  return aligned;
}

// While growing for --duration: a stop from anyone else (the valves' watchdog, the servo) is
// reported, and ends the wait (growth has stopped; resume with --when-aligned).
bool growFor(bus::MessageBus& bus, double duration_s, std::int64_t own_sequence) {
  bool stopped = false;
  bus::Subscription<vine_lcm::growth_command_t> stops(bus, bus::channels::kGrowthCommand, [&](const vine_lcm::growth_command_t& m) {
    const bool a_stop = m.kind == vine_lcm::growth_command_t::KIND_RATE && m.rate_per_s == 0.0;  // not the servo's hold/release
    if (!a_stop || m.sequence == own_sequence) return;
    std::cerr << "vine op grow: growth stopped by another sender (VINE_GROWTH_CMD rate 0, utime " << m.utime
              << "); resume with `vine op grow --when-aligned S`" << std::endl;
    stopped = true;
  });
  app::installStopSignals();  // Ctrl-C ends the growth early, and still stops it
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  while (!stopped && !app::stopRequested() && std::chrono::steady_clock::now() < end) bus.dispatchMicros(5'000);
  return !stopped;
}

void stop(const OpOptions& o) { growAt(operatorBus(o)->bus(), 0.0); }

void grow(const OpOptions& o) {
  if (!std::isfinite(o.rate_per_s)) throw InvalidInput("grow: --rate must be a finite number (alpha per second)");
  if (o.rate_per_s < 0.0) throw InvalidInput("grow: --rate must be >= 0 (alpha per second)");
  if (!std::isfinite(o.duration_s)) throw InvalidInput("grow: --duration must be a finite number (s)");
  if (o.duration_s < 0.0) throw InvalidInput("grow: --duration must be >= 0 s");
  if (!std::isfinite(o.when_aligned_s) || o.when_aligned_s < 0.0) throw InvalidInput("grow: --when-aligned must be >= 0 s");
  const auto process_bus = operatorBus(o);
  bus::MessageBus& bus = process_bus->bus();
  if (o.when_aligned_s > 0.0 && !waitUntilAligned(bus, o.when_aligned_s)) {
    std::cerr << "vine op grow: the servo was not aligned within " << o.when_aligned_s << " s: growth not resumed" << std::endl;
    throw CheckFailed();
  }
  const std::int64_t sequence = growAt(bus, o.rate_per_s);
  if (o.duration_s <= 0.0) return;
  const bool completed = growFor(bus, o.duration_s, sequence);
  growAt(bus, 0.0);
  if (!completed) throw CheckFailed();
}

// The emergency vent, confirmed: sent every kVentResendMs until a VINE_PRESSURE_STATE made
// after the first send shows it (the watchdog in EMERGENCY; after --reset, out of it), or
// --confirm-timeout passes (exit 1: the operator must act otherwise, e.g. cut the supply).
constexpr int kVentResendMs = 50;

void vent(const OpOptions& o) {
  if (!std::isfinite(o.confirm_timeout_ms) || o.confirm_timeout_ms <= 0.0) {
    throw InvalidInput("vent: --confirm-timeout must be > 0 ms");
  }
  const auto process_bus = operatorBus(o);
  bus::MessageBus& bus = process_bus->bus();
  std::int64_t first_sent_utime = 0;
  std::optional<std::int64_t> confirmed_utime;
  bus::Subscription<vine_lcm::pressure_state_t> states(bus, bus::channels::kPressureState, [&](const vine_lcm::pressure_state_t& s) {
    const bool emergency = s.watchdog == vine_lcm::pressure_state_t::WATCHDOG_EMERGENCY;
    if (!confirmed_utime && first_sent_utime > 0 && s.utime >= first_sent_utime && emergency != o.reset) {
      confirmed_utime = app::wallClockUtime();
    }
  });
  vine_lcm::emergency_vent_t v{};
  v.reset = o.reset;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::microseconds(static_cast<std::int64_t>(o.confirm_timeout_ms * 1e3));
  int sent = 0;
  auto next_send = start;
  while (!confirmed_utime && Clock::now() < deadline) {
    if (Clock::now() >= next_send) {
      const std::int64_t utime = publishNow(bus, bus::channels::kEmergencyVent, v);
      if (sent++ == 0) first_sent_utime = utime;
      next_send += std::chrono::milliseconds(kVentResendMs);
    }
    const auto wait = std::min(next_send, deadline) - Clock::now();
    bus.dispatchMicros(std::max<std::int64_t>(0, std::chrono::duration_cast<std::chrono::microseconds>(wait).count()));
  }
  nlohmann::json report = {{"vent", {{"reset", o.reset}}}, {"channel", bus::channels::kEmergencyVent},
                           {"utime", first_sent_utime}, {"sent", sent}, {"confirmed", confirmed_utime.has_value()}};
  if (confirmed_utime) report["confirmed_after_ms"] = (*confirmed_utime - first_sent_utime) * 1e-3;
  printJson(report);
  if (!confirmed_utime) {
    std::cerr << "vine op vent: NOT confirmed: no VINE_PRESSURE_STATE showed the " << (o.reset ? "reset" : "vent")
              << " within " << o.confirm_timeout_ms << " ms (" << sent << " sent). Is vine-valves running, on this "
              << "--lcm-url, with this bus key?" << std::endl;
    throw CheckFailed();
  }
}

// Manual steering (VINE_MANUAL). The servo counts a heading rate older than its
// manual_timeout_s (0.5 s) as zero, so a held rate is repeated at 20 Hz for --duration.
void manual(const OpOptions& o) {
  if (o.manual_off == !o.heading_rate.empty()) throw InvalidInput("manual: give exactly one of --heading-rate X,Y and --off");
  if (!std::isfinite(o.duration_s) || o.duration_s < 0.0) throw InvalidInput("manual: --duration must be >= 0 s");
  vine_lcm::manual_command_t m{};
  m.enable = !o.manual_off;
  if (m.enable) {
    const std::vector<double> xy = parseNumberList(o.heading_rate, "--heading-rate", {"x", "y"}, "a heading rate X,Y [1/s]");
    m.heading_rate_xy[0] = xy[0];
    m.heading_rate_xy[1] = xy[1];
  }
  const nlohmann::json report = {{"manual", {{"enable", m.enable}, {"heading_rate_xy", m.heading_rate_xy}}}};
  const auto bus = operatorBus(o);
  send(bus->bus(), bus::channels::kManual, m, report);
  if (!m.enable || o.duration_s <= 0.0) return;
  app::installStopSignals();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
  while (!app::stopRequested() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    send(bus->bus(), bus::channels::kManual, m, report);
  }
}

void servoCommand(const OpOptions& o, std::int8_t command, const char* name) {
  vine_lcm::operator_command_t c{};
  c.command = command;
  sendOnce(o, bus::channels::kOperator, c, {{"servo", name}});
}

CLI::App* addOp(CLI::App* op, const std::shared_ptr<OpOptions>& o, const std::string& name, const std::string& help) {
  CLI::App* sub = op->add_subcommand(name, help);
  sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  sub->add_option("--key-file", o->key_file, "Bus key file to sign with (default: $VINE_KEY_FILE; 'none': unsigned; "
                                             "docs/security.md)");
  return sub;
}

}  // namespace

void addOperatorCommands(CLI::App& app) {
  auto o = std::make_shared<OpOptions>();
  CLI::App* op = app.add_subcommand("op", "Operator commands to a running robot over LCM (designate, grow, stop, vent, "
                                          "pause, resume, next, recalibrate, manual)");
  op->require_subcommand(1);
  CLI::App* d = addOp(op, o, "designate", "Designate the target: a pixel in the tip camera or a tracked object id (VINE_DESIGNATION)");
  CLI::Option* pixel = d->add_option("--pixel", o->pixel, "Fisheye pixel U,V");
  d->add_option("--target-id", o->target_id, "Tracked object id (>= 0)")->check(CLI::NonNegativeNumber)->excludes(pixel);
  d->callback([o] { designate(*o); });
  CLI::App* g = addOp(op, o, "grow", "Grow at a rate (VINE_GROWTH_CMD); with --duration, stop after that long");
  g->add_option("--rate", o->rate_per_s, "d alpha / dt [1/s] (>= 0)")->required();
  g->add_option("--duration", o->duration_s, "Stop growing after this many seconds (0: keep growing); a stop by "
                                             "anyone else meanwhile is reported (exit 1)")->capture_default_str();
  g->add_option("--when-aligned", o->when_aligned_s, "Resuming after a stop: first wait up to this many seconds for the "
                                                    "servo to be aligned (VINE_SERVO_STATUS), else exit 1 and send nothing")
      ->capture_default_str();
  g->callback([o] { grow(*o); });
  addOp(op, o, "stop", "Stop growing (a zero growth rate on VINE_GROWTH_CMD)")->callback([o] { stop(*o); });
  CLI::App* v = addOp(op, o, "vent", "Emergency vent (VINE_EMERGENCY_VENT): the valve controller vents at once and stays "
                                     "vented until --reset. Repeated until VINE_PRESSURE_STATE shows it; exit 1 if not "
                                     "confirmed within --confirm-timeout");
  v->add_flag("--reset", o->reset, "Leave the emergency state (the watchdog then waits for commands)");
  v->add_option("--confirm-timeout", o->confirm_timeout_ms, "Give up (exit 1) if no state shows the vent within this [ms]")
      ->capture_default_str();
  v->callback([o] { vent(*o); });
  CLI::App* m = addOp(op, o, "manual", "Servo: steer by hand (VINE_MANUAL): a heading rate in the image, or --off to "
                                      "hand back to the servo");
  m->add_option("--heading-rate", o->heading_rate, "Desired feature velocity X,Y [normalised units/s]");
  m->add_flag("--off", o->manual_off, "Leave manual mode");
  m->add_option("--duration", o->duration_s, "Hold the rate this long, repeated at 20 Hz (0: one message)")->capture_default_str();
  m->callback([o] { manual(*o); });
  using C = vine_lcm::operator_command_t;
  addOp(op, o, "pause", "Servo: hold the current set-point (VINE_OPERATOR)")->callback([o] { servoCommand(*o, C::COMMAND_HOLD, "pause"); });
  addOp(op, o, "resume", "Servo: resume servoing (VINE_OPERATOR)")->callback([o] { servoCommand(*o, C::COMMAND_RESUME, "resume"); });
  addOp(op, o, "next", "Servo: the next waypoint (VINE_OPERATOR)")->callback([o] { servoCommand(*o, C::COMMAND_NEXT_WAYPOINT, "next"); });
  addOp(op, o, "recalibrate", "Servo: redo the start-up Jacobian calibration (VINE_OPERATOR)")
      ->callback([o] { servoCommand(*o, C::COMMAND_RECALIBRATE, "recalibrate"); });
}

void addKeyCommands(CLI::App& app) {
  CLI::App* key = app.add_subcommand("key", "The bus key (docs/security.md)");
  key->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  CLI::App* make = key->add_subcommand("new", "Write a fresh random bus key to FILE (mode 0600; never overwrites)");
  make->add_option("file", *path, "Key file to create")->required();
  make->callback([path] {
    bus::BusKey::generate(*path);
    printJson({{"key_file", *path}});
  });
}

}  // namespace vine::cli
