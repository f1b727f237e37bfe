// The simulator node: a held scenario (the servo's start-up calibration) does not run the
// operator's script; the script's times count from the release.
#include <gtest/gtest.h>

#include "node_rigs.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/nodes/sim_node.hpp"

namespace vine::testing {
namespace {

// Fig. 17's scene on a recording bus, without camera frames.
struct Fig17Rig {
  sim::Scenario scenario = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig17_step_15deg.yaml");
  RecordingBus bus;
  nodes::SimNodeOptions options = [] {
    nodes::SimNodeOptions o;
    o.publish_frames = false;
    return o;
  }();
  nodes::SimNode node{options, scenario, bus};
};

TEST(SimNode, AHeldScenarioStartsItsClockOnRelease) {
  // Fig. 17: light B is designated at t = 1 s; Fig. 19's growth starts at t = 1 s.
  sim::Scenario scenario = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig17_step_15deg.yaml");
  scenario.growth.initial_alpha = 0.5;
  scenario.growth.rate_per_s = 0.04;
  scenario.growth.start_s = 1.0;
  RecordingBus bus;
  nodes::SimNodeOptions options;
  options.publish_frames = false;
  nodes::SimNode node(options, scenario, bus);
  std::vector<std::pair<std::int64_t, int>> designations;  // new ones (a latched repeat keeps its sequence)
  std::int64_t last_sequence = -1;
  bus::Subscription<vine_lcm::designation_t> designated(bus, bus::channels::kDesignation, [&](const vine_lcm::designation_t& d) {
    if (d.sequence != last_sequence) designations.emplace_back(d.utime, d.target_id);
    last_sequence = d.sequence;
  });
  const std::int64_t t0 = 1'000'000;
  std::int64_t now = t0;
  auto runUntil = [&](double t_s) {
    for (; now <= t0 + static_cast<std::int64_t>(t_s * 1e6); now += 1000) {
      node.step(now);
      bus.dispatch(0);
    }
  };
  node.holdScenario(true);
  runUntil(3.0);  // 3 s held: no growth, no switch
  EXPECT_EQ(node.scenarioOperator().designatedTarget(), 0);
  EXPECT_EQ(node.simulator().growthState().alpha, 0.5);
  ASSERT_EQ(designations.size(), 1u);
  EXPECT_EQ(designations[0].second, 0);
  node.holdScenario(false);
  runUntil(3.9);  // 0.9 s of scenario time
  EXPECT_EQ(node.scenarioOperator().designatedTarget(), 0);
  EXPECT_EQ(node.simulator().growthState().alpha, 0.5);
  runUntil(5.0);  // 2 s of scenario time
  EXPECT_EQ(node.scenarioOperator().designatedTarget(), 1);
  ASSERT_EQ(designations.size(), 2u);
  EXPECT_NEAR((designations[1].first - t0) * 1e-6, 4.0, 0.002);  // 1 s after the release
  EXPECT_NEAR(node.simulator().growthState().alpha, 0.5 + 0.04 * 1.0, 0.002);
}

// The servo repeats its hold and release words (bus/growth_words.hpp): the simulator applies
// each once, so a repeated hold does not undo the operator's newer rate, and a restarted
// servo's words (its sequence from 1 again) are obeyed.
TEST(SimNode, AppliesEachGrowthWordOnceAndTheOperatorsNewerRateStands) {
  Fig17Rig rig;
  RecordingBus& bus = rig.bus;
  nodes::SimNode& node = rig.node;
  std::int64_t now = 1'000'000;
  const auto send = [&](std::int64_t sequence, std::int8_t kind, double rate_per_s = 0.0) {
    vine_lcm::growth_command_t g{};
    g.utime = now;
    g.sequence = sequence;
    g.kind = kind;
    g.rate_per_s = rate_per_s;
    bus::publish(bus, bus::channels::kGrowthCommand, g);
    node.step(now += 1000);
    bus.dispatch(0);
  };
  using G = vine_lcm::growth_command_t;
  send(1, G::KIND_HOLD);
  EXPECT_TRUE(node.growthHeld());
  send(50, G::KIND_RATE, 0.03);  // the operator grows the robot anyway: the hold is lifted
  EXPECT_FALSE(node.growthHeld());
  send(1, G::KIND_HOLD);  // the servo's repeat of its hold: not applied again
  EXPECT_FALSE(node.growthHeld());
  send(2, G::KIND_HOLD);  // a new hold (the next calibration attempt)
  EXPECT_TRUE(node.growthHeld());
  send(3, G::KIND_RELEASE);
  send(3, G::KIND_RELEASE);
  EXPECT_FALSE(node.growthHeld());
  send(1, G::KIND_HOLD);  // a restarted servo's first word
  EXPECT_TRUE(node.growthHeld());
}

// A refusal releases the held scenario only when the servo does not calibrate again at once:
// a retry (STATE_CALIBRATING within SimNode::kRetryWait_s) keeps it held until its result.
TEST(SimNode, ARefusalReleasesTheScenarioOnlyIfNoRetryFollows) {
  Fig17Rig rig;
  rig.node.holdScenario(true);
  std::int64_t now = 1'000'000;
  std::int8_t state = vine_lcm::servo_status_t::STATE_CALIBRATING;
  auto runFor = [&](double seconds) {
    for (const std::int64_t end = now + static_cast<std::int64_t>(seconds * 1e6); now < end; now += 1000) {
      vine_lcm::servo_status_t m{};
      m.utime = now;
      m.state = state;
      if (now % 10'000 == 0) bus::publish(rig.bus, bus::channels::kServoStatus, m);
      rig.node.step(now);
      rig.bus.dispatch(0);
    }
  };
  runFor(0.5);
  rig.node.onCalibrationResult(false);  // refused, and tried again at once
  state = vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED;
  runFor(0.1);
  state = vine_lcm::servo_status_t::STATE_CALIBRATING;
  runFor(2.0);
  EXPECT_TRUE(rig.node.scenarioHeld());
  rig.node.onCalibrationResult(false);  // refused for good: no new attempt
  state = vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED;
  runFor(0.9);
  EXPECT_TRUE(rig.node.scenarioHeld());
  runFor(0.2);
  EXPECT_FALSE(rig.node.scenarioHeld());

  Fig17Rig accepted;
  accepted.node.holdScenario(true);
  accepted.node.onCalibrationResult(true);
  EXPECT_FALSE(accepted.node.scenarioHeld());
}

// The operator clicks the target again while the servo has lost it (every
// redesignate_after_s, a new sequence at the target's pixel now), and not while it servos.
TEST(SimNode, TheOperatorClicksALostTargetAgain) {
  Fig17Rig rig;
  RecordingBus& bus = rig.bus;
  nodes::SimNode& node = rig.node;
  node.holdScenario(true);  // the first target stays designated
  std::vector<vine_lcm::designation_t> clicks;  // new sequences only
  bus::Subscription<vine_lcm::designation_t> designated(bus, bus::channels::kDesignation, [&](const vine_lcm::designation_t& d) {
    if (clicks.empty() || d.sequence != clicks.back().sequence) clicks.push_back(d);
  });
  std::int64_t now = 1'000'000;
  std::int8_t state = vine_lcm::servo_status_t::STATE_SERVOING;
  auto runFor = [&](double seconds) {
    for (const std::int64_t end = now + static_cast<std::int64_t>(seconds * 1e6); now < end; now += 1000) {
      if (now % 10'000 == 0) {
        vine_lcm::servo_status_t m{};
        m.utime = now;
        m.state = state;
        bus::publish(bus, bus::channels::kServoStatus, m);
      }
      node.step(now);
      bus.dispatch(0);
    }
  };
  runFor(2.0);
  ASSERT_EQ(clicks.size(), 1u);  // the designation, nothing more while servoing
  state = vine_lcm::servo_status_t::STATE_TARGET_LOST;
  runFor(2.5);
  ASSERT_EQ(clicks.size(), 3u);  // after 1 s and 2 s of "target lost"
  EXPECT_EQ(node.redesignations(), 2);
  for (const vine_lcm::designation_t& d : clicks) {
    EXPECT_EQ(d.target_id, 0);
    EXPECT_EQ(d.kind, vine_lcm::designation_t::KIND_PIXEL);
  }
  const sim::TargetTruth truth = node.simulator().targetTruth(0);
  EXPECT_NEAR(clicks.back().pixel_uv[0], truth.pixel_uv[0], 1.0);
  EXPECT_NEAR(clicks.back().pixel_uv[1], truth.pixel_uv[1], 1.0);
  EXPECT_NEAR((clicks[2].utime - clicks[1].utime) * 1e-6, rig.options.redesignate_after_s, 0.02);
  state = vine_lcm::servo_status_t::STATE_SEARCHING;  // still lost: the clicks go on
  runFor(1.2);
  EXPECT_EQ(clicks.size(), 4u);
  state = vine_lcm::servo_status_t::STATE_SERVOING;  // found: no more
  runFor(3.0);
  EXPECT_EQ(clicks.size(), 4u);
}

}  // namespace
}  // namespace vine::testing
