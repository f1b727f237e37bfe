// vine-imu: the tip IMU process (BNO055 over UART, or the simulator's raw IMU).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "vine/io/process_configs.hpp"
#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/app/process_main.hpp"
#include "vine/demand.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-imu: BNO055 gravity in the camera frame on VINE_IMU (100 Hz)"};
  std::string config_path = "config/imu.yaml", lcm_url;
  cli.add_option("--config", config_path, "IMU YAML")->capture_default_str();
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  std::string key_file;
  cli.add_option("--key-file", key_file, vine::app::kKeyFileHelp);
  return vine::app::runMain("vine-imu", cli, argc, argv, [&] {
    const vine::io::ImuProcessConfig config = vine::io::loadImuConfig(config_path);
    std::cout << "# vine-imu effective config (" << config_path << ")\n" << vine::io::imuYamlText(config)
              << "lcm_url: " << vine::bus::resolveLcmUrl(lcm_url) << std::endl;
    vine::app::ProcessBus process_bus(lcm_url, vine::app::resolveKeyFile(key_file, config.bus.key_file),
                                      config.bus.authentication);
    std::cout << "bus: " << process_bus.describe() << std::endl;
    vine::bus::MessageBus& bus = process_bus.bus();
    std::unique_ptr<vine::nodes::ImuSource> source;
    if (config.backend == "bno055") {
      source = std::make_unique<vine::nodes::Bno055Source>(config.serial.device, config.serial.baud);
    } else {
      source = std::make_unique<vine::nodes::SimImuSource>(bus);
    }
    vine::nodes::ImuNode node(config.imu, bus, *source);
    vine::app::installStopSignals();
    // Poll the chip faster than the publish rate so a request/response fits in each period.
    vine::app::LoopOptions loop;
    loop.rate_hz = 4.0 * config.imu.publish_rate_hz;
    // The chip's serial errors are not bus messages: added to the bus's drops.
    loop.health = {"vine-imu", [&] { return config.backend == "bno055" ? source->errors() : 0; },
                   [&] { return std::string(node.published() == 0 ? "waiting" : "ok"); }};
    const auto stats = vine::app::runLoop(bus, loop, [&](std::int64_t now) { node.step(now); });
    std::cout << "vine-imu: stopped after " << stats.ticks << " ticks, " << node.published()
              << " samples, " << source->errors() << " errors" << std::endl;
  });
}
