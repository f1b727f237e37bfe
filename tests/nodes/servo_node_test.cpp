// The servo node on the bus against a simulated vine: tracker loss holds the commanded
// pressures (and, with stop_growth_on_loss, stops growth until the operator resumes it), and
// re-acquisition resumes servoing with s_dot restarted and no kick.
#include <gtest/gtest.h>

#include <cmath>

#include "node_rigs.hpp"

namespace vine::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool sameSetpoint(const vine_lcm::pressure_command_t& a, const vine_lcm::pressure_command_t& b) {
  for (int i = 0; i < 3; ++i) {
    if (a.spam_pressure_kpa[i] != b.spam_pressure_kpa[i]) return false;
  }
  return true;
}

double stepSize(const vine_lcm::pressure_command_t& a, const vine_lcm::pressure_command_t& b) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) sum += std::pow(b.spam_pressure_kpa[i] - a.spam_pressure_kpa[i], 2);
  return std::sqrt(sum);
}

void expectWithinLimits(const ServoRig& rig) {
  const double max_kpa = rig.plant.model().robot().limits.max_pressure_kpa;
  for (const auto& c : rig.commands) {
    for (double p : c.spam_pressure_kpa) {
      ASSERT_GE(p, 0.0);
      ASSERT_LE(p, max_kpa);
    }
  }
}

// Calibrated on a target on the axis, then stepping toward one 12 degrees off: the loss
// starts mid-motion, while pressures and s_dot are far from zero.
void startStep(ServoRig& rig) {
  rig.designate(0, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(rig.calibrate());
  rig.frames(30);
  rig.designate(1, servo::testing::directionOffAxis(12.0 * kDeg, 2.2));  // switches at once
  rig.frames(8);
  ASSERT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SERVOING);
  ASSERT_EQ(rig.statuses.back().target_id, 1);
}

TEST(ServoNode, TargetLossHoldsThePressuresAndReacquisitionResumesWithoutAKick) {
  ServoRig rig;
  startStep(rig);
  const double s_dot_before = std::hypot(rig.statuses.back().feature_velocity_xy[0], rig.statuses.back().feature_velocity_xy[1]);
  EXPECT_GT(s_dot_before, 0.02);  // moving when the target disappears
  const vine_lcm::pressure_command_t held = rig.commands.back();
  const double error_at_loss_deg = rig.currentErrorDeg();

  rig.target_lost = true;  // 2 s of frames with valid = false
  const std::size_t first_lost = rig.commands.size();
  rig.frames(60);
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_TARGET_LOST);
  for (std::size_t k = first_lost; k < rig.commands.size(); ++k) {
    ASSERT_TRUE(sameSetpoint(rig.commands[k], held)) << "command " << k - first_lost << " while lost";
  }
  EXPECT_GT(rig.commands.back().sequence, held.sequence);  // still commanding (feeds the watchdog)
  EXPECT_TRUE(rig.growth_commands.empty());                 // the option is off by default

  rig.target_lost = false;  // re-acquired (the plant kept settling under the held pressures)
  rig.frame();
  const servo::ServoStatus& first = rig.node.output().status;
  ASSERT_TRUE(first.new_frame);
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SERVOING);
  EXPECT_EQ(rig.statuses.back().feature_velocity_xy[0], 0.0);  // s_dot restarted, not
  EXPECT_EQ(rig.statuses.back().feature_velocity_xy[1], 0.0);  // (s_now - s_at_loss) / gap
  // e = Kp (s* - s) exactly: no derivative term on the first frame of the new track.
  EXPECT_NEAR((first.error_rate - first.gains.kp_per_s * first.feature_error).norm(), 0.0, 1e-12);
  // The first step integrates q_dot over one control period, not over the 2 s gap.
  const double period_s = ServoRig::defaultOptions().servo.law.control_period_s;
  EXPECT_NEAR(stepSize(held, rig.commands.back()), first.q_dot_kpa_per_s.norm() * period_s, 1e-9);
  const double first_step = stepSize(held, rig.commands.back());
  rig.frame();
  EXPECT_GT(std::hypot(rig.statuses.back().feature_velocity_xy[0], rig.statuses.back().feature_velocity_xy[1]), 0.0);
  EXPECT_LT(first_step, 2.0 * stepSize(rig.commands[rig.commands.size() - 2], rig.commands.back()) + 0.02);

  rig.frames(120);  // servoing resumed: the step completes
  EXPECT_LT(rig.currentErrorDeg(), 0.05 * 12.0);
  EXPECT_LT(rig.currentErrorDeg(), error_at_loss_deg);
  expectWithinLimits(rig);
}

