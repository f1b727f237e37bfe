// `vine replay LOG`: feeds a recorded LCM log through the servo on the log's timestamps and
// with --compare checks the recorded commands (exit 1 at the first divergence): its options;
// the work is vine::tools' (tools/include/vine/tools/replay.hpp). docs/replay.md.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/replay.hpp"

namespace vine::cli {
namespace {

void replayCommand(const tools::ReplayOptions& o) {
  const tools::ReplayRun run = tools::runReplay(o);
  printJson(run.report);
  checkLogDefect("vine replay", o.log_path, run.defect, run.events, o.accept_truncated);
  if (run.divergence) {
    std::cerr << "vine replay: " << run.divergence->describe() << std::endl;
    throw CheckFailed();
  }
}

}  // namespace

void addReplayCommands(CLI::App& app) {
  auto o = std::make_shared<tools::ReplayOptions>();
  CLI::App* replay = app.add_subcommand(
      "replay", "Feed a recorded LCM log through the servo on the log's timestamps; --compare checks the recorded commands");
  replay->add_option("log", o->log_path, "LCM log (lcm-logger, vine demo)")->required();
  replay->add_option("--servo-config", o->servo_config_path, "Servo YAML")->capture_default_str();
  replay->add_option("--robot", o->robot_path, "The controller's robot model")->capture_default_str();
  replay->add_option("--camera", o->camera_path, "Camera YAML")->capture_default_str();
  replay->add_option("--main-tube-kpa", o->main_tube_kpa, "Main-tube set-point the servo sends")->capture_default_str();
  replay->add_option("--output", o->output_path, "Replayed commands: CSV, or an LCM log if the name ends .lcmlog");
  replay->add_flag("--compare", o->compare, "Compare with the recorded commands and statuses (exit 1 on divergence)");
  replay->add_option("--tolerance", o->tolerance_kpa, "Largest pressure difference that agrees [kPa]")
      ->capture_default_str()
      ->needs("--compare");
  replay->add_flag("--accept-truncated", o->accept_truncated,
                   "A log corrupt inside: use the events before the defect (warning, not exit 2). A truncated last event "
                   "(the logger stopped mid-event) is always only a warning");
  replay->callback([o] { replayCommand(*o); });
}

}  // namespace vine::cli
