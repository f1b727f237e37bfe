// vine-valves: the pressure controller process (500 Hz PI loops, limits, watchdog, vent).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "vine/io/process_configs.hpp"
#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/app/process_main.hpp"
#include "vine/app/systemd_notify.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/serial_valve_backend.hpp"
#include "vine/nodes/sim_valve_backend.hpp"

namespace {

// The watchdog's state and any faults, for VINE_HEALTH.
std::string watchdogStatus(const vine::nodes::ValveControllerState& s) {
  static const char* const kNames[] = {"ok", "holding", "vented", "emergency"};
  std::string status = kNames[static_cast<int>(s.watchdog)];
  if (s.faults != 0) status += " faults " + std::to_string(s.faults);
  if (s.faults & vine_lcm::pressure_state_t::FAULT_LINK_STALLED) status += " (valve link stalled)";
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"vine-valves: sPAM and main-tube pressure controller (500 Hz), with watchdog and limits"};
  std::string config_path = "config/valves.yaml", lcm_url;
  cli.add_option("--config", config_path, "Valve controller YAML")->capture_default_str();
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  std::string key_file;
  cli.add_option("--key-file", key_file, vine::app::kKeyFileHelp);
  return vine::app::runMain("vine-valves", cli, argc, argv, [&] {
    const vine::io::ValvesProcessConfig config = vine::io::loadValvesConfig(config_path);
    std::cout << "# vine-valves effective config (" << config_path << ")\n" << vine::io::valvesYamlText(config)
              << "lcm_url: " << vine::bus::resolveLcmUrl(lcm_url) << std::endl;
    vine::app::ProcessBus process_bus(lcm_url, vine::app::resolveKeyFile(key_file, config.bus.key_file),
                                      config.bus.authentication);
    std::cout << "bus: " << process_bus.describe() << std::endl;
    vine::bus::MessageBus& bus = process_bus.bus();
    std::unique_ptr<vine::nodes::ValveBackend> backend;
    vine::nodes::SerialValveBackend* serial = nullptr;
    if (config.backend == "serial") {
      auto board = std::make_unique<vine::nodes::SerialValveBackend>(config.serial.device, config.serial.baud,
                                                                       config.controller.loop_rate_hz);
      std::cout << "# valve link budget: " << board->budget().describe() << std::endl;
      serial = board.get();
      backend = std::move(board);
    } else {
      backend = std::make_unique<vine::nodes::SimValveBackend>(bus);
    }
    vine::nodes::ValveController controller(config.controller, bus, *backend);
    vine::app::installStopSignals();
    vine::app::LoopOptions loop;  // fixed rate: the pressure loop (no input steps it)
    loop.rate_hz = config.controller.loop_rate_hz;
    loop.realtime_priority = config.realtime_priority;
    loop.lock_memory = config.lock_memory;
    loop.cpu = config.cpu;
    // The serial board's bad frames are not bus messages: added to the bus's drops.
    loop.health = {"vine-valves", [&] { return config.backend == "serial" ? backend->droppedReadings() : 0; },
                   [&] { return watchdogStatus(controller.state()); }};
    bool reported_stall = false;
    vine::app::SystemdNotifier systemd;  // under a Type=notify unit with WatchdogSec= (docs/bringup.md)
    systemd.notify("READY=1");
    const auto stats = vine::app::runLoop(bus, loop, [&](std::int64_t now) {
      controller.step(now);
      systemd.watchdogPing();  // the loop runs: a hung loop is killed and restarted by systemd
      if (serial && serial->linkStalled() != reported_stall) {  // once per change, not per step
        reported_stall = serial->linkStalled();
        std::cerr << "vine-valves: " << (reported_stall ? "fault: valve link stalled on " : "valve link back on ")
                  << config.serial.device << " (sPAMs vented; the board's watchdog vents on its side)" << std::endl;
      }
    });
    // Leaving: vent the sPAMs once more so a stopped controller leaves nothing pressurised.
    backend->write(vine::nodes::ValveDrive{{-1.0, -1.0, -1.0}, 0.0}, vine::app::wallClockUtime());
    std::cout << "vine-valves: stopped after " << stats.ticks << " ticks, lateness mean " << stats.lateness.meanUs()
              << " us, p99 " << stats.lateness.quantileUs(0.99) << " us, max " << stats.max_lateness_us << " us"
              << std::endl;
    if (serial) {
      const vine::nodes::SerialLinkCounters& c = serial->counters();
      std::cout << "vine-valves: valve link: " << c.frames_sent << " frames sent, " << c.frames_missed << " missed, "
                << c.frames_received << " received, " << c.frames_bad << " bad, " << c.stalls << " stalls" << std::endl;
    }
  });
}
