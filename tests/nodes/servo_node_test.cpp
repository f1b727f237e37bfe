// The servo node on the bus against a simulated vine: tracker loss holds the commanded
// pressures (and, with stop_growth_on_loss, stops growth until the operator resumes it), and
// re-acquisition resumes servoing with s_dot restarted and no kick. The start-up calibration
// holds growth while it strokes and releases it once accepted; a refusal keeps the hold, says
// why (VINE_JACOBIAN_CALIBRATION, the status), and the servo tries again once the operator
// has grown the robot.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "node_rigs.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;
using Growth = vine_lcm::growth_command_t;

int countOf(const ServoRig& rig, std::int8_t kind) {
  int n = 0;
  for (const Growth& g : rig.growth_commands) n += g.kind == kind;
  return n;
}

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
  EXPECT_EQ(countOf(rig, Growth::KIND_RATE), 0);             // the option is off by default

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
  ASSERT_EQ(countOf(rig, Growth::KIND_RATE), 1);
  const std::size_t before_loss = rig.growth_commands.size();  // and the calibration's hold, release

  rig.target_lost = true;
  rig.frames(60);
  ASSERT_EQ(rig.growth_commands.size(), before_loss + 1);  // one stop on entering TargetLost, not one per frame
  EXPECT_EQ(rig.growth_commands.back().rate_per_s, 0.0);
  const double alpha_stopped = rig.plant.alpha();
  EXPECT_LT(alpha_stopped - alpha_growing, 0.02 * 0.6);  // grew at most until the loss was declared
  rig.frames(30);
  EXPECT_EQ(rig.plant.alpha(), alpha_stopped);  // no growth while lost
  expectWithinLimits(rig);

  rig.target_lost = false;
  rig.frames(10);
  EXPECT_EQ(rig.plant.alpha(), alpha_stopped);  // re-acquisition alone does not resume growth
  EXPECT_EQ(rig.growth_commands.size(), before_loss + 1);
  rig.growthCommand(0.02);  // the operator resumes
  rig.frames(30);
  EXPECT_GT(rig.plant.alpha(), alpha_stopped);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_TARGET_LOST);
  EXPECT_LT(rig.currentErrorDeg(), 1.0);  // kept on the target while growing again
  expectWithinLimits(rig);
}

// The image motion of a far target `d_Base` when sPAM `spam` goes from `from_kpa` to `to_kpa`
// on the model at growth alpha (the camera on the tip, beta = 0).
double strokeResponse(const KinematicsModel& model, double alpha, int spam, double from_kpa, double to_kpa,
                      const Eigen::Vector3d& d_Base) {
  const auto feature = [&](double p_kpa) {
    Pressures p = Pressures::Zero();
    p[spam] = p_kpa;
    return servo::projectDirection(model.tipPose(alpha, p).R_BaseTip, d_Base).s;
  };
  return (feature(to_kpa) - feature(from_kpa)).norm();
}

// A short robot with a low pressure limit: its largest stroke (1 to 2 kPa) answers less than
// calibration.min_response at alpha 0.15 and more at 0.25 (min_response is set between the
// model's responses at 0.15 and 0.3).
struct RefusedAtStartUp {
  servo::testing::PlantOptions plant;
  Eigen::Vector3d target = servo::testing::directionOffAxis(3.0 * kDeg, 0.5);
  nodes::ServoNodeOptions options = ServoRig::defaultOptions();
  RefusedAtStartUp() {
    plant.alpha = 0.15;
    plant.robot.limits.max_pressure_kpa = 2.0;
    const KinematicsModel model(plant.robot);
    options.servo.calibration.min_response =
        std::sqrt(strokeResponse(model, 0.15, 0, 1.0, 2.0, target) * strokeResponse(model, 0.3, 0, 1.0, 2.0, target));
  }
};

// Every VINE_JACOBIAN_CALIBRATION the rig's servo publishes, into `outcomes`.
bus::Subscription<vine_lcm::jacobian_calibration_t> recordCalibrations(
    ServoRig& rig, std::vector<vine_lcm::jacobian_calibration_t>& outcomes) {
  return bus::Subscription<vine_lcm::jacobian_calibration_t>(
      rig.bus, bus::channels::kJacobianCalibration,
      [&outcomes](const vine_lcm::jacobian_calibration_t& c) { outcomes.push_back(c); });
}

