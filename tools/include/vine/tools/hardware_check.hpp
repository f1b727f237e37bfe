#pragma once
// `vine hardware check`: before the first run on a robot, check each valve and sensor on
// the valve board, the IMU and the camera, with a PASS / FAIL / SKIP line per item. Every
// fill stops at a small step (never above half the configured limit), so the check can
// never exceed the pressure limits.
#include <string>
#include <vector>

#include "vine/io/process_configs.hpp"

namespace vine::tools {

struct HardwareCheckOptions {
  io::ValvesProcessConfig valves;    // the board's device, baud and limits
  bool check_imu = true;
  io::ImuProcessConfig imu;
  std::string camera_device;          // empty: camera skipped
  double step_kpa = 2.0;              // each fill's pressure step
  double leak_window_s = 2.0;         // valve closed this long to measure decay
  double leak_threshold_kpa_per_s = 0.2;
  double crosstalk_threshold_kpa = 0.3;
  double response_timeout_s = 3.0;
};

struct CheckItem {
  std::string status;  // PASS, FAIL, SKIP
  std::string name;
  std::string detail;
};

std::vector<CheckItem> runHardwareCheck(const HardwareCheckOptions& options);

}  // namespace vine::tools
