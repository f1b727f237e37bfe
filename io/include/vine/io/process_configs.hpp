#pragma once
// Process configs (config/valves.yaml, config/imu.yaml): strict YAML into the nodes' option
// structs (in-class defaults for absent keys), validated (errors "FILE:LINE: key: problem"),
// and echoed at start-up (valvesYamlText, imuYamlText: they read back to the same config).
// The configuration of the safety processes: on vine::io and vine::nodes only (no ViSP,
// OpenCV or simulator; tests/check_process_links.cmake).
#include <string>

#include "vine/bus/authentication.hpp"
#include "vine/nodes/imu_node.hpp"
#include "vine/nodes/valve_controller.hpp"

namespace vine::io {

struct SerialConfig {
  std::string device = "/dev/ttyACM0";
  int baud = 115200;
};

/// Key file and freshness window of one process (the `bus:` map of its config).
struct BusSecurityConfig {
  std::string key_file;               // "": from the command line or $VINE_KEY_FILE
  bus::AuthenticationOptions authentication;
};

struct ValvesProcessConfig {
  std::string robot_path;          // resolved; limits come from the robot file
  std::string backend = "sim";     // sim | serial
  SerialConfig serial;
  int realtime_priority = 0;       // SCHED_FIFO priority of the loop (0: normal scheduling)
  bool lock_memory = false;        // mlockall before the loop (no page faults in it)
  int cpu = -1;                    // pin the loop's thread to this CPU (-1: any)
  BusSecurityConfig bus;           // `bus:` key_file (resolved) and freshness window
  nodes::ValveControllerOptions controller;
};

struct ImuProcessConfig {
  std::string backend = "sim";     // sim | bno055
  SerialConfig serial{"/dev/ttyUSB0", 115200};
  BusSecurityConfig bus;
  nodes::ImuNodeOptions imu;
};

/// Throws vine::InvalidInput naming file, line and key.
ValvesProcessConfig loadValvesConfig(const std::string& path);
ImuProcessConfig loadImuConfig(const std::string& path);

/// The effective configuration as YAML (what the process prints at start).
std::string valvesYamlText(const ValvesProcessConfig& config);
std::string imuYamlText(const ImuProcessConfig& config);

/// `relative` resolved against the folder of `file` (absolute paths unchanged).
std::string resolveRelativeTo(const std::string& file, const std::string& relative);

}  // namespace vine::io
