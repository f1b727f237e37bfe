#pragma once
// The launcher: starts a set of processes from config/launch/*.yaml, restarts a crashed one
// by policy, records every channel with LCM's own lcm-logger into the run's folder, forwards
// SIGINT/SIGTERM and stops everything cleanly (SIGTERM, then SIGKILL after stop_timeout_s;
// the logger last, with SIGINT, so the log is closed and complete; should the logger have
// left its last event cut, that tail is removed, so the log always ends on a whole event).
// Every process gets the launch file's bus key as $VINE_KEY_FILE.
#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vine::launcher {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct ProcessSpec {
  std::string name;
  std::vector<std::string> command;  // argv; argv[0] looked up next to vine-launch, in .venv/bin, then PATH
  RestartPolicy restart = RestartPolicy::kOnFailure;
  int max_restarts = 5;
  double restart_delay_s = 0.5;
  bool enabled = true;   // false: listed but not started (vine-launch --enable NAME starts it)
};

struct LaunchConfig {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  bool log_enabled = true;
  std::string log_directory = "runs";  // the run folder is <log_directory>/<run_name>
  std::string log_channels = ".*";     // lcm-logger's channel regex (LCM anchors it)
  std::string run_name;                // default: UTC time stamp
  double stop_timeout_s = 3.0;
  double duration_s = 0.0;             // 0: until a signal
  std::string output_directory;        // set: each process's stdout and stderr go to <dir>/<name>.log
  /// The bus key every process gets as $VINE_KEY_FILE (docs/security.md); made with mode 0600
  /// at the first launch if missing. "": none (the processes run unauthenticated).
  std::string key_file;
  std::ostream* report = &std::cout;   // starts, exits, restarts
  std::vector<ProcessSpec> processes;
};

/// Strict YAML; throws vine::InvalidInput naming file, line and key.
LaunchConfig loadLaunchConfig(const std::string& path);

struct ProcessRecord {
  ProcessSpec spec;
  pid_t pid = -1;
  int restarts = 0;
  int last_exit_status = 0;   // exit code, or 128 + signal
  bool running = false;
  double restart_at_s = -1.0;
};

struct LaunchResult {
  std::string run_directory;
  std::string log_path;
  std::vector<ProcessRecord> processes;
};

/// Per process {"restarts", "last_exit_status"}, as summary.json records them.
nlohmann::json processesJson(const LaunchResult& result);

/// Runs until duration_s elapses, a signal arrives, `poll` returns false, or every process
/// has exited for good. `executable_dir` is where vine-launch lives (to find sibling tools).
/// `poll` (optional) is called about every 20 ms between supervision rounds and may block that
/// long (e.g. dispatching a bus); without it the launcher sleeps. Starts, exits and restarts
/// are printed on stdout ("vine-launch: restarted tracker (pid 12, restart 1)").
LaunchResult runLaunch(const LaunchConfig& config, const std::string& executable_dir,
                       const std::string& venv_bin_dir, const std::function<bool()>& poll = {});

/// Where the tools are for a launcher running as this executable: its own folder (the
/// build's bin/) and the project's .venv/bin (lcm-logger), two levels up.
struct ToolDirectories {
  std::string executable_dir;
  std::string venv_bin_dir;
};
ToolDirectories toolDirectoriesOfThisExecutable();

/// Sets `option`'s value in the command of the process named `process` (appends the pair if
/// the command lacks it). Throws vine::InvalidInput if there is no such process.
void setProcessOption(LaunchConfig& config, const std::string& process, const std::string& option,
                      const std::string& value);

/// The process record named `name` (nullptr if none).
const ProcessRecord* findProcess(const LaunchResult& result, const std::string& name);

}  // namespace vine::launcher
