// `vine hardware check` against the fake valve board and fake BNO055 (pseudo-terminals,
// stepped in real time): passes on healthy fakes; reports a dead valve, a swapped sensor
// and a leak that the fake board is told to simulate.
#include <gtest/gtest.h>

#include <iostream>

#include "support/fake_bno055.hpp"
#include "support/fake_pneumatics.hpp"
#include "support/run_command.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/tools/hardware_check.hpp"

namespace vine {
namespace {

struct HardwareRig {
  testing::FakeValveBoard board;
  testing::FakeBno055 imu;
  std::string dir = testing::makeTemporaryDirectory("hw");

  testing::CommandResult check() {
    testing::writeFile(dir + "/valves.yaml", "robot: " + std::string(VINE_SOURCE_DIR) +
                                                 "/config/robot.yaml\nbackend: serial\nserial: {device: " +
                                                 board.devicePath() + ", baud: 115200}\n");
    testing::writeFile(dir + "/imu.yaml", "backend: bno055\nserial: {device: " + imu.devicePath() + ", baud: 115200}\n");
    board.startRealTime();
    imu.startRealTime();
    testing::CommandResult r = testing::runCommand(std::string(VINE_CLI) + " hardware check --valves-config " + dir +
                                                   "/valves.yaml --imu-config " + dir + "/imu.yaml --leak-window-s 0.5");
    board.stopRealTime();
    imu.stopRealTime();
    return r;
  }
};

bool has(const std::string& out, const std::string& line_part) { return out.find(line_part) != std::string::npos; }

TEST(HardwareCheck, PassesOnHealthyFakes) {
  HardwareRig rig;
  const testing::CommandResult r = rig.check();
  EXPECT_EQ(r.exit_status, 0) << r.out << r.err;
  EXPECT_TRUE(has(r.out, "PASS  valve sPAM 2: +")) << r.out;
  EXPECT_TRUE(has(r.out, "PASS  leak main tube")) << r.out;
  EXPECT_TRUE(has(r.out, "PASS  IMU rate")) << r.out;
  EXPECT_TRUE(has(r.out, "SKIP  camera")) << r.out;
  EXPECT_TRUE(has(r.out, "hardware check: PASS")) << r.out;
  EXPECT_EQ(rig.board.zeroRequests(), 1);
  EXPECT_LT(rig.board.plant.pressure_kpa[0], 1.0);  // left vented
}

TEST(HardwareCheck, ReportsDeadValveSwappedSensorAndLeak) {
  HardwareRig rig;
  rig.board.plant.dead_valve = 0;
  rig.board.plant.swapped_sensors = {1, 2};
  rig.board.plant.leak_per_s[3] = 0.5;
  double max_seen = 0.0;
  const testing::CommandResult r = rig.check();
  for (double p : rig.board.plant.pressure_kpa) max_seen = std::max(max_seen, p);
  EXPECT_EQ(r.exit_status, 1) << r.out << r.err;
  std::cout << r.out;
  EXPECT_TRUE(has(r.out, "FAIL  valve sPAM 1: no response")) << r.out;
  EXPECT_TRUE(has(r.out, "FAIL  valve sPAM 2: its sensor did not answer; sensor of sPAM 3 did")) << r.out;
  EXPECT_TRUE(has(r.out, "FAIL  leak main tube")) << r.out;
  EXPECT_TRUE(has(r.out, "hardware check: FAIL")) << r.out;
}

// The check's work called directly (tools/hardware_check.hpp), as the command calls it.
TEST(HardwareCheck, TheLibraryFunctionNamesEachItemAndTheDeadValve) {
  HardwareRig rig;
  rig.board.plant.dead_valve = 0;
  testing::writeFile(rig.dir + "/valves.yaml", "robot: " + std::string(VINE_SOURCE_DIR) +
                                                   "/config/robot.yaml\nbackend: serial\nserial: {device: " +
                                                   rig.board.devicePath() + ", baud: 115200}\n");
  tools::HardwareCheckOptions o;
  o.valves = io::loadValvesConfig(rig.dir + "/valves.yaml");
  o.check_imu = false;
  o.leak_window_s = 0.5;
  rig.board.startRealTime();
  const std::vector<tools::CheckItem> items = tools::runHardwareCheck(o);
  rig.board.stopRealTime();
  auto item = [&](const std::string& name) {
    for (const tools::CheckItem& i : items) {
      if (i.name.rfind(name, 0) == 0) return i;
    }
    return tools::CheckItem{"MISSING", name, ""};
  };
  EXPECT_EQ(item("valve sPAM 1").status, "FAIL");
  EXPECT_EQ(item("valve sPAM 1").detail.rfind("no response", 0), 0u) << item("valve sPAM 1").detail;
  EXPECT_EQ(item("valve sPAM 2").status, "PASS") << item("valve sPAM 2").detail;
  EXPECT_EQ(item("IMU").status, "SKIP");
  EXPECT_EQ(item("camera").status, "SKIP");
}

TEST(HardwareCheck, NoBoardFailsClearly) {
  const std::string dir = testing::makeTemporaryDirectory("hw_none");
  testing::writeFile(dir + "/valves.yaml", "robot: " + std::string(VINE_SOURCE_DIR) +
                                               "/config/robot.yaml\nbackend: serial\nserial: {device: /dev/nonexistent-board}\n");
  const testing::CommandResult r = testing::runCommand(std::string(VINE_CLI) + " hardware check --no-imu --valves-config " + dir + "/valves.yaml");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(has(r.err, "/dev/nonexistent-board: cannot open serial port")) << r.err;
}

}  // namespace
}  // namespace vine
