// Search after a loss (servo_controller.hpp): a target that the loop itself carried out of
// view is not held at the set-point of the moment for ever; the servo returns toward the
// last set-point at which the target was tracked and steady, at a bounded rate, says so in
// its status, and servos again when the tracker re-acquires it.
#include <gtest/gtest.h>

#include <cmath>

#include "servo_plant.hpp"
#include "vine/demand.hpp"

namespace vine::servo {
namespace {

using testing::ClosedLoop;
using testing::PlantOptions;
using testing::SimulatedVine;
constexpr double kDeg = M_PI / 180.0;

struct LossRun {
  Pressures steady_kpa = Pressures::Zero();   // the set-point while steady on the target
  Pressures at_loss_kpa = Pressures::Zero();  // when the tracker lost it
  std::vector<Pressures> lost_setpoints_kpa;  // per frame while lost
  std::vector<ServoStatus> lost_statuses;
  ServoState after_reacquisition = ServoState::kIdle;
  bool searching_after_reacquisition = true;
};

// Aligned on a target 8 degrees off the axis (steady), then the target jumps 25 degrees the
// other way and the servo swings toward it; mid-swing the tracker loses it for 4 s.
LossRun runLoss(const ServoOptions& options) {
  PlantOptions plant_options;
  plant_options.feature_noise = 0.0005;
  SimulatedVine plant(plant_options);
  ServoController servo(options, plant_options.robot, plant_options.camera);
  ClosedLoop loop(plant, servo);
  servo.addWaypoint({1, DesignationKind::kObject, {}});
  loop.setTarget(1, testing::directionOffAxis(8.0 * kDeg, 0.5));
  loop.runUntilCalibrated(120.0);
  EXPECT_TRUE(servo.calibration().has_value());
  loop.run(3.0);
  LossRun run;
  run.steady_kpa = servo.output().status.setpoint_kpa;
  loop.setTarget(1, testing::directionOffAxis(25.0 * kDeg, 0.5 + M_PI));
  loop.run(0.4);  // swinging: s_dot far above the steady threshold
  EXPECT_GT(servo.output().status.s_dot_per_s.norm(), options.search.steady_rate_per_s);
  loop.setTargetLost(true);
  loop.run(2.0 / 30.0);  // the frame in flight (one frame of tracker latency) still arrives
  run.at_loss_kpa = servo.output().status.setpoint_kpa;
  for (int k = 0; k < 120; ++k) {
    const testing::LoopTrace frame = loop.run(1.0 / 30.0);
    run.lost_setpoints_kpa.push_back(frame.setpoint_kpa.back());
    run.lost_statuses.push_back(servo.output().status);
  }
  loop.setTargetLost(false);
  loop.run(0.2);
  run.after_reacquisition = servo.state();
  run.searching_after_reacquisition = servo.output().status.searching;
  return run;
}

TEST(Search, ALostTargetReturnsTheSetPointToTheLastSteadyOneAtABoundedRate) {
  const ServoOptions options;
  const LossRun run = runLoss(options);
  ASSERT_GT((run.at_loss_kpa - run.steady_kpa).norm(), 1.0) << "the swing moved the set-point";
  ASSERT_EQ(run.lost_statuses.back().state, ServoState::kTargetLost);
  EXPECT_TRUE(run.lost_statuses.back().searching);
  EXPECT_LT((run.lost_statuses.back().search_setpoint_kpa - run.steady_kpa).norm(), 0.05);
  // Back at the steady set-point by the end, never faster than the bound.
  EXPECT_LT((run.lost_setpoints_kpa.back() - run.steady_kpa).norm(), 0.05);
  Pressures previous = run.at_loss_kpa;
  for (const Pressures& p : run.lost_setpoints_kpa) {
    EXPECT_LE((p - previous).norm(), options.search.return_rate_kpa_per_s / 30.0 + 1e-9);
    previous = p;
  }
  EXPECT_EQ(run.after_reacquisition, ServoState::kServoing);
  EXPECT_FALSE(run.searching_after_reacquisition);
}

TEST(Search, WithoutTheSearchALostTargetHoldsTheSetPointOfTheLoss) {
  ServoOptions options;
  options.search.enabled = false;
  const LossRun run = runLoss(options);
  EXPECT_FALSE(run.lost_statuses.back().searching);
  for (const Pressures& p : run.lost_setpoints_kpa) EXPECT_LT((p - run.at_loss_kpa).norm(), 1e-3);
}

TEST(Search, BadOptionsNameTheField) {
  SearchOptions o;
  o.return_rate_kpa_per_s = 0.0;
  EXPECT_THROW(o.validate(), vine::InvalidInput);
  o = SearchOptions{};
  o.steady_rate_per_s = std::nan("");
  EXPECT_THROW(o.validate(), vine::InvalidInput);
  try {
    o = SearchOptions{};
    o.steady_time_s = -1.0;
    o.validate();
    FAIL();
  } catch (const vine::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("search.steady_time_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace vine::servo
