// The configuration layer (io/): one description per config struct reads, writes and names
// the keys; errors carry the file, the line, the key and the problem as parts (YamlError).
#include <gtest/gtest.h>

#include <algorithm>

#include "support/run_command.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/io/strict_yaml.hpp"

namespace vine {
namespace {

const std::string kRoot = VINE_SOURCE_DIR;

// The error a loader throws for `path`, as its structured parts.
template <typename Load>
io::YamlError errorOf(Load load) {
  try {
    load();
  } catch (const io::YamlError& e) {
    return e;
  }
  ADD_FAILURE() << "no YamlError";
  return io::YamlError("", 0, "", "");
}

std::string valvesFile(const std::string& dir, const std::string& extra) {
  const std::string path = dir + "/valves.yaml";
  testing::writeFile(path, "robot: " + kRoot + "/config/robot.yaml\n" + extra);
  return path;
}

TEST(ConfigFiles, ValidationErrorNamesTheLineOfANestedKey) {
  // On main the watchdog's error named "vent_after_ms", which is not the file's key
  // (watchdog.vent_after_ms), and lost its line: "valves.yaml: vent_after_ms: ...".
  const std::string dir = testing::makeTemporaryDirectory("config_files");
  const std::string path = valvesFile(dir, "backend: sim\nwatchdog:\n  hold_after_ms: 200\n  vent_after_ms: 100\n");
  try {
    io::loadValvesConfig(path);
    FAIL() << "accepted vent_after_ms < hold_after_ms";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), path + ":5: watchdog.vent_after_ms: must be > watchdog.hold_after_ms");
  }
}

TEST(ConfigFiles, ErrorsAreStructured) {
  const std::string dir = testing::makeTemporaryDirectory("config_files");
  const io::YamlError e = errorOf([&] { io::loadValvesConfig(valvesFile(dir, "spam_gains:\n  kp_per_kpa: -1\n")); });
  EXPECT_EQ(e.source(), dir + "/valves.yaml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.keyPath(), "spam_gains.kp_per_kpa");
  EXPECT_EQ(e.problem(), "must be finite and > 0");
  // A problem found while reading has its parts too.
  const io::YamlError cpu = errorOf([&] { io::loadValvesConfig(valvesFile(dir, "cpu: many\n")); });
  EXPECT_EQ(cpu.line(), 2);
  EXPECT_EQ(cpu.keyPath(), "cpu");
  EXPECT_EQ(cpu.problem(), "'many' is not a number");
  // A key the description does not have, with the one meant.
  const io::YamlError typo = errorOf([&] { io::loadValvesConfig(valvesFile(dir, "watchdog:\n  hold_after_msec: 5\n")); });
  EXPECT_EQ(typo.line(), 3);
  EXPECT_EQ(typo.problem(), "unknown key 'watchdog.hold_after_msec' (did you mean 'hold_after_ms'?)");
}

TEST(ConfigFiles, DefaultedKeyErrorsNameTheEnclosingKeysLine) {
  // serial.baud keeps its default (115200), too slow for a 5 kHz loop: the error is about a
  // key the file does not have, so it names the line of the nearest key it has (serial).
  const std::string dir = testing::makeTemporaryDirectory("config_files");
  const io::YamlError e = errorOf([&] {
    io::loadValvesConfig(valvesFile(dir, "backend: serial\nloop_rate_hz: 5000\nserial:\n  device: /dev/null\n"));
  });
  EXPECT_EQ(e.keyPath(), "serial.baud");
  EXPECT_EQ(e.line(), 5);  // where the serial map begins
}

TEST(ConfigFiles, ProcessConfigsEchoAndReadBack) {
  const std::string dir = testing::makeTemporaryDirectory("config_files");
  io::ValvesProcessConfig valves = io::loadValvesConfig(kRoot + "/config/valves.yaml");
  valves.controller.hold_after_ms = 123.25;
  valves.controller.spam_gains.ki_per_kpa_s = 0.125;
  valves.serial.device = "/dev/tty: odd";  // a string YAML must quote
  valves.bus.key_file = "";
  testing::writeFile(dir + "/valves.yaml", io::valvesYamlText(valves));
  const io::ValvesProcessConfig back = io::loadValvesConfig(dir + "/valves.yaml");
  EXPECT_EQ(back.robot_path, valves.robot_path);
  EXPECT_EQ(back.backend, valves.backend);
  EXPECT_EQ(back.serial.device, valves.serial.device);
  EXPECT_EQ(back.controller.hold_after_ms, 123.25);
  EXPECT_EQ(back.controller.spam_gains.ki_per_kpa_s, 0.125);
  EXPECT_EQ(io::valvesYamlText(back), io::valvesYamlText(valves));

  io::ImuProcessConfig imu = io::loadImuConfig(kRoot + "/config/imu.yaml");
  imu.imu.R_CameraImu_rpy_deg = Eigen::Vector3d(1.5, -2.0, 0.1);
  imu.bus.key_file = "";
  testing::writeFile(dir + "/imu.yaml", io::imuYamlText(imu));
  const io::ImuProcessConfig imu_back = io::loadImuConfig(dir + "/imu.yaml");
  EXPECT_EQ(imu_back.imu.R_CameraImu_rpy_deg, imu.imu.R_CameraImu_rpy_deg);
  EXPECT_EQ(io::imuYamlText(imu_back), io::imuYamlText(imu));
}

TEST(ConfigFiles, EveryKeyValidationNamesIsDescribed) {
  // validate() spells its keys in libvine; the description spells them for the files. Each
  // key a validation error names must be one the description reads, or it would get no line.
  const std::vector<std::string> keys = io::servoYamlKeys();
  const auto described = [&](const std::string& key) { return std::find(keys.begin(), keys.end(), key) != keys.end(); };
  EXPECT_TRUE(described("gains.kd_tuned"));
  EXPECT_TRUE(described("desired_feature_px"));
  const RobotParameters robot = RobotParameters::paperDefault();
  const std::vector<std::pair<std::string, std::function<void(servo::ServoOptions&)>>> breaks = {
      {"gains", [](servo::ServoOptions& o) { o.gains.kd_tuned = -1; }},
      {"law", [](servo::ServoOptions& o) { o.law.control_period_s = 0; }},
      {"rate", [](servo::ServoOptions& o) { o.rate.max_gap_s = 0; }},
      {"spin", [](servo::ServoOptions& o) { o.spin.imu_timeout_s = 0; }},
      {"waypoints", [](servo::ServoOptions& o) { o.waypoints.aligned_dwell_s = -1; }},
      {"search", [](servo::ServoOptions& o) { o.search.steady_time_s = -1; }},
      {"calibration", [](servo::ServoOptions& o) { o.calibration.window_samples = 1; }},
      {"online_jacobian", [](servo::ServoOptions& o) { o.online_jacobian.forgetting = 0; }},
      {"top", [](servo::ServoOptions& o) { o.manual_timeout_s = 0; }},
  };
  for (const auto& [what, breakOptions] : breaks) {
    servo::ServoOptions options;
    breakOptions(options);
    try {
      options.validate(robot);
      ADD_FAILURE() << what << ": accepted";
    } catch (const ConfigError& e) {
      EXPECT_TRUE(described(e.keyPath())) << what << ": " << e.keyPath();
    }
  }
}

}  // namespace
}  // namespace vine
