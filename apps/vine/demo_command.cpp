// `vine demo`: the closed loop on a simulated robot (default scenario: grow to a light,
// Fig. 19): its options; the work is vine::tools' (tools/include/vine/tools/demo.hpp).
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/app/private_netns.hpp"
#include "vine/tools/demo.hpp"

namespace vine::cli {
namespace {

void demoCommand(const tools::DemoOptions& o) {
  tools::DemoResult result;
  try {
    result = tools::runDemo(o);
  } catch (const app::NetnsUnavailable& e) {
    std::cerr << "vine demo: the multi-process demo runs over LCM multicast only inside a private network "
                 "namespace, and none could be made ("
              << e.what() << "). Run it as root, or run `vine demo --lockstep` (the same nodes in one process)."
              << std::endl;
    throw CheckFailed();
  }
  printJson(result.summary);
  if (!result.all_reached) throw CheckFailed();
}

}  // namespace

void addDemoCommands(CLI::App& app) {
  auto o = std::make_shared<tools::DemoOptions>();
  CLI::App* demo = app.add_subcommand("demo", "Closed-loop demo on the simulator: simulator, valves, IMU, tracker and "
                                              "servo as separate processes over LCM in a private network namespace "
                                              "(needs root; --lockstep: one process). Writes summary.json, the LCM log "
                                              "and plots; exit 0 when every target was reached");
  demo->add_option("--scenario", o->scenario_path, "Scenario YAML (config/scenarios/)")->capture_default_str();
  demo->add_option("--servo-config", o->servo_config_path, "Servo YAML")->capture_default_str();
  demo->add_option("--launch", o->launch_path, "Launch YAML of the processes (its sim and servo get --scenario and "
                                               "--servo-config)")->capture_default_str();
  demo->add_option("--out", o->out_dir, "Output folder")->capture_default_str();
  demo->add_option("--max-calibration-s", o->max_calibration_s, "Longest start-up calibration before the scenario starts")
      ->capture_default_str()->check(CLI::PositiveNumber);
  demo->add_option("--servo-rate", o->servo_rate_hz, "--lockstep: servo steps per second (a divisor of the 1 kHz tick)")
      ->capture_default_str();
  demo->add_option("--log-channels", o->log_channels, "--lockstep: record only these channels in vine.lcmlog (comma-separated)")
      ->delimiter(',');
  demo->add_flag("--log-images", o->log_images, "--lockstep: record the camera frames in vine.lcmlog too (about 0.9 MB "
                                                "a frame, 27 MB a second; for looking at what the tracker saw)");
  demo->add_option("--loss", o->loss.drop_fraction, "--lockstep: drop this fraction of the messages on every channel "
                                                    "(a seeded stream per channel; bus/lossy_bus.hpp)")
      ->capture_default_str()->check(CLI::Range(0.0, 0.999));
  demo->add_option("--delay-fraction", o->loss.delay_fraction, "--lockstep: delay this fraction of the messages kept")
      ->capture_default_str()->check(CLI::Range(0.0, 1.0));
  demo->add_option("--max-delay-ms", o->loss.max_delay_ms, "--lockstep: a delayed message waits up to this long")
      ->capture_default_str()->check(CLI::PositiveNumber);
  demo->add_option("--loss-seed", o->loss.seed, "--lockstep: seed of the lossy bus")->capture_default_str();
  demo->add_flag("--lockstep", o->lockstep, "All nodes in one process over memq on a simulated clock (deterministic, fast)");
  demo->callback([o] { demoCommand(*o); });
}

}  // namespace vine::cli
