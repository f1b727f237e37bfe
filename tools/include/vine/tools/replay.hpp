#pragma once
// The work of `vine replay LOG` (apps/vine/replay_command.cpp holds its options; docs/replay.md):
// the recorded servo inputs of an LCM log through the servo node on the log's own timestamps
// (nodes/servo_replay.hpp), the commands it would have sent to `output_path` (CSV, or an LCM
// log for a name ending .lcmlog), and with `compare` the first divergence from the recorded
// commands and statuses.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "vine/bus/lcm_log.hpp"
#include "vine/nodes/servo_replay.hpp"

namespace vine::tools {

struct ReplayOptions {
  std::string log_path;
  std::string servo_config_path = "config/servo.yaml";
  std::string robot_path = "config/robot.yaml";
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml";
  double main_tube_kpa = 10.0;
  std::string output_path;
  bool compare = false;
  double tolerance_kpa = 1e-6;
  bool accept_truncated = false;  // a log corrupt inside: replay the events before the defect
};

struct ReplayRun {
  nlohmann::json report;  // what the command prints: counts, rates, the divergence, the defect
  std::optional<bus::LogDefect> defect;
  std::int64_t events = 0;
  std::optional<nodes::Divergence> divergence;  // with compare
};

/// Replays the log and writes the output, except for a log corrupt inside without
/// accept_truncated (the caller refuses it: tools::checkLogDefect). Bad options or files
/// throw vine::InvalidInput naming them.
ReplayRun runReplay(const ReplayOptions& options);

}  // namespace vine::tools
