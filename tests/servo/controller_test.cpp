// The ServoController's state machine and contracts: idle, calibration then servoing,
// persisted conditions, target lost and re-acquired (s_dot restarted), repeated frames,
// hold / resume, waypoints by operator and by the aligned rule, recalibration, reuse of a
// stored calibration, set-points always in [0, p_max] under hostile inputs, the status'
// record of its inputs, deterministic replay, and an allocation-free step.
#include <gtest/gtest.h>

#include <cmath>
#include <new>
#include <random>

#include "allocation_counter.hpp"
#include "servo_plant.hpp"
#include "support/test_helpers.hpp"
#include "vine/demand.hpp"

namespace vine::servo {
namespace {

using testing::ClosedLoop;
using testing::PlantOptions;
using testing::SimulatedVine;

struct Rig {
  explicit Rig(ServoOptions options = {}, PlantOptions plant_options = {})
      : plant(plant_options), servo(options, plant_options.robot, plant_options.camera),
        loop(plant, servo) {
    servo.addWaypoint({1, DesignationKind::kObject, {}});
    servo.addWaypoint({2, DesignationKind::kPixel, Eigen::Vector2d(400, 200)});
    loop.setTarget(1, testing::directionOffAxis(0.05, 0.3));
    loop.setTarget(2, testing::directionOffAxis(0.2, 2.0));
  }
  SimulatedVine plant;
  ServoController servo;
  ClosedLoop loop;
};

ServoOptions manualAdvance() {
  ServoOptions options;
  options.waypoints.advance_when_aligned = false;
  return options;
}

TEST(ServoController, IdleWithoutWaypointsAndRecordsItsInputs) {
  PlantOptions plant_options;
  ServoController servo(ServoOptions{}, plant_options.robot, plant_options.camera);
  ServoInputs in;
  in.feature.received = true;
  in.feature.sequence = 17;
  in.feature.frame_utime_us = 990;
  in.imu.received = true;
  in.imu.sequence = 5;
  in.pressure.received = true;
  in.pressure.utime_us = 995;
  const ServoOutput& out = servo.step(1000, in);
  EXPECT_EQ(out.status.state, ServoState::kIdle);
  EXPECT_EQ(out.status.inputs.now_us, 1000);
  EXPECT_EQ(out.status.inputs.feature_sequence, 17);
  EXPECT_EQ(out.status.inputs.feature_frame_utime_us, 990);
  EXPECT_EQ(out.status.inputs.imu_sequence, 5);
  EXPECT_EQ(out.status.inputs.pressure_state_utime_us, 995);
  EXPECT_EQ(out.command.sequence, 1);
  EXPECT_MATRIX_NEAR(out.command.setpoint_kpa, Pressures::Zero(), 0.0);
  EXPECT_EQ(servo.step(2000, in).command.sequence, 2);
}

TEST(ServoController, CalibratesFromStraightThenServoesAndKeepsTheConditions) {
  Rig rig(manualAdvance());
  rig.loop.run(1.0);
  EXPECT_EQ(rig.servo.state(), ServoState::kCalibrating);
  const double took_s = rig.loop.runUntilCalibrated(120.0);
  ASSERT_EQ(rig.servo.state(), ServoState::kServoing);
  ASSERT_TRUE(rig.servo.calibration().has_value());
  const CalibratedJacobian& c = *rig.servo.calibration();
  EXPECT_DOUBLE_EQ(c.alpha, 1.0);
  EXPECT_TRUE(c.gravity_Cam.has_value());
  EXPECT_GT(c.utime_us, 0);
  // The calibrated Jacobian is near the model's secant at the straight robot.
  ImageJacobianPoint at;
  at.s = c.s0;
  const ImageJacobian J_model = modelImageJacobian(rig.plant.model(), at);
  EXPECT_LT((c.D_p_s - J_model).norm(), 0.5 * J_model.norm());
  std::printf("controller calibration: %.1f s, |J_hat - J_model(0)| / |J_model(0)| = %.2f\n",
              took_s, (c.D_p_s - J_model).norm() / J_model.norm());
  rig.loop.run(3.0);
  EXPECT_LT(rig.servo.output().status.angular_error_deg, 0.5);
}

TEST(ServoController, WaitsForTheTargetBeforeCalibrating) {
  Rig rig(manualAdvance());
  rig.loop.setTargetLost(true);  // the tracker is still acquiring
  rig.loop.run(2.0);
  EXPECT_EQ(rig.servo.state(), ServoState::kIdle);
  rig.loop.setTargetLost(false);
  rig.loop.run(0.2);
  EXPECT_EQ(rig.servo.state(), ServoState::kCalibrating);
}

TEST(ServoController, TargetLostHoldsAndReacquisitionRestartsSdot) {
  Rig rig(manualAdvance());
  rig.loop.runUntilCalibrated(120.0);
  rig.loop.run(1.0);
  rig.loop.setTargetLost(true);
  rig.loop.run(0.2);
  EXPECT_EQ(rig.servo.state(), ServoState::kServoing);  // within the timeout: still servoing
  const Pressures held = rig.servo.output().command.setpoint_kpa;
  rig.loop.run(1.0);
  EXPECT_EQ(rig.servo.state(), ServoState::kTargetLost);
  EXPECT_MATRIX_NEAR(rig.servo.output().command.setpoint_kpa, held, 0.0);
  rig.loop.setTargetLost(false);
  rig.loop.run(2.0 / 30.0 - 1e-3);  // two frames: the first valid one arrives (latency 1)
  EXPECT_EQ(rig.servo.state(), ServoState::kServoing);
  EXPECT_TRUE(rig.servo.output().status.new_frame);
  EXPECT_MATRIX_NEAR(rig.servo.output().status.s_dot_per_s, Eigen::Vector2d::Zero(), 0.0);
}

TEST(ServoController, RepeatedFramesDoNotMoveTheSetPoint) {
  Rig rig(manualAdvance());
  rig.loop.runUntilCalibrated(120.0);
  ServoInputs in;
  in.feature.received = true;
  in.feature.sequence = 1000000;
  in.feature.frame_utime_us = 200000000;
  in.feature.target_id = 1;
  in.feature.valid = true;
  in.feature.s = Eigen::Vector2d(0.1, 0.05);
  const Pressures first = rig.servo.step(200000000, in).command.setpoint_kpa;
  EXPECT_TRUE(rig.servo.output().status.new_frame);
  const ServoOutput& again = rig.servo.step(200033333, in);
  EXPECT_FALSE(again.status.new_frame);
  EXPECT_MATRIX_NEAR(again.command.setpoint_kpa, first, 0.0);
}

TEST(ServoController, HoldAndResume) {
  Rig rig(manualAdvance());
  rig.loop.runUntilCalibrated(120.0);
  rig.loop.setTarget(1, testing::directionOffAxis(0.2, 1.0));  // something to do
  rig.loop.run(0.1, [](double) { return OperatorCommand::kHold; });
  EXPECT_EQ(rig.servo.state(), ServoState::kHolding);
  const Pressures held = rig.servo.output().command.setpoint_kpa;
  rig.loop.run(1.0);
  EXPECT_MATRIX_NEAR(rig.servo.output().command.setpoint_kpa, held, 0.0);
  bool sent = false;
  rig.loop.run(2.0, [&](double) {
    if (sent) return OperatorCommand::kNone;
    sent = true;
    return OperatorCommand::kResume;
  });
  EXPECT_NE(rig.servo.state(), ServoState::kHolding);
  EXPECT_LT(rig.servo.output().status.angular_error_deg, 1.0);
}

TEST(ServoController, AlignedDwellAdvancesToTheNextWaypoint) {
  ServoOptions options;
  options.waypoints.aligned_dwell_s = 0.5;
  Rig rig(options);
  rig.loop.runUntilCalibrated(120.0);
  EXPECT_EQ(rig.servo.output().status.target_id, 1);
  bool aligned_seen = false;
  for (int k = 0; k < 200 && rig.servo.output().status.waypoint_index == 0; ++k) {
    rig.loop.run(1.0 / 30.0);
  }
  EXPECT_EQ(rig.servo.output().status.waypoint_index, 1);
  EXPECT_EQ(rig.servo.output().status.target_id, 2);
  // On the last waypoint the aligned state stays.
  for (int k = 0; k < 200 && !aligned_seen; ++k) {
    rig.loop.run(1.0 / 30.0);
    aligned_seen = rig.servo.state() == ServoState::kAligned;
  }
  EXPECT_TRUE(aligned_seen);
  EXPECT_EQ(rig.servo.output().status.waypoint_index, 1);
}

TEST(ServoController, OperatorSwitchesWaypointAndRecalibrates) {
  Rig rig(manualAdvance());
  rig.loop.runUntilCalibrated(120.0);
  bool switched = false;
  rig.loop.run(1.0 / 30.0, [&](double) {
    switched = true;
    return OperatorCommand::kNextWaypoint;
  });
  ASSERT_TRUE(switched);
  EXPECT_EQ(rig.servo.output().status.target_id, 2);
  // The first frame of the new target restarts s_dot (the old target's last frame, still in
  // flight, is ignored).
  for (int k = 0; k < 5 && !rig.servo.output().status.new_frame; ++k) rig.loop.run(1.0 / 30.0);
  ASSERT_TRUE(rig.servo.output().status.new_frame);
  EXPECT_MATRIX_NEAR(rig.servo.output().status.s_dot_per_s, Eigen::Vector2d::Zero(), 0.0);
  rig.loop.run(3.0);
  EXPECT_LT(rig.servo.output().status.angular_error_deg, 1.0);
  bool sent = false;
  rig.loop.run(0.1, [&](double) {
    if (sent) return OperatorCommand::kNone;
    sent = true;
    return OperatorCommand::kRecalibrate;
  });
  EXPECT_EQ(rig.servo.state(), ServoState::kCalibrating);
  EXPECT_FALSE(rig.servo.calibration().has_value());
  rig.loop.runUntilCalibrated(120.0);
  EXPECT_EQ(rig.servo.state(), ServoState::kServoing);
}

TEST(ServoController, DesiredFeatureIsConfigurable) {
  ServoOptions options = manualAdvance();
  options.desired_feature_px = Eigen::Vector2d(400.0, 260.0);
  Rig rig(options);
  rig.loop.runUntilCalibrated(120.0);
  rig.loop.run(3.0);
  const ServoStatus& status = rig.servo.output().status;
  EXPECT_LT(status.pixel_error_px, 1.0);
  EXPECT_LT(status.angular_error_deg, 0.3);
  // s* is that pixel through the camera model, and the target sits there (ground truth).
  const Eigen::Vector2d s_star = rig.servo.desiredFeature();
  EXPECT_MATRIX_NEAR(pixelFromNormalized(testing::equidistantFisheye(), s_star),
                     Eigen::Vector2d(400, 260), 1e-9);
  const Projection truth =
      projectDirection(rig.plant.R_BaseCam(), testing::directionOffAxis(0.05, 0.3));
  EXPECT_LT(bearingAngleRad(truth.s, s_star), 0.3 * M_PI / 180);
  EXPECT_GT(bearingAngleRad(Eigen::Vector2d::Zero(), s_star), 0.2);  // far from the axis
}

TEST(ServoController, ReusesAStoredCalibration) {
  Rig first(manualAdvance());
  first.loop.runUntilCalibrated(120.0);
  const CalibratedJacobian stored = *first.servo.calibration();
  Rig second(manualAdvance());
  second.servo.useCalibration(stored);
  second.loop.run(3.0);
  EXPECT_NE(second.servo.state(), ServoState::kCalibrating);
  EXPECT_EQ(second.servo.output().status.calibration_phase, CalibrationPhase::kIdle);
  EXPECT_LT(second.servo.output().status.angular_error_deg, 0.5);
}

TEST(ServoController, CalibrationFailureIsReportedAndStraight) {
  PlantOptions plant_options;
  plant_options.robot.spams[1].stiffness_per_kpa_n_per_m = 1e-9;  // a dead sPAM 2
  Rig rig(manualAdvance(), plant_options);
  rig.loop.runUntilCalibrated(120.0);
  EXPECT_EQ(rig.servo.state(), ServoState::kCalibrationFailed);
  EXPECT_EQ(rig.servo.output().status.calibration_failure, CalibrationFailure::kWeakActuator);
  EXPECT_MATRIX_NEAR(rig.servo.output().command.setpoint_kpa, Pressures::Zero(), 0.0);
}

TEST(ServoController, SetPointsStayInRangeUnderHostileInputs) {
  Rig rig;
  rig.loop.runUntilCalibrated(120.0);
  std::mt19937_64 rng(71);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double nan = std::nan("");
  std::int64_t now = 500000000;
  for (int k = 0; k < 20000; ++k) {
    ServoInputs in;
    in.feature.received = true;
    in.feature.sequence = k % 5 == 0 ? k - 1 : k;
    in.feature.frame_utime_us = now - static_cast<std::int64_t>(40000 * (u(rng) + 1));
    in.feature.target_id = k % 13 == 0 ? 2 : 1;
    in.feature.valid = k % 17 != 0;
    in.feature.s = Eigen::Vector2d(3 * u(rng), k % 101 == 0 ? nan : 3 * u(rng));
    in.imu.received = k % 3 != 0;
    in.imu.sequence = k;
    in.imu.utime_us = now;
    in.imu.gravity_Cam = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (k % 29 == 0) in.imu.gravity_Cam.setZero();
    in.pressure.received = true;
    in.pressure.measured_kpa = Pressures(20 * u(rng), k % 31 == 0 ? nan : 20 * u(rng), 5);
    in.growth.received = true;
    in.growth.alpha = k % 37 == 0 ? -1.0 : 0.05 + std::fabs(u(rng));
    in.command = k % 500 == 0 ? OperatorCommand::kNextWaypoint : OperatorCommand::kNone;
    now += static_cast<std::int64_t>(33333 * (1 + u(rng)));
    const Pressures& p = rig.servo.step(now, in).command.setpoint_kpa;
    ASSERT_TRUE(p.allFinite()) << k;
    ASSERT_GE(p.minCoeff(), 0.0) << k;
    ASSERT_LE(p.maxCoeff(), rig.plant.model().robot().limits.max_pressure_kpa) << k;
  }
}

TEST(ServoController, ReplayOfTheRecordedInputsIsIdentical) {
  std::vector<std::pair<std::int64_t, ServoInputs>> recorded;
  Rig rig;
  rig.loop.recordInto(&recorded);
  rig.loop.runUntilCalibrated(120.0);
  rig.loop.run(4.0);
  PlantOptions plant_options;
  ServoController replay(ServoOptions{}, plant_options.robot, plant_options.camera);
  replay.addWaypoint({1, DesignationKind::kObject, {}});
  replay.addWaypoint({2, DesignationKind::kPixel, Eigen::Vector2d(400, 200)});
  for (const auto& [now_us, inputs] : recorded) replay.step(now_us, inputs);
  const ServoOutput& a = rig.servo.output();
  const ServoOutput& b = replay.output();
  EXPECT_EQ(a.command.sequence, b.command.sequence);
  EXPECT_EQ(a.command.frame_utime_us, b.command.frame_utime_us);
  EXPECT_MATRIX_NEAR(a.command.setpoint_kpa, b.command.setpoint_kpa, 0.0);
  EXPECT_EQ(a.status.inputs.feature_sequence, b.status.inputs.feature_sequence);
  EXPECT_EQ(a.status.beta.beta_rad, b.status.beta.beta_rad);
}

TEST(ServoController, StepIsAllocationFree) {
  Rig rig(manualAdvance());
  rig.loop.runUntilCalibrated(120.0);
  ServoInputs in;
  in.feature.received = true;
  in.feature.target_id = 1;
  in.feature.valid = true;
  in.imu.received = true;
  in.imu.gravity_Cam = Eigen::Vector3d(0.1, 9.8, 0.2);
  in.pressure.received = true;
  in.growth.received = true;
  in.growth.alpha = 0.9;
  std::int64_t now = 900000000;
  long allocations = 0;
  for (int k = 0; k < 1000; ++k) {
    in.feature.sequence = k + 1000000;
    in.feature.frame_utime_us = now - 20000;
    in.feature.s = Eigen::Vector2d(0.1 * std::sin(0.1 * k), 0.05);
    in.imu.sequence = k + 1000000;
    in.imu.utime_us = now;
    in.pressure.utime_us = now;
    in.command = k == 500   ? OperatorCommand::kHold
                 : k == 600 ? OperatorCommand::kResume
                            : OperatorCommand::kNone;
    const long before = testing::allocationCount();
    rig.servo.step(now, in);
    allocations += testing::allocationCount() - before;
    now += 33333;
  }
  EXPECT_EQ(allocations, 0);
  // The counter counts: an allocation here is seen.
  const long before = testing::allocationCount();
  void* volatile probe = ::operator new(64);
  ::operator delete(probe);
  EXPECT_EQ(testing::allocationCount() - before, 1);
}

TEST(ServoController, BadOptionsNameTheField) {
  ServoOptions options;
  options.gains.kd_tuned = -1.0;
  PlantOptions plant_options;
  try {
    ServoController servo(options, plant_options.robot, plant_options.camera);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("gains.kd_tuned:", 0), 0u) << e.what();
  }
  options = {};
  options.law.max_step_interval_s = 0.01;
  EXPECT_THROW(options.validate(plant_options.robot), InvalidInput);
}

// Manual steering without a calibration (the model's J_s at s*): the heading rate is the
// feature velocity the operator asks for, so a far target ahead moves that way in the image;
// pushing on for long never takes a set-point past the limits; a stale rate holds; leaving
// manual without a Jacobian goes back to idle.
TEST(ServoController, ManualSteersTheHeadingWithinTheLimits) {
  PlantOptions plant_options;
  SimulatedVine plant(plant_options);
  ServoController servo(ServoOptions{}, plant_options.robot, plant_options.camera);
  const double p_max = plant_options.robot.limits.max_pressure_kpa;
  const Eigen::Vector3d ahead = testing::directionOffAxis(0.0, 0.0);
  ServoInputs in;
  in.manual = {true, 1, 0, true, Eigen::Vector2d(0.1, 0.0)};
  std::int64_t now = 0;
  const auto run = [&](double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 30); ++k, now += 33'333) {
      in.pressure = plant.pressureState(now);
      const Pressures& p = servo.step(now, in).command.setpoint_kpa;
      ASSERT_TRUE((p.array() >= 0.0).all() && (p.array() <= p_max).all()) << p.transpose();
      plant.advance(1.0 / 30.0, p);
    }
  };
  in.manual.utime_us = now;
  run(1.0);
  EXPECT_EQ(servo.state(), ServoState::kManual);
  EXPECT_STREQ(servoStateName(ServoState::kManual), "manual");
  const FeatureInput f = plant.feature(ahead, 1, 1, now);
  EXPECT_GT(f.s.x(), 0.02) << f.s.transpose();  // moved right, as asked
  EXPECT_LT(std::abs(f.s.y()), 0.3 * f.s.x()) << f.s.transpose();
  // Keep pushing (refreshing the command): the set-points saturate at the limits.
  for (int k = 0; k < 20; ++k) {
    in.manual = {true, in.manual.sequence + 1, now, true, Eigen::Vector2d(2.0, 0.0)};
    run(0.4);
  }
  EXPECT_GT(servo.output().command.setpoint_kpa.maxCoeff(), 0.9 * p_max);
  // Not refreshed: the rate is stale after manual_timeout_s and the set-point holds.
  run(0.6);
  const Pressures held = servo.output().command.setpoint_kpa;
  run(0.5);
  EXPECT_MATRIX_NEAR(servo.output().command.setpoint_kpa, held, 0.0);
  in.manual = {true, in.manual.sequence + 1, now, false, Eigen::Vector2d::Zero()};
  run(0.1);
  EXPECT_EQ(servo.state(), ServoState::kIdle);  // no waypoint, no calibration
}

}  // namespace
}  // namespace vine::servo
