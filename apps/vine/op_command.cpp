// `vine op`: the operator's commands to a running robot over LCM (--lcm-url, else
// $LCM_DEFAULT_URL, else LCM's default): designate a target, grow and stop growing, the
// emergency vent, pause and resume the servo, steer it by hand. Each publishes once on its channel
// (docs/channels.md, docs/system.md) and prints what it sent as JSON.
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "cli_support.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::cli {
namespace {

struct OpOptions {
  std::string lcm_url;
  std::string pixel;
  int target_id = -1;
  double rate_per_s = 0.0;
  double duration_s = 0.0;
  bool reset = false;
  std::string heading_rate;  // manual: "X,Y"
  bool manual_off = false;
};

// Publishes on a fresh LCM instance and reports it; operator tools number by utime.
template <typename T>
void send(const OpOptions& o, const char* channel, T message, nlohmann::json report) {
  message.utime = app::wallClockUtime();
  message.sequence = message.utime;
  bus::LcmBus bus(bus::resolveLcmUrl(o.lcm_url));
  bus::publish(bus, channel, message);
  report["channel"] = channel;
  report["utime"] = message.utime;
  printJson(report);
}

void designate(const OpOptions& o) {
  if (o.pixel.empty() == (o.target_id < 0)) throw InvalidInput("designate: give exactly one of --pixel U,V and --target-id N");
  vine_lcm::designation_t d{};
  if (!o.pixel.empty()) {
    const std::vector<double> uv = parseNumberList(o.pixel, "--pixel", {"u", "v"}, "a pixel U,V");
    d.kind = vine_lcm::designation_t::KIND_PIXEL;
    d.pixel_uv[0] = uv[0];
    d.pixel_uv[1] = uv[1];
    send(o, bus::channels::kDesignation, d, {{"designate", {{"pixel_uv", uv}}}});
  } else {
    d.kind = vine_lcm::designation_t::KIND_OBJECT;
    d.target_id = o.target_id;
    send(o, bus::channels::kDesignation, d, {{"designate", {{"target_id", o.target_id}}}});
  }
}

void growAt(const OpOptions& o, double rate_per_s) {
  vine_lcm::growth_command_t g{};
  g.rate_per_s = rate_per_s;
  send(o, bus::channels::kGrowthCommand, g, {{"grow", {{"rate_per_s", rate_per_s}}}});
}

void grow(const OpOptions& o) {
  if (!std::isfinite(o.rate_per_s)) throw InvalidInput("grow: --rate must be a finite number (alpha per second)");
  if (o.rate_per_s < 0.0) throw InvalidInput("grow: --rate must be >= 0 (alpha per second)");
  if (!std::isfinite(o.duration_s)) throw InvalidInput("grow: --duration must be a finite number (s)");
  if (o.duration_s < 0.0) throw InvalidInput("grow: --duration must be >= 0 s");
  growAt(o, o.rate_per_s);
  if (o.duration_s <= 0.0) return;
  app::installStopSignals();  // Ctrl-C ends the growth early, and still stops it
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
  while (!app::stopRequested() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  growAt(o, 0.0);
}

void vent(const OpOptions& o) {
  vine_lcm::emergency_vent_t v{};
  v.reset = o.reset;
  send(o, bus::channels::kEmergencyVent, v, {{"vent", {{"reset", o.reset}}}});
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
  send(o, bus::channels::kManual, m, report);
  if (!m.enable || o.duration_s <= 0.0) return;
  app::installStopSignals();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.duration_s);
  while (!app::stopRequested() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    send(o, bus::channels::kManual, m, report);
  }
}

void servoCommand(const OpOptions& o, std::int8_t command, const char* name) {
  vine_lcm::operator_command_t c{};
  c.command = command;
  send(o, bus::channels::kOperator, c, {{"servo", name}});
}

CLI::App* addOp(CLI::App* op, const std::shared_ptr<OpOptions>& o, const std::string& name, const std::string& help) {
  CLI::App* sub = op->add_subcommand(name, help);
  sub->add_option("--lcm-url", o->lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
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
  g->add_option("--duration", o->duration_s, "Stop growing after this many seconds (0: keep growing)")->capture_default_str();
  g->callback([o] { grow(*o); });
  addOp(op, o, "stop", "Stop growing (a zero growth rate on VINE_GROWTH_CMD)")->callback([o] { growAt(*o, 0.0); });
  CLI::App* v = addOp(op, o, "vent", "Emergency vent (VINE_EMERGENCY_VENT): the valve controller vents at once and stays "
                                     "vented until --reset");
  v->add_flag("--reset", o->reset, "Leave the emergency state (the watchdog then waits for commands)");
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

}  // namespace vine::cli
