// Surviving a crashed process (recovery): a restarted servo resumes with the
// calibration it persisted (unless asked to recalibrate) and refuses a bad file; in the
// simulator a growth stop is not latched for ever (the scenario's operator resumes once the
// servo is aligned again), and the valve board's own watchdog vents when valve outputs stop.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "node_rigs.hpp"
#include "vine/demand.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/nodes/sim_node.hpp"

namespace vine::testing {
namespace {

std::string freshCalibrationPath(const std::string& tag) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("vine_recovery_" + tag + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return (dir / "servo_calibration.yaml").string();
}

nodes::ServoNodeOptions persisting(const std::string& path, bool recalibrate = false) {
  nodes::ServoNodeOptions options = ServoRig::defaultOptions();
  options.calibration_path = path;
  options.recalibrate = recalibrate;
  return options;
}

bool everIn(const ServoRig& rig, std::int8_t state) {
  for (const vine_lcm::servo_status_t& s : rig.statuses) {
    if (s.state == state) return true;
  }
  return false;
}

TEST(Recovery, ARestartedServoResumesWithThePersistedCalibrationWithoutStrokes) {
  const std::string path = freshCalibrationPath("resume");
  servo::ImageJacobian calibrated;
  {
    ServoRig first(persisting(path));
    EXPECT_FALSE(first.node.resumedCalibration());  // no file yet: it calibrates
    first.designate(0, Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(first.calibrate());
    calibrated = first.node.controller().calibration()->D_p_s;
    first.frames(3);
    ASSERT_TRUE(std::filesystem::exists(path));
  }  // the servo dies

  ServoRig restarted(persisting(path));  // the launcher starts it again
  ASSERT_TRUE(restarted.node.resumedCalibration());
  ASSERT_TRUE(restarted.node.controller().calibration());
  EXPECT_EQ(restarted.node.controller().calibration()->D_p_s, calibrated);  // round-trip exact
  restarted.designate(0, servo::testing::directionOffAxis(6.0 * M_PI / 180.0, 0.7));  // the latched designation
  restarted.frames(90);
  EXPECT_FALSE(everIn(restarted, vine_lcm::servo_status_t::STATE_CALIBRATING));
  EXPECT_TRUE(everIn(restarted, vine_lcm::servo_status_t::STATE_SERVOING));
  EXPECT_LT(restarted.currentErrorDeg(), 1.0);  // and it servos with it
}

TEST(Recovery, RecalibrateIgnoresThePersistedCalibrationAndOverwritesIt) {
  const std::string path = freshCalibrationPath("recalibrate");
  std::int64_t first_utime = 0;
  {
    ServoRig first(persisting(path));
    first.designate(0, Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(first.calibrate());
    first_utime = first.node.controller().calibration()->utime_us;
    first.frames(1);
  }
  ServoRig again(persisting(path, /*recalibrate=*/true));
  EXPECT_FALSE(again.node.resumedCalibration());
  EXPECT_FALSE(again.node.controller().calibration());
  again.now_us += 10'000'000;
  again.designate(0, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(again.calibrate());
  EXPECT_TRUE(everIn(again, vine_lcm::servo_status_t::STATE_CALIBRATING));
  again.frames(1);
  ServoRig third(persisting(path));
  ASSERT_TRUE(third.node.resumedCalibration());
  EXPECT_GT(third.node.controller().calibration()->utime_us, first_utime);  // the new one on disk
}

TEST(Recovery, ABadPersistedCalibrationIsRefusedNamingTheFileAndKey) {
  const std::string path = freshCalibrationPath("bad");
  {
    ServoRig first(persisting(path));
    first.designate(0, Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(first.calibrate());
    first.frames(1);
  }
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t alpha = text.find("\nalpha:");
  ASSERT_NE(alpha, std::string::npos) << text;
  text.replace(alpha, text.find('\n', alpha + 1) - alpha, "\nalpha: -1");
  std::ofstream(path) << text;
  try {
    ServoRig refused(persisting(path));
    FAIL() << "a negative alpha was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("alpha"), std::string::npos) << e.what();
  }
}

// ---- the simulator: unlatched growth stop, board watchdog ----

struct SimRig {
  SimRig() : node(options(), scenario(), bus) {}
  static nodes::SimNodeOptions options() {
    nodes::SimNodeOptions o;
    o.publish_frames = false;
    return o;
  }
  static sim::Scenario scenario() {
    sim::Scenario s = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig19_grow_to_light.yaml");
    s.growth.start_s = 0.0;  // growing from the start
    return s;
  }
  void runFor(double seconds, const std::function<void()>& every_tick = {}) {
    const std::int64_t end = now + static_cast<std::int64_t>(seconds * 1e6);
    for (; now < end; now += 1000) {
      if (every_tick) every_tick();
      node.step(now);
      bus.dispatch(0);
    }
  }
  void growthCommand(double rate_per_s) {
    vine_lcm::growth_command_t g{};
    g.utime = now;
    g.sequence = ++sequence;
    g.rate_per_s = rate_per_s;
    bus::publish(bus, bus::channels::kGrowthCommand, g);
  }
  void servoStatus(std::int8_t state) {
    vine_lcm::servo_status_t s{};
    s.utime = now;
    s.state = state;
    bus::publish(bus, bus::channels::kServoStatus, s);
  }
  double alpha() { return node.simulator().growthState().alpha; }

  RecordingBus bus;
  nodes::SimNode node;
  std::int64_t now = 1'000'000, sequence = 0;
};

TEST(Recovery, AGrowthStopLastsUntilTheServoIsAlignedAgainThenTheScenarioGrows) {
  SimRig rig;
  rig.runFor(0.5);
  const double growing = rig.alpha();
  EXPECT_GT(growing, 0.4);
  rig.growthCommand(0.0);  // the valves' watchdog vented (a dead servo)
  rig.runFor(0.05);
  EXPECT_TRUE(rig.node.growthStopped());
  const double stopped = rig.alpha();
  rig.runFor(1.0, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_SERVOING); });  // back, not aligned
  EXPECT_EQ(rig.alpha(), stopped);
  EXPECT_TRUE(rig.node.growthStopped());
  rig.runFor(1.0, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_ALIGNED); });
  EXPECT_FALSE(rig.node.growthStopped());
  EXPECT_NEAR(rig.alpha() - stopped, 0.04 * 1.0, 0.004);  // the scenario's rate again
  EXPECT_EQ(rig.node.growthStops(), 1);
  EXPECT_EQ(rig.node.growthResumes(), 1);
}

TEST(Recovery, AStopWhileAlignedWaitsForTheNextAlignment) {
  SimRig rig;
  rig.runFor(0.2, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_ALIGNED); });
  rig.growthCommand(0.0);
  rig.runFor(0.5, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_ALIGNED); });  // an alignment before the stop
  EXPECT_TRUE(rig.node.growthStopped());
  rig.runFor(0.2, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_TARGET_LOST); });
  rig.runFor(0.2, [&] { rig.servoStatus(vine_lcm::servo_status_t::STATE_ALIGNED); });
  EXPECT_FALSE(rig.node.growthStopped());
}

TEST(Recovery, TheBoardWatchdogClosesTheFillsAndOpensTheVentsWhenValveOutputsStop) {
  SimRig rig;
  auto fill = [&] {
    vine_lcm::valve_output_t v{};
    v.utime = rig.now;
    v.spam_valve[0] = 1.0;  // filling sPAM 1 as hard as it goes
    bus::publish(rig.bus, bus::channels::kValveOutput, v);
  };
  rig.runFor(0.3, fill);
  const double at_stop_kpa = rig.node.simulator().sensorPressures().spam_kpa[0];
  EXPECT_GT(at_stop_kpa, 1.0);
  rig.runFor(0.09);  // under the board's 100 ms
  EXPECT_FALSE(rig.node.boardWatchdogTripped());
  rig.runFor(0.5);  // the host is dead
  EXPECT_TRUE(rig.node.boardWatchdogTripped());
  EXPECT_LT(rig.node.simulator().sensorPressures().spam_kpa[0], 0.5 * at_stop_kpa);  // venting, not filling on
  rig.runFor(0.01, fill);  // the host is back
  EXPECT_FALSE(rig.node.boardWatchdogTripped());
}

}  // namespace
}  // namespace vine::testing
