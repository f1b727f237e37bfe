// `vine hardware check`.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/hardware_check.hpp"
#include "vine/demand.hpp"

namespace vine::cli {

void addHardwareCommands(CLI::App& app) {
  CLI::App* hardware = app.add_subcommand("hardware", "Checks of the robot's hardware");
  hardware->require_subcommand(1);
  auto valves_config = std::make_shared<std::string>("config/valves.yaml");
  auto imu_config = std::make_shared<std::string>("config/imu.yaml");
  auto o = std::make_shared<tools::HardwareCheckOptions>();
  auto no_imu = std::make_shared<bool>(false);
  CLI::App* check = hardware->add_subcommand(
      "check", "Zero the sensors, step each valve a little and confirm its own sensor answers (and no other), "
               "measure leaks, check the IMU and the camera. PASS/FAIL per item; exit 1 on any FAIL.");
  check->add_option("--valves-config", *valves_config, "Valve controller YAML (serial device, limits)")->capture_default_str();
  check->add_option("--imu-config", *imu_config, "IMU YAML (serial device)")->capture_default_str();
  check->add_flag("--no-imu", *no_imu, "Skip the IMU");
  check->add_option("--camera", o->camera_device, "V4L2 camera device to time (e.g. /dev/video0)");
  check->add_option("--step-kpa", o->step_kpa, "Pressure step of each valve test")->capture_default_str()->check(CLI::PositiveNumber);
  check->add_option("--leak-window-s", o->leak_window_s, "Valve closed this long for the leak test")->capture_default_str()->check(CLI::PositiveNumber);
  check->add_option("--leak-threshold", o->leak_threshold_kpa_per_s, "Largest acceptable decay [kPa/s]")->capture_default_str()->check(CLI::PositiveNumber);
  check->callback([=] {
    o->valves = io::loadValvesConfig(*valves_config);
    o->check_imu = !*no_imu;
    if (o->check_imu) o->imu = io::loadImuConfig(*imu_config);
    const std::vector<tools::CheckItem> items = tools::runHardwareCheck(*o);
    int failures = 0;
    for (const tools::CheckItem& item : items) {
      std::cout << item.status << "  " << item.name << ": " << item.detail << std::endl;
      failures += item.status == "FAIL";
    }
    std::cout << "hardware check: " << (failures ? "FAIL" : "PASS") << " (" << items.size() << " items, " << failures
              << " failed)" << std::endl;
    if (failures) throw CheckFailed();
  });
}

}  // namespace vine::cli
