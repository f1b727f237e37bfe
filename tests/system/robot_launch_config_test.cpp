// config/launch/robot.yaml and config/robot/ load and validate as the processes would load
// them (their own loaders), and describe the robot: valves on the serial board with a link
// budget that fits, the BNO055 on its UART, the tracker on V4L2 at the camera file's size,
// the servo, the logger.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cstdlib>
#include <fstream>

#include "vine/launcher/launcher.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/visp/feature_tracker.hpp"
#include "vine/visp/frame_source.hpp"
#include "vine/nodes/serial_valve_backend.hpp"

namespace vine {
namespace {

const std::string kRoot = VINE_SOURCE_DIR;

// The value after `option` in a process's command ("" if absent).
std::string option(const launcher::ProcessSpec& p, const std::string& name) {
  const auto it = std::find(p.command.begin(), p.command.end(), name);
  return it != p.command.end() && it + 1 != p.command.end() ? *(it + 1) : "";
}

const launcher::ProcessSpec& process(const launcher::LaunchConfig& c, const std::string& name) {
  for (const launcher::ProcessSpec& p : c.processes) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no process " + name);
}

TEST(RobotLaunch, LoadsAndEveryProcessConfigValidates) {
  std::filesystem::current_path(kRoot);  // the launch file's paths are relative to the repository
  const launcher::LaunchConfig c = launcher::loadLaunchConfig("config/launch/robot.yaml");
  ASSERT_EQ(c.processes.size(), 4u);
  EXPECT_TRUE(c.log_enabled);

  const launcher::ProcessSpec& valves = process(c, "valves");
  EXPECT_EQ(valves.command[0], "vine-valves");
  EXPECT_EQ(valves.restart, launcher::RestartPolicy::kAlways);
  const io::ValvesProcessConfig v = io::loadValvesConfig(option(valves, "--config"));
  EXPECT_EQ(v.backend, "serial");
  EXPECT_EQ(v.serial.device, "/dev/vine-valves");
  const nodes::SerialLinkBudget budget = nodes::valveLinkBudget(v.serial.baud, v.controller.loop_rate_hz);
  EXPECT_TRUE(budget.fits()) << budget.describe();
  EXPECT_LT(budget.worstUtilization(), 0.25) << budget.describe();
  EXPECT_EQ(v.controller.limits.max_pressure_kpa, 13.8);

  const io::ImuProcessConfig imu = io::loadImuConfig(option(process(c, "imu"), "--config"));
  EXPECT_EQ(imu.backend, "bno055");
  EXPECT_EQ(imu.serial.device, "/dev/vine-imu");

  const launcher::ProcessSpec& tracker = process(c, "tracker");
  const visp::SourceSpec source = visp::parseSourceSpec(option(tracker, "--source"));
  EXPECT_EQ(source.kind, visp::SourceSpec::Kind::kV4l2);
  EXPECT_EQ(source.path, "/dev/vine-camera");
  EXPECT_NO_THROW(visp::parseTrackerKind(option(tracker, "--tracker")));
  const KannalaBrandtCamera camera = visp::loadCameraYaml(option(tracker, "--camera"));
  EXPECT_EQ(camera.width, 640u);
  EXPECT_EQ(camera.height, 480u);

  const launcher::ProcessSpec& servo = process(c, "servo");
  EXPECT_EQ(option(servo, "--camera"), option(tracker, "--camera"));  // one camera file
  const RobotParameters robot = io::loadRobotYaml(option(servo, "--robot"));
  EXPECT_NO_THROW(io::loadServoYaml(option(servo, "--config"), robot));
  EXPECT_EQ(robot.limits.max_pressure_kpa, v.controller.limits.max_pressure_kpa);  // the servo's robot is the valves'
}

TEST(RobotLaunch, TheValvesAndImuBringUpUsesTheRobotsHardwareConfigs) {
  std::filesystem::current_path(kRoot);
  const launcher::LaunchConfig c = launcher::loadLaunchConfig("config/launch/valves_imu.yaml");
  EXPECT_EQ(io::loadValvesConfig(option(process(c, "valves"), "--config")).backend, "serial");
  EXPECT_EQ(io::loadImuConfig(option(process(c, "imu"), "--config")).backend, "bno055");
}

// A command element that is not a string (the fuzzer made one a map: yaml-cpp's bad
// conversion escaped without the file, line or key) is an error naming all three.
TEST(LaunchConfig, ACommandElementThatIsNotAStringNamesFileLineAndKey) {
  const std::string path = (std::filesystem::temp_directory_path() / "vine_launch_map_in_command.yaml").string();
  std::ofstream(path) << "processes:\n  - name: sim\n    command: [vine-sim, {scenario: x}]\n";
  try {
    launcher::loadLaunchConfig(path);
    FAIL() << "loaded a command with a map in it";
  } catch (const InvalidInput& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(":3"), std::string::npos) << what;
    EXPECT_NE(what.find("processes[0].command[1]: must be a string"), std::string::npos) << what;
  }
  std::filesystem::remove(path);
}

// A program that cannot be found is named before anything starts or is created (a child
// whose exec failed used to die unseen: a missing lcm-logger showed only as an unreadable log).
TEST(LaunchConfig, AMissingProgramIsNamedAndNothingIsStarted) {
  const std::filesystem::path logs = std::filesystem::temp_directory_path() / "vine_launch_missing_program";
  std::filesystem::remove_all(logs);
  launcher::LaunchConfig config;
  config.log_directory = logs.string();
  config.run_name = "run";
  config.duration_s = 1.0;
  config.processes.push_back(launcher::ProcessSpec{"sim", {"/bin/true"}});
  config.processes.push_back(launcher::ProcessSpec{"servo", {"vine-no-such-program"}});
  const std::string empty_dir = (logs.parent_path() / "vine_launch_no_tools").string();
  std::filesystem::create_directories(empty_dir);
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", empty_dir.c_str(), 1);  // an lcm-logger installed system-wide is not found either
  for (const bool log : {false, true}) {
    config.log_enabled = log;
    if (log) config.processes.pop_back();  // then the logger is the one missing (not in either folder)
    try {
      launcher::runLaunch(config, empty_dir, empty_dir, [] { return true; });
      FAIL() << "launched without " << (log ? "lcm-logger" : "vine-no-such-program");
    } catch (const InvalidInput& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find(log ? "'lcm-logger'" : "'vine-no-such-program'"), std::string::npos) << what;
      EXPECT_NE(what.find(empty_dir), std::string::npos) << what;
    }
    EXPECT_FALSE(std::filesystem::exists(logs)) << "the run folder was created";
  }
  setenv("PATH", path.c_str(), 1);
}

}  // namespace
}  // namespace vine
