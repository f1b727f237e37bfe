// config/launch/robot.yaml and config/robot/ load and validate as the processes would load
// them (their own loaders), and describe the robot: valves on the serial board with a link
// budget that fits, the BNO055 on its UART, the tracker on V4L2 at the camera file's size,
// the servo, the logger.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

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

// A launcher killed outright (SIGKILL; or SIGPIPE when the pipe it reports to closes) takes
// its processes with it instead of leaving them running unwatched.
TEST(LaunchConfig, AKilledLauncherTakesItsProcessesWithIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vine_launch_killed";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string pid_file = (dir / "child.pid").string();
  const pid_t launcher_pid = fork();
  ASSERT_GE(launcher_pid, 0);
  if (launcher_pid == 0) {
    std::ofstream quiet("/dev/null");
    launcher::LaunchConfig config;
    config.log_enabled = false;
    config.log_directory = (dir / "runs").string();
    config.report = &quiet;
    config.processes.push_back(
        launcher::ProcessSpec{"sleeper", {"/bin/sh", "-c", "echo $$ > " + pid_file + "; exec sleep 30"}});
    launcher::runLaunch(config, "", "", [] { return true; });
    _exit(0);
  }
  pid_t child = 0;
  for (int k = 0; k < 200 && child <= 0; ++k) {  // up to 10 s for the child to start
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream(pid_file) >> child;
  }
  ASSERT_GT(child, 0) << "the launched process never started";
  kill(launcher_pid, SIGKILL);
  waitpid(launcher_pid, nullptr, 0);
  const auto alive = [child] {  // a zombie not yet reaped by init counts as gone
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string pid_text, name, state;
    return static_cast<bool>(stat >> pid_text >> name >> state) && state != "Z";
  };
  bool gone = false;
  for (int k = 0; k < 100 && !gone; ++k) {  // up to 5 s
    gone = !alive();
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!gone) kill(child, SIGKILL);
  EXPECT_TRUE(gone) << "pid " << child << " outlived its launcher";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vine