// Refused at 0.15 with the hold kept; the operator grows
// the robot on purpose (a rate lifts the hold); at 0.15 + retry_after_growth_alpha the servo
// holds growth again, calibrates, is accepted, and releases growth to the operator's rate.
TEST(ServoNode, ARefusedCalibrationKeepsGrowthHeldAndIsRetriedAfterTheRobotGrew) {
  RefusedAtStartUp setup;
  const servo::testing::PlantOptions& plant = setup.plant;
  const Eigen::Vector3d& target = setup.target;
  nodes::ServoNodeOptions& options = setup.options;
  options.servo.calibration.retry_after_growth_alpha = 0.1;
  options.servo.calibration.retries_at_once = 0;  // this test is the retry after growth
  ServoRig rig(options, plant);
  std::vector<vine_lcm::jacobian_calibration_t> outcomes;
  const auto calibrations = recordCalibrations(rig, outcomes);
  rig.designate(0, target);
  for (int k = 0; k < 3000 && outcomes.empty(); ++k) rig.frame();
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_FALSE(outcomes[0].ok);
  EXPECT_EQ(outcomes[0].status.rfind("sPAM 1's largest stroke (1.00 to 2.00 kPa, set by limits.max_pressure_kpa)", 0), 0u)
      << outcomes[0].status;
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED);
  EXPECT_EQ(rig.statuses.back().calibration_status, outcomes[0].status);
  EXPECT_EQ(countOf(rig, Growth::KIND_HOLD), 1);
  EXPECT_EQ(countOf(rig, Growth::KIND_RELEASE), 0);  // a refusal never releases growth
  EXPECT_TRUE(rig.growth_held);
  rig.frames(60);
  EXPECT_EQ(rig.plant.alpha(), 0.15);

  rig.growthCommand(0.05);  // the operator grows the robot anyway
  double alpha_at_retry = 0.0;
  for (int k = 0; k < 3000 && outcomes.size() < 2; ++k) {
    rig.frame();
    if (alpha_at_retry == 0.0 && rig.statuses.back().state == vine_lcm::servo_status_t::STATE_CALIBRATING) {
      alpha_at_retry = rig.plant.alpha();
    }
    if (alpha_at_retry > 0.0) {
      ASSERT_NEAR(rig.plant.alpha(), alpha_at_retry, 0.05 * ServoRig::kFrameUs * 1e-6) << "held";
    }
  }
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_TRUE(outcomes[1].ok) << outcomes[1].status;
  EXPECT_EQ(outcomes[1].status, "ok");
  EXPECT_GE(alpha_at_retry, 0.25);
  EXPECT_LT(alpha_at_retry, 0.25 + 0.05 * 0.1);
  EXPECT_NEAR(outcomes[1].alpha, alpha_at_retry, 0.01);
  EXPECT_EQ(countOf(rig, Growth::KIND_HOLD), 2);
  EXPECT_EQ(countOf(rig, Growth::KIND_RELEASE), 1);
  EXPECT_EQ(rig.node.output().status.calibration_attempts, 2);
  const double alpha_accepted = rig.plant.alpha();
  rig.frames(30);
  EXPECT_GT(rig.plant.alpha(), alpha_accepted + 0.04);  // released: the operator's rate again
  expectWithinLimits(rig);
}

// The same refusal with retries_at_once 2: published, then the strokes again at once (growth
// held all along), twice; then it waits for growth (none comes): three refusals in all.
TEST(ServoNode, ARefusedCalibrationIsTriedAgainAtOnce) {
  RefusedAtStartUp setup;
  const servo::testing::PlantOptions& plant = setup.plant;
  const Eigen::Vector3d& target = setup.target;
  nodes::ServoNodeOptions& options = setup.options;
  options.servo.calibration.retries_at_once = 2;
  ServoRig rig(options, plant);
  std::vector<vine_lcm::jacobian_calibration_t> outcomes;
  const auto calibrations = recordCalibrations(rig, outcomes);
  rig.designate(0, target);
  for (int k = 0; k < 9000 && outcomes.size() < 3; ++k) rig.frame();
  rig.frames(600);  // 20 s more: no fourth attempt without growth
  ASSERT_EQ(outcomes.size(), 3u);
  for (const vine_lcm::jacobian_calibration_t& c : outcomes) {
    EXPECT_FALSE(c.ok);
    EXPECT_EQ(c.status.rfind("sPAM 1's largest stroke (1.00 to 2.00 kPa", 0), 0u) << c.status;
  }
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED);
  EXPECT_EQ(rig.node.controller().output().status.calibration_attempts, 3);
  EXPECT_EQ(countOf(rig, Growth::KIND_RELEASE), 0);
  EXPECT_EQ(rig.plant.alpha(), 0.15);
}

