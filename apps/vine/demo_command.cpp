// `vine demo`: the closed loop on a simulated robot (default scenario: grow to a light,
// Fig. 19). --lockstep runs every node in one process on a simulated clock.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "run_plots.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/lockstep_system.hpp"

namespace vine::cli {
namespace {

struct DemoOptions {
  std::string scenario_path = "config/scenarios/fig19_grow_to_light.yaml";
  std::string servo_config_path = "config/servo.yaml";
  std::string out_dir = "out/demo";
  bool lockstep = false;
  std::vector<std::string> log_channels;  // empty: every channel
  double servo_rate_hz = 1000.0;          // every lockstep tick
};

/// The recorded messages on the channels asked for (all if none are named).
std::vector<nodes::RecordedMessage> onChannels(const std::vector<nodes::RecordedMessage>& all,
                                               const std::vector<std::string>& channels) {
  if (channels.empty()) return all;
  std::vector<nodes::RecordedMessage> kept;
  for (const nodes::RecordedMessage& m : all) {
    if (std::find(channels.begin(), channels.end(), m.channel) != channels.end()) kept.push_back(m);
  }
  return kept;
}

nlohmann::json summaryJson(const nodes::RunSummary& s) {
  nlohmann::json targets = nlohmann::json::array();
  for (const nodes::TargetOutcome& t : s.targets) {
    targets.push_back({{"name", t.name}, {"reached", t.reached}, {"time_s", t.time_s}, {"closest_approach_m", t.closest_approach_m}});
  }
  return {{"targets", targets},
          {"final_angular_error_deg", s.final_angular_error_deg},
          {"final_pixel_error_px", s.final_pixel_error_px},
          {"max_pressure_kpa", s.max_pressure_kpa},
          {"calibration", {{"ok", s.calibration_ok}, {"jacobian", matrixRowsJson(s.calibrated_jacobian)}}},
          {"messages", s.messages_per_channel},
          {"drops", s.drops_per_channel},
          {"calibration_s", s.calibration_s},
          {"simulated_s", s.simulated_s},
          {"wall_s", s.wall_s}};
}

void runDemo(const DemoOptions& o) {
  const sim::Scenario scenario = io::loadScenarioYaml(o.scenario_path);
  nodes::LockstepOptions options;
  options.servo = io::loadServoYaml(o.servo_config_path, scenario.robot);
  const double period_us = o.servo_rate_hz > 0.0 ? 1e6 / o.servo_rate_hz : 0.0;
  options.servo_period_us = static_cast<std::int64_t>(std::llround(period_us));
  if (options.servo_period_us < options.tick_us || options.servo_period_us % options.tick_us != 0 ||
      std::abs(period_us - options.servo_period_us) > 1e-6) {
    throw InvalidInput("--servo-rate: must divide the 1000 Hz lockstep tick (1000, 500, 250, 200, 100, 50, ...)");
  }
  if (!o.lockstep) {
    std::cerr << "vine demo: multi-process mode needs a private network namespace; running --lockstep "
                 "(the same nodes in one process). See docs/system.md for the multi-process demo."
              << std::endl;
  }
  std::filesystem::create_directories(o.out_dir);
  nodes::LockstepSystem system(scenario, options);
  const nodes::RunSummary summary = system.run();
  nodes::writeLcmLog(onChannels(system.recorded(), o.log_channels), o.out_dir + "/vine.lcmlog");
  const std::vector<std::string> plots = writeRunPlots(system.recorded(), o.out_dir, static_cast<int>(scenario.camera.width),
                                                       static_cast<int>(scenario.camera.height));
  nlohmann::json json = summaryJson(summary);
  json["scenario"] = o.scenario_path;
  json["log"] = o.out_dir + "/vine.lcmlog";
  json["plots"] = plots;
  io::writeTextFileAtomically(o.out_dir + "/summary.json", json.dump(2) + "\n");
  printJson(json);
  if (!summary.allReached()) throw CheckFailed();
}

}  // namespace

void addDemoCommands(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* demo = app.add_subcommand("demo", "Closed-loop demo on the simulator: writes summary.json, the LCM log and "
                                              "plots; exit 0 when every target was reached");
  demo->add_option("--scenario", o->scenario_path, "Scenario YAML (config/scenarios/)")->capture_default_str();
  demo->add_option("--servo-config", o->servo_config_path, "Servo YAML")->capture_default_str();
  demo->add_option("--out", o->out_dir, "Output folder")->capture_default_str();
  demo->add_option("--servo-rate", o->servo_rate_hz, "Servo steps per second (a divisor of the 1 kHz tick)")
      ->capture_default_str();
  demo->add_option("--log-channels", o->log_channels, "Record only these channels in vine.lcmlog (comma-separated)")
      ->delimiter(',');
  demo->add_flag("--lockstep", o->lockstep, "All nodes in one process over memq on a simulated clock (deterministic, fast)");
  demo->callback([o] { runDemo(*o); });
}

}  // namespace vine::cli
