// vine-launch: start a set of Vine processes from a launch file, record every channel.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "vine/app/process_loop.hpp"
#include "vine/app/process_main.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/launcher/launcher.hpp"
#include "vine/launcher/real_time_watch.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-launch: start processes from config/launch/*.yaml, restart by policy, log with lcm-logger"};
  std::string config_path, run_name, log_directory, lcm_url;
  double duration_s = -1.0;
  cli.add_option("launch_file", config_path, "Launch YAML (config/launch/*.yaml)")->required();
  cli.add_option("--run-name", run_name, "Run folder name (default: UTC time stamp)");
  cli.add_option("--log-dir", log_directory, "Override log.directory");
  cli.add_option("--lcm-url", lcm_url, "Override lcm_url");
  std::string log_channels;
  cli.add_option("--log-channels", log_channels, "Override log.channels (lcm-logger's channel regex, e.g. '.*')");
  std::string key_file;
  cli.add_option("--key-file", key_file, "Override key_file (the bus key every process gets; 'none': no key)");
  std::vector<std::string> enable;
  cli.add_option("--enable", enable, "Start these processes of the file although it says enabled: false (e.g. foxglove)")
      ->delimiter(',');
  cli.add_option("--duration", duration_s, "Stop after this many seconds (default: the file's, 0 = until a signal)");
  return vine::app::runMain("vine-launch", cli, argc, argv, [&] {
    vine::launcher::LaunchConfig config = vine::launcher::loadLaunchConfig(config_path);
    if (!run_name.empty()) config.run_name = run_name;
    if (!log_directory.empty()) config.log_directory = log_directory;
    if (!lcm_url.empty()) config.lcm_url = lcm_url;
    if (!log_channels.empty()) config.log_channels = log_channels;
    if (duration_s >= 0) config.duration_s = duration_s;
    if (!key_file.empty()) config.key_file = key_file == "none" ? "" : key_file;
    for (const std::string& name : enable) {
      auto it = std::find_if(config.processes.begin(), config.processes.end(), [&](const auto& p) { return p.name == name; });
      if (it == config.processes.end()) throw vine::InvalidInput("--enable: " + config_path + " has no process '" + name + "'");
      it->enabled = true;
    }
    vine::app::installStopSignals();
    const vine::launcher::ToolDirectories tools = vine::launcher::toolDirectoriesOfThisExecutable();
    vine::bus::LcmBus bus(config.lcm_url);  // VINE_HEALTH: warn when a process falls behind real time
    vine::launcher::RealTimeWatch real_time(bus, "vine-launch", std::cerr);
    const auto result = vine::launcher::runLaunch(config, tools.executable_dir, tools.venv_bin_dir, [&] {
      bus.dispatchMicros(20'000);
      return true;
    });
    std::cout << "vine-launch: run folder " << result.run_directory << std::endl;
    for (const auto& p : result.processes) {
      std::cout << "  " << p.spec.name << ": restarts " << p.restarts << ", last exit " << p.last_exit_status << std::endl;
    }
    for (const auto& [name, r] : real_time.perProcess()) {
      if (r.windows_behind > 0) {
        std::cout << "  " << name << ": behind real time in " << r.windows_behind << " of " << r.windows
                  << " health windows (lowest real-time factor " << r.min_real_time_factor << ")" << std::endl;
      }
    }
    // The run's record beside its log: restarts and real time per process (as vine demo's).
    if (!result.run_directory.empty()) {
      const nlohmann::json summary = {{"processes", vine::launcher::processesJson(result)},
                                      {"real_time", vine::launcher::realTimeJson(real_time)},
                                      {"log", result.log_path}};
      vine::io::writeTextFileAtomically(result.run_directory + "/summary.json", summary.dump(2) + "\n");
      std::cout << "vine-launch: wrote " << result.run_directory << "/summary.json" << std::endl;
    }
  });
}
