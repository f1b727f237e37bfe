// vine-sim: the simulator as a process (valve outputs and growth commands in; camera,
// sensor pressures, raw IMU, growth state and ground truth out), in real time.
#include "vine/app/process_main.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/nodes/sim_node.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-sim: the simulated robot, camera, IMU and valves over LCM, in real time"};
  std::string scenario_path = "config/scenarios/fig19_grow_to_light.yaml", lcm_url;
  bool hold = false;
  vine::nodes::SimNodeOptions options;
  cli.add_option("--scenario", scenario_path, "Scenario YAML")->capture_default_str();
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  std::string key_file;
  cli.add_option("--key-file", key_file, vine::app::kKeyFileHelp);
  cli.add_flag("--grey", options.grey_frames, "Publish grey frames (a third of the bandwidth of BGR)");
  // The simulator stands for the world, which does not slow down when the computer is busy: a
  // simulator starved of CPU (another program on both cores) stalled for most of a second at a
  // time, the servo saw the target vanish and its strokes' responses disagree.
  int realtime_priority = 0;
  vine::app::addRealtimePriorityOption(cli, realtime_priority);
  cli.add_flag("--hold-growth-until-calibrated", hold, "Hold the scenario (growth, target switches) until VINE_JACOBIAN_CALIBRATION arrives (Sec. IV-D)");
  return vine::app::runProcessMain("vine-sim", cli, argc, argv, lcm_url, [&] {
    const vine::sim::Scenario scenario = vine::sim::loadScenarioYaml(scenario_path);
    std::cout << "scenario: " << scenario_path << " (" << scenario.duration_s << " s)" << std::endl;
    vine::app::ProcessBus process_bus(lcm_url, vine::app::resolveKeyFile(key_file, ""));
    std::cout << "bus: " << process_bus.describe() << std::endl;
    vine::bus::MessageBus& bus = process_bus.bus();
    vine::nodes::SimNode node(options, scenario, bus);
    node.holdScenario(hold);
    vine::bus::Subscription<vine_lcm::jacobian_calibration_t> calibrated(
        bus, vine::bus::channels::kJacobianCalibration,
        [&](const vine_lcm::jacobian_calibration_t& m) { node.onCalibrationResult(m.ok); });
    vine::app::LoopOptions loop;
    loop.rate_hz = 1000.0;
    loop.realtime_priority = realtime_priority;
    loop.health = {"vine-sim", nullptr, [&] {
                     if (node.scenarioHeld()) return std::string("scenario held");
                     if (node.boardWatchdogTripped()) return std::string("board watchdog: vented");
                     return std::string(node.growthStopped() ? "growth stopped" : "running");
                   }};
    bool was_stopped = false, was_tripped = false;
    vine::app::runLoop(bus, loop, [&](std::int64_t now) {
      node.step(now);
      if (node.growthStopped() != was_stopped) {  // the operator is told, and resumes once aligned
        was_stopped = node.growthStopped();
        std::cout << "vine-sim: " << (was_stopped ? "growth stopped (VINE_GROWTH_CMD rate 0); the scenario resumes it once the servo is aligned again"
                                                  : "growth resumed (servo aligned again)") << std::endl;
      }
      if (node.boardWatchdogTripped() != was_tripped) {
        was_tripped = node.boardWatchdogTripped();
        std::cout << "vine-sim: valve board watchdog " << (was_tripped ? "tripped (no valve outputs): fills closed, sPAM vents open" : "cleared") << std::endl;
      }
    });
  });
}
