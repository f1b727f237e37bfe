#include "vine/tools/demo.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "vine/tools/demo_monitor.hpp"
#include "vine/app/private_netns.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/authentication.hpp"
#include "vine/demand.hpp"
#include "vine/experiments/run_metrics.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/launcher/launcher.hpp"
#include "vine/nodes/lockstep_system.hpp"
#include "vine/nodes/recorded_run.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/tools/json_support.hpp"
#include "vine/tools/run_plots.hpp"

namespace vine::tools {
namespace {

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

std::int64_t lockstepServoPeriodUs(double servo_rate_hz, std::int64_t tick_us) {
  const double period_us = servo_rate_hz > 0.0 ? 1e6 / servo_rate_hz : 0.0;
  const std::int64_t rounded_us = static_cast<std::int64_t>(std::llround(period_us));
  if (rounded_us < tick_us || rounded_us % tick_us != 0 || std::abs(period_us - rounded_us) > 1e-6) {
    throw InvalidInput("--servo-rate: must divide the 1000 Hz lockstep tick (1000, 500, 250, 200, 100, 50, ...)");
  }
  return rounded_us;
}

nlohmann::json busLossJson(const nodes::RunSummary& s) {
  nlohmann::json loss = nlohmann::json::object();
  for (const auto& [channel, c] : s.bus_loss_per_channel) {
    loss[channel] = {{"published", c.published}, {"dropped", c.dropped}, {"delayed", c.delayed}};
  }
  return loss;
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
          {"calibration",
           {{"ok", s.calibration_ok},
            {"status", s.calibration_ok ? std::string("ok") : s.calibration_failure},  // the refusal's sentence
            {"attempts", s.calibration_attempts},
            {"jacobian", matrixRowsJson(s.calibrated_jacobian)}}},
          {"messages", s.messages_per_channel},
          {"drops", s.drops_per_channel},
          {"bus_loss", busLossJson(s)},
          {"calibration_s", s.calibration_s},
          {"simulated_s", s.simulated_s},
          {"wall_s", s.wall_s}};
}

/// Closed-loop measures from the recording (experiments/run_metrics.hpp); NaN as null.
nlohmann::json loopJson(const std::vector<nodes::RecordedMessage>& messages, const sim::Scenario& scenario) {
  const experiments::LoopMetrics m = experiments::loopMetrics(messages, scenario);
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json overshoot = nlohmann::json::array();
  for (double v : m.overshoot_percent) overshoot.push_back(number(v));
  nlohmann::json by_estimator = nlohmann::json::object();
  for (int k = 0; k < servo::SpinEstimators::kCount; ++k) {
    by_estimator[servo::kSpinEstimatorNames[k]] = number(m.beta_rms_error_deg_by_estimator[k]);
  }
  return {{"calibration_status", m.calibration_status},
          {"beta_rms_error_deg", number(m.beta_rms_error_deg)},
          {"beta_rms_error_deg_by_estimator", by_estimator},
          {"beta_max_error_deg", number(m.beta_max_error_deg)},
          {"beta_samples", m.beta_samples},
          {"overshoot_percent", overshoot},
          {"tracked_frames", m.tracked_frames},
          {"false_lock_frames", m.false_lock_frames},
          {"final_servo_state", m.final_servo_state},
          {"target_lost_s", m.target_lost_s}};
}

std::vector<std::string> writeScenarioPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir,
                                            const sim::Scenario& scenario) {
  std::vector<Eigen::Vector3d> targets_Base;
  for (const sim::TargetSpec& t : scenario.targets) targets_Base.push_back(t.position_m);  // as the report's figures
  return writeRunPlots(messages, dir, scenario.camera, std::move(targets_Base));
}

DemoResult writeSummary(const DemoOptions& o, const nodes::RunSummary& summary, nlohmann::json json,
                        const std::vector<std::string>& plots) {
  json.update(summaryJson(summary));
  json["mode"] = o.lockstep ? "lockstep" : "processes";
  json["scenario"] = o.scenario_path;
  json["log"] = o.out_dir + "/vine.lcmlog";
  json["plots"] = plots;
  io::writeTextFileAtomically(o.out_dir + "/summary.json", json.dump(2) + "\n");
  return {std::move(json), summary.allReached()};
}