// A release lost on the bus (UDP under load) held growth for the rest of a Fig. 19 run with 20 %
// loss (seed 7: light missed by 0.22 m). The servo repeats its latest hold or release, with
// its sequence, every 0.5 s; the rig (as the simulator) applies each word once.
TEST(ServoNode, RepeatsItsLatestGrowthWordEveryHalfSecond) {
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(ServoRig::defaultOptions(), plant);
  rig.designate(0, servo::testing::directionOffAxis(8.0 * kDeg, 0.5));
  ASSERT_TRUE(rig.calibrate());
  ASSERT_EQ(rig.growth_commands.back().kind, Growth::KIND_RELEASE);
  const int words = static_cast<int>(rig.growth_commands.size());
  const int datagrams = rig.growth_datagrams;
  rig.frames(60);  // 2 s at 30 Hz
  EXPECT_EQ(static_cast<int>(rig.growth_commands.size()), words);  // no new word ...
  EXPECT_NEAR(rig.growth_datagrams - datagrams, 4, 1);             // ... but the release again, every 0.5 s
  EXPECT_FALSE(rig.growth_held);
}

// Aligned (steady) on a target 8 degrees off the axis while the operator grows the robot,
// then the target jumps and the servo swings after it; mid-swing the tracker loses it.
void loseMidSwing(ServoRig& rig) {
  rig.designate(0, servo::testing::directionOffAxis(8.0 * kDeg, 0.5));
  ASSERT_TRUE(rig.calibrate());
  rig.growthCommand(0.02);
  rig.frames(90);
  ASSERT_EQ(countOf(rig, Growth::KIND_HOLD), countOf(rig, Growth::KIND_RELEASE));  // the calibration's, released
  ASSERT_EQ(rig.plant.growthRate(), 0.02);
  rig.targets[0] = servo::testing::directionOffAxis(25.0 * kDeg, 0.5 + M_PI);
  rig.frames(12);
  rig.target_lost = true;
  rig.frames(60);
  ASSERT_EQ(rig.node.controller().state(), servo::ServoState::kTargetLost);
}

TEST(ServoNode, ASearchAfterALossHoldsGrowthAndReleasesItWhenTheTargetIsBack) {
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(ServoRig::defaultOptions(), plant);
  loseMidSwing(rig);
  EXPECT_EQ(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SEARCHING);
  const servo::ServoStatus& searching = rig.node.output().status;
  EXPECT_TRUE(searching.searching);
  EXPECT_LT((searching.search_setpoint_kpa - searching.setpoint_kpa).norm(), 0.05);  // back after 2 s
  EXPECT_EQ(rig.growth_commands.back().kind, Growth::KIND_HOLD);  // one hold when the search began
  const int holds = countOf(rig, Growth::KIND_HOLD), releases = countOf(rig, Growth::KIND_RELEASE);
  EXPECT_EQ(holds, releases + 1);
  const double alpha_held = rig.plant.alpha();
  rig.frames(30);
  EXPECT_EQ(rig.plant.alpha(), alpha_held);

  rig.target_lost = false;  // the return brought it back into view; the tracker has it
  rig.frames(5);
  EXPECT_FALSE(rig.node.output().status.searching);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_SEARCHING);
  EXPECT_NE(rig.statuses.back().state, vine_lcm::servo_status_t::STATE_TARGET_LOST);
  EXPECT_EQ(countOf(rig, Growth::KIND_HOLD), holds);  // one hold per search, not one per frame
  EXPECT_EQ(countOf(rig, Growth::KIND_RELEASE), releases + 1);  // the hold lifted ...
  EXPECT_EQ(rig.growth_commands.back().kind, Growth::KIND_RELEASE);
  EXPECT_EQ(rig.plant.growthRate(), 0.02);  // ... and the operator's latched rate applies again
  rig.frames(30);
  EXPECT_GT(rig.plant.alpha(), alpha_held);
  expectWithinLimits(rig);
}

TEST(ServoNode, AnOperatorsGrowthCommandDuringASearchStands) {
  servo::testing::PlantOptions plant;
  plant.alpha = 0.6;
  ServoRig rig(ServoRig::defaultOptions(), plant);
  loseMidSwing(rig);
  ASSERT_EQ(rig.growth_commands.back().kind, Growth::KIND_HOLD);
  rig.growthCommand(0.0);  // the operator stops growth while the servo searches
  rig.frames(2);
  rig.target_lost = false;
  rig.frames(10);
  EXPECT_EQ(rig.growth_commands.back().kind, Growth::KIND_RELEASE);  // the servo's release ...
  EXPECT_EQ(rig.plant.growthRate(), 0.0);  // ... does not undo the operator's stop: it stands
}

}  // namespace
}  // namespace vine::testing