TEST(ServoNode, StopGrowthOnLossStopsGrowthOnceAndTheOperatorResumesIt) {
  nodes::ServoNodeOptions options = ServoRig::defaultOptions();
  options.servo.stop_growth_on_loss = true;
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(options, plant);
  startStep(rig);
  rig.growthCommand(0.02);  // the operator grows the robot
  rig.frames(30);
  const double alpha_growing = rig.plant.alpha();
  EXPECT_GT(alpha_growing, 0.6);
  ASSERT_EQ(rig.growth_commands.size(), 1u);

  rig.target_lost = true;
  rig.frames(60);
  ASSERT_EQ(rig.growth_commands.size(), 2u);  // one stop on entering TargetLost, not one per frame
  EXPECT_EQ(rig.growth_commands.back().rate_per_s, 0.0);
  const double alpha_stopped = rig.plant.alpha();
  EXPECT_LT(alpha_stopped - alpha_growing, 0.02 * 0.6);  // grew at most until the loss was declared
  rig.frames(30);
  EXPECT_EQ(rig.plant.alpha(), alpha_stopped);  // no growth while lost
  expectWithinLimits(rig);

  rig.target_lost = false;
  rig.frames(10);
  EXPECT_EQ(rig.plant.alpha(), alpha_stopped);  // re-acquisition alone does not resume growth
  EXPECT_EQ(rig.growth_commands.size(), 2u);
  rig.growthCommand(0.02);  // the operator resumes
  rig.frames(30);
  EXPECT_GT(rig.plant.alpha(), alpha_stopped);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_TARGET_LOST);
  EXPECT_LT(rig.currentErrorDeg(), 1.0);  // kept on the target while growing again
  expectWithinLimits(rig);
}

// Aligned (steady) on a target 8 degrees off the axis while the operator grows the robot,
// then the target jumps and the servo swings after it; mid-swing the tracker loses it.
void loseMidSwing(ServoRig& rig) {
  rig.designate(0, servo::testing::directionOffAxis(8.0 * kDeg, 0.5));
  ASSERT_TRUE(rig.calibrate());
  rig.growthCommand(0.02);
  rig.frames(90);
  ASSERT_EQ(rig.growth_commands.size(), 1u);
  rig.targets[0] = servo::testing::directionOffAxis(25.0 * kDeg, 0.5 + M_PI);
  rig.frames(12);
  rig.target_lost = true;
  rig.frames(60);
  ASSERT_EQ(rig.node.controller().state(), servo::ServoState::kTargetLost);
}

TEST(ServoNode, ASearchAfterALossHoldsGrowthAndRestoresItWhenTheTargetIsBack) {
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(ServoRig::defaultOptions(), plant);
  loseMidSwing(rig);
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SEARCHING);
  const servo::ServoStatus& searching = rig.node.output().status;
  EXPECT_TRUE(searching.searching);
  EXPECT_LT((searching.search_setpoint_kpa - searching.setpoint_kpa).norm(), 0.05);  // back after 2 s
  ASSERT_EQ(rig.growth_commands.size(), 2u);  // one stop when the search began
  EXPECT_EQ(rig.growth_commands.back().rate_per_s, 0.0);
  const double alpha_held = rig.plant.alpha();
  rig.frames(30);
  EXPECT_EQ(rig.plant.alpha(), alpha_held);

  rig.target_lost = false;  // the return brought it back into view; the tracker has it
  rig.frames(5);
  EXPECT_FALSE(rig.node.output().status.searching);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SEARCHING);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_TARGET_LOST);
  ASSERT_EQ(rig.growth_commands.size(), 3u);  // the hold lifted: the rate from before it
  EXPECT_EQ(rig.growth_commands.back().rate_per_s, 0.02);
  rig.frames(30);
  EXPECT_GT(rig.plant.alpha(), alpha_held);
  expectWithinLimits(rig);
}

TEST(ServoNode, AnOperatorsGrowthCommandDuringASearchStands) {
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(ServoRig::defaultOptions(), plant);
  loseMidSwing(rig);
  ASSERT_EQ(rig.growth_commands.size(), 2u);
  rig.growthCommand(0.0);  // the operator stops growth while the servo searches
  rig.frames(2);
  rig.target_lost = false;
  rig.frames(10);
  EXPECT_EQ(rig.growth_commands.size(), 3u);  // nothing from the servo: the stop stands
  EXPECT_EQ(rig.plant.growthRate(), 0.0);
}

}  // namespace
}  // namespace vine::testing
