#pragma once
// The work of `vine demo` (apps/vine/demo_command.cpp holds its options): the closed loop on
// a simulated robot, by default Fig. 19's growth to a light.
// - Lockstep: every node in one process on a simulated clock (nodes::LockstepSystem), with an
//   optional lossy bus between the nodes.
// - Processes: simulator, valves, IMU, tracker and servo as separate processes over LCM
//   multicast (the launcher with config/launch/demo.yaml, recorded by lcm-logger) inside a
//   private network namespace made for the run, with a fresh bus key.
// Both write OUT/vine.lcmlog, OUT/summary.json and the run's plots, and return the summary.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vine/bus/lossy_bus.hpp"

namespace vine::tools {

struct DemoOptions {
  std::string scenario_path = "config/scenarios/fig19_grow_to_light.yaml";
  std::string servo_config_path = "config/servo.yaml";
  std::string launch_path = "config/launch/demo.yaml";
  std::string out_dir = "out/demo";
  bool lockstep = false;
  double max_calibration_s = 90.0;
  std::vector<std::string> log_channels;  // lockstep: empty records every channel
  bool log_images = false;                // lockstep: VINE_CAMERA too (about 0.9 MB a frame)
  double servo_rate_hz = 1000.0;          // lockstep: every tick
  bus::LossOptions loss;                  // lockstep: a lossy bus between the nodes
};

struct DemoResult {
  nlohmann::json summary;  // summary.json's content
  bool all_reached = false;
};

/// Runs the demo and writes its files. Bad options or files throw vine::InvalidInput naming
/// them (before anything starts); a multi-process run without a private network namespace
/// throws app::NetnsUnavailable (nothing is multicast on the host's network).
DemoResult runDemo(const DemoOptions& options);

}  // namespace vine::tools