DemoResult runLockstepDemo(const DemoOptions& o, const sim::Scenario& scenario) {
  nodes::LockstepOptions options;
  options.servo = io::loadServoYaml(o.servo_config_path, scenario.robot);
  options.max_calibration_s = o.max_calibration_s;
  options.servo_period_us = lockstepServoPeriodUs(o.servo_rate_hz, options.tick_us);
  options.loss = o.loss;
  options.record_images = o.log_images;
  std::filesystem::create_directories(o.out_dir);
  nodes::LockstepSystem system(scenario, options);
  const nodes::RunSummary summary = system.run();
  nodes::writeLcmLog(onChannels(system.recorded(), o.log_channels), o.out_dir + "/vine.lcmlog");
  return writeSummary(o, summary, {{"loop", loopJson(system.recorded(), scenario)}},
               writeScenarioPlots(system.recorded(), o.out_dir, scenario));
}

DemoResult runProcessDemo(const DemoOptions& o, const sim::Scenario& scenario) {
  io::loadServoYaml(o.servo_config_path, scenario.robot);  // bad input before anything starts
  launcher::LaunchConfig config = launcher::loadLaunchConfig(o.launch_path);
  launcher::setProcessOption(config, "sim", "--scenario", o.scenario_path);
  launcher::setProcessOption(config, "servo", "--config", o.servo_config_path);
  // A restarted servo resumes with this run's calibration (a new run calibrates afresh).
  const std::string calibration_path = o.out_dir + "/servo_calibration.yaml";
  launcher::setProcessOption(config, "servo", "--calibration-file", calibration_path);
  app::enterPrivateNetworkNamespace();  // before any LCM instance or process: no host multicast
  const std::string process_logs = o.out_dir + "/processes";
  std::filesystem::create_directories(process_logs);
  std::filesystem::remove(calibration_path);
  config.log_directory = o.out_dir;
  config.run_name = ".";
  config.output_directory = process_logs;
  config.duration_s = 0.0;  // the monitor ends the run
  config.report = &std::cerr;
  // A fresh bus key per run, in the output folder (docs/security.md): every process signs
  // and checks with it, and the monitor below too.
  config.key_file = o.out_dir + "/bus.key";
  std::filesystem::remove(config.key_file);
  const bus::BusKey key = bus::BusKey::generate(config.key_file);
  app::installStopSignals();
  bus::LcmBus lcm(config.lcm_url);
  bus::AuthenticatedBus bus(lcm, key);
  DemoMonitor monitor(bus, scenario.duration_s, o.max_calibration_s);
  const launcher::ToolDirectories tools = launcher::toolDirectoriesOfThisExecutable();
  const launcher::LaunchResult result = launcher::runLaunch(config, tools.executable_dir, tools.venv_bin_dir,
                                                            [&] { return monitor.poll(); });
  const std::vector<nodes::RecordedMessage> messages = nodes::readLcmLog(o.out_dir + "/vine.lcmlog");
  nodes::RunSummary summary = nodes::summarizeRecording(messages, scenario);
  for (const auto& [channel, count] : monitor.counts()) {  // unlogged channels (camera frames)
    if (summary.messages_per_channel.count(channel) == 0) summary.messages_per_channel[channel] = count;
  }
  summary.wall_s = monitor.elapsedS();
  nlohmann::json json = {{"processes", launcher::processesJson(result)}, {"process_logs", process_logs},
                         {"real_time", launcher::realTimeJson(monitor.realTime())}, {"bus_key", config.key_file},
                         {"loop", loopJson(messages, scenario)}};
  return writeSummary(o, summary, json, writeScenarioPlots(messages, o.out_dir, scenario));
}

}  // namespace

DemoResult runDemo(const DemoOptions& o) {
  if (!o.lockstep && !o.loss.lossless()) {
    throw InvalidInput("--loss, --delay-fraction: only with --lockstep (the processes' bus is LCM's own)");
  }
  const sim::Scenario scenario = sim::loadScenarioYaml(o.scenario_path);
  return o.lockstep ? runLockstepDemo(o, scenario) : runProcessDemo(o, scenario);
}

}  // namespace vine::tools
