// The whole system in lockstep on config/scenarios/target_lost_reacquired.yaml: the light is
// hidden for 1.5 s while the servo steers to it; the servo must hold its set-point while the
// target is lost (TARGET_LOST) and resume when it is back, and the robot must still reach it.
#include <gtest/gtest.h>

#include "vine/bus/typed_channel.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/lockstep_system.hpp"
#include "vine/nodes/recorded_run.hpp"

namespace vine {
namespace {

const std::string kSource = VINE_SOURCE_DIR;

TEST(LockstepLostTarget, ServoHoldsWhileTheTargetIsHiddenAndReachesItAfterwards) {
  const sim::Scenario scenario = sim::loadScenarioYaml(kSource + "/config/scenarios/target_lost_reacquired.yaml");
  ASSERT_EQ(scenario.targets.size(), 1u);
  ASSERT_EQ(scenario.targets[0].hidden_intervals.size(), 1u);
  const sim::TimeInterval hidden = scenario.targets[0].hidden_intervals[0];
  nodes::LockstepOptions options;
  options.servo = io::loadServoYaml(kSource + "/config/servo.yaml", scenario.robot);
  options.servo_period_us = 10000;  // 100 Hz, as vine-servo runs
  nodes::LockstepSystem system(scenario, options);
  const nodes::RunSummary summary = system.run();
  ASSERT_GT(summary.calibration_s, 0.0);

  bus::ChannelCounters counters;
  std::vector<vine_lcm::servo_status_t> statuses;
  for (const nodes::RecordedMessage& m : system.recorded()) {
    if (m.channel != bus::channels::kServoStatus) continue;
    if (auto s = bus::decodeChecked<vine_lcm::servo_status_t>(m.bytes.data(), m.bytes.size(), counters)) statuses.push_back(*s);
  }
  ASSERT_FALSE(statuses.empty());
  // Scenario time (hidden intervals and target times count from the end of the calibration).
  const auto time_s = [&](const vine_lcm::servo_status_t& s) {
    return (s.utime - options.start_utime) * 1e-6 - summary.calibration_s;
  };
  const double timeout_s = options.servo.target_lost_timeout_s;
  const vine_lcm::servo_status_t* first_lost = nullptr;
  bool servoing_before = false, servoing_after = false;
  for (const vine_lcm::servo_status_t& s : statuses) {
    const double t = time_s(s);
    const bool steering = s.state == vine_lcm::servo_status_t::STATE_SERVOING || s.state == vine_lcm::servo_status_t::STATE_ALIGNED;
    if (t < hidden.from_s) servoing_before |= steering;
    if (t > hidden.to_s + 0.5) servoing_after |= steering;
    if (t < hidden.from_s + timeout_s + 0.1 || t >= hidden.to_s) continue;
    // Lost: the state says so and the set-point is held, unchanged, until the light is back.
    EXPECT_EQ(s.state, vine_lcm::servo_status_t::STATE_TARGET_LOST) << "t = " << t;
    if (!first_lost) first_lost = &s;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(s.commanded_spam_pressure_kpa[i], first_lost->commanded_spam_pressure_kpa[i]) << "t = " << t;
    }
  }
  ASSERT_NE(first_lost, nullptr);
  EXPECT_TRUE(servoing_before);
  EXPECT_TRUE(servoing_after) << "the servo did not resume after re-acquisition";
  ASSERT_EQ(summary.targets.size(), 1u);
  EXPECT_TRUE(summary.targets[0].reached) << "closest approach " << summary.targets[0].closest_approach_m << " m";
  EXPECT_GT(summary.targets[0].time_s, hidden.to_s);

  // The summary `vine demo` makes from a multi-process run's log agrees with the lockstep one
  // (scenario times from the calibration result; truth sampled at 30 Hz).
  const nodes::RunSummary from_log = nodes::summarizeRecording(system.recorded(), scenario);
  ASSERT_EQ(from_log.targets.size(), 1u);
  EXPECT_TRUE(from_log.targets[0].reached);
  EXPECT_NEAR(from_log.targets[0].time_s, summary.targets[0].time_s, 0.05);
  EXPECT_NEAR(from_log.calibration_s, summary.calibration_s, 0.05);
  EXPECT_TRUE(from_log.calibration_ok);
}

}  // namespace
}  // namespace vine
