// `vine op`: the operator's commands to a running robot over LCM (--lcm-url, else
// $LCM_DEFAULT_URL, else LCM's default), signed with the bus key (--key-file, else
// $VINE_KEY_FILE; docs/security.md): their options; the work is vine::tools'
// (tools/include/vine/tools/operator_commands.hpp). `vine key new FILE` makes a bus key.
#include <type_traits>
#include <memory>

#include "cli_support.hpp"
#include "vine/app/process_bus.hpp"
#include "vine/bus/authentication.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"
#include "vine/tools/operator_commands.hpp"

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

// The operator's bus for one command: LCM, signing with the bus key if one is configured;
// every message sent printed as a JSON line. A command that reports an outcome (grow, vent)
// exits 1 when it is false. Requests are validated before the bus is opened.
template <typename Work>
void withOperator(const OpOptions& o, Work&& work) {
  app::ProcessBus process_bus(o.lcm_url, app::resolveKeyFile(o.key_file, ""));
  tools::OperatorCommands op(process_bus.bus(), [](const nlohmann::json& report) { printJson(report); });
  if constexpr (std::is_void_v<decltype(work(op))>) {
    work(op);
  } else if (!work(op)) {
    throw CheckFailed();
  }
}

void designate(const OpOptions& o) {
  if (o.pixel.empty() == (o.target_id < 0)) throw InvalidInput("designate: give exactly one of --pixel U,V and --target-id N");
  if (o.pixel.empty()) return withOperator(o, [&](tools::OperatorCommands& op) { op.designateObject(o.target_id); });
  const std::vector<double> uv = parseNumberList(o.pixel, "--pixel", {"u", "v"}, "a pixel U,V");
  withOperator(o, [&](tools::OperatorCommands& op) { op.designatePixel(uv[0], uv[1]); });
}

void manual(const OpOptions& o) {
  if (o.manual_off == !o.heading_rate.empty()) throw InvalidInput("manual: give exactly one of --heading-rate X,Y and --off");
  tools::ManualRequest request;
  request.enable = !o.manual_off;
  request.duration_s = o.duration_s;
  if (request.enable) {
    const std::vector<double> xy = parseNumberList(o.heading_rate, "--heading-rate", {"x", "y"}, "a heading rate X,Y [1/s]");
    request.heading_rate_x = xy[0];
    request.heading_rate_y = xy[1];
  }
  request.validate();
  withOperator(o, [&](tools::OperatorCommands& op) { op.manual(request); });
}

void servoCommand(const OpOptions& o, std::int8_t command, const char* name) {
  withOperator(o, [&](tools::OperatorCommands& op) { op.servoCommand(command, name); });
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
  g->callback([o] {
    const tools::GrowRequest request{o->rate_per_s, o->duration_s, o->when_aligned_s};
    request.validate();
    withOperator(*o, [&](tools::OperatorCommands& op) { return op.grow(request); });
  });
  addOp(op, o, "stop", "Stop growing (a zero growth rate on VINE_GROWTH_CMD)")->callback([o] { withOperator(*o, [](tools::OperatorCommands& op) { op.stopGrowing(); }); });
  CLI::App* v = addOp(op, o, "vent", "Emergency vent (VINE_EMERGENCY_VENT): the valve controller vents at once and stays "
                                     "vented until --reset. Repeated until VINE_PRESSURE_STATE shows it; exit 1 if not "
                                     "confirmed within --confirm-timeout");
  v->add_flag("--reset", o->reset, "Leave the emergency state (the watchdog then waits for commands)");
  v->add_option("--confirm-timeout", o->confirm_timeout_ms, "Give up (exit 1) if no state shows the vent within this [ms]")
      ->capture_default_str();
  v->callback([o] {
    const tools::VentRequest request{o->reset, o->confirm_timeout_ms};
    request.validate();
    withOperator(*o, [&](tools::OperatorCommands& op) { return op.vent(request); });
  });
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
