// Closed loop (Fig. 17): the whole servo (start-up calibration included) against a plant made
// of libvine's kinematics, a projected far target, first-order pressure dynamics (0.5 Hz
// cutoff), a one-frame tracker latency and feature noise. After a step to a target 15 degrees
// off the optical axis, the angular error must stay below 5% of its initial value within
// 2 s: at alpha = 1, while growing, and with the camera spinning at a steady rate (corrected
// through a simulated IMU; without the correction the same run fails).
#include <gtest/gtest.h>

#include <cmath>

#include "servo_plant.hpp"
#include "support/test_helpers.hpp"

namespace vine::servo {
namespace {

using testing::ClosedLoop;
using testing::LoopTrace;
using testing::PlantOptions;
using testing::SimulatedVine;
constexpr double kDeg = M_PI / 180.0;

struct Scenario {
  PlantOptions plant;
  ServoOptions servo;
  double step_deg = 15.0;
  double step_azimuth_deg = 30.0;  // in the image, from image right
  double growth_rate_per_s = 0.0;  // from the step on
  double spin_rate_deg_per_s = 0.0;  // from the end of calibration on
  Scenario() {
    plant.feature_noise = 0.001;  // ~0.06 deg, ~0.2 px
    plant.imu_noise = 0.01;
    servo.waypoints.advance_when_aligned = false;  // the operator makes the step
  }
};

struct StepResult {
  double calibration_s = 0.0;
  double settle_s = 0.0;  // after the step
  double initial_error_deg = 0.0;
  double final_error_deg = 0.0;
  double max_beta_error_deg = 0.0;
  double final_alpha = 0.0;
  LoopTrace trace;
};

// Target 1 on the straight optical axis: calibrate and align. Then target 2 `step_deg` off
// the current optical axis, selected by the operator (the step).
StepResult runStep(const Scenario& scenario) {
  SimulatedVine plant(scenario.plant);
  ServoController servo(scenario.servo, scenario.plant.robot, scenario.plant.camera);
  ClosedLoop loop(plant, servo);
  servo.addWaypoint({1, DesignationKind::kObject, {}});
  servo.addWaypoint({2, DesignationKind::kObject, {}});
  loop.setTarget(1, Eigen::Vector3d::UnitZ());
  StepResult result;
  result.calibration_s = loop.runUntilCalibrated(120.0);
  EXPECT_EQ(servo.state(), ServoState::kServoing) << servoStateName(servo.state());
  plant.setSpinRate(scenario.spin_rate_deg_per_s * kDeg);
  loop.run(2.0);
  const double a = scenario.step_azimuth_deg * kDeg, off = scenario.step_deg * kDeg;
  const Eigen::Vector3d d_Cam(std::sin(off) * std::cos(a), std::sin(off) * std::sin(a),
                              std::cos(off));
  loop.setTarget(2, plant.R_BaseCam() * d_Cam);
  plant.setGrowthRate(scenario.growth_rate_per_s);
  const double t_step = loop.now_s();
  result.trace = loop.run(4.0, [&](double t) {
    return t == t_step ? OperatorCommand::kNextWaypoint : OperatorCommand::kNone;
  });
  result.initial_error_deg = result.trace.error_rad.front() / kDeg;
  const double threshold = 0.05 * result.trace.error_rad.front();
  result.settle_s = testing::settlingTime(result.trace, threshold) - t_step;
  result.final_error_deg = result.trace.error_rad.back() / kDeg;
  for (const double e : result.trace.beta_error_rad) {
    result.max_beta_error_deg = std::max(result.max_beta_error_deg, std::fabs(e) / kDeg);
  }
  result.final_alpha = plant.alpha();
  return result;
}

void report(const char* name, const StepResult& r) {
  std::printf("%s: calibration %.1f s, step %.2f deg, settled below 5%% after %.2f s, "
              "final %.3f deg, max |beta error| %.2f deg, alpha at end %.2f\n",
              name, r.calibration_s, r.initial_error_deg, r.settle_s, r.final_error_deg,
              r.max_beta_error_deg, r.final_alpha);
}

TEST(ClosedLoop, StepOf15DegreesSettlesWithin2sAtAlpha1) {
  const StepResult r = runStep(Scenario{});
  report("alpha = 1", r);
  EXPECT_NEAR(r.initial_error_deg, 15.0, 0.5);
  EXPECT_LE(r.settle_s, 2.0);
  EXPECT_LT(r.final_error_deg, 0.3);
  for (const Pressures& p : r.trace.setpoint_kpa) {
    EXPECT_GE(p.minCoeff(), 0.0);
    EXPECT_LE(p.maxCoeff(), 13.8);
  }
}

TEST(ClosedLoop, StepSettlesWithin2sWhileGrowing) {
  Scenario scenario;
  scenario.plant.alpha = 0.7;          // calibrated short, then growing through the step
  scenario.growth_rate_per_s = 0.1;    // 4.2 cm/s on the 42 cm robot
  const StepResult r = runStep(scenario);
  report("growing", r);
  EXPECT_GT(r.final_alpha, 0.99);
  EXPECT_LE(r.settle_s, 2.0);
}

TEST(ClosedLoop, StepSettlesWithin2sWithTheCameraSpinning) {
  Scenario scenario;
  scenario.spin_rate_deg_per_s = 30.0;  // 60 deg turned at the step, 180 deg at the end
  const StepResult r = runStep(scenario);
  report("spinning, corrected", r);
  EXPECT_LE(r.settle_s, 2.0);
  EXPECT_LT(r.max_beta_error_deg, 3.0);
  Scenario uncorrected = scenario;
  uncorrected.servo.spin.estimator = SpinEstimatorKind::kNone;
  const StepResult u = runStep(uncorrected);
  report("spinning, uncorrected", u);
  EXPECT_GT(u.settle_s, 2.0);
}

TEST(ClosedLoop, ModelJacobianAlsoSettles) {
  Scenario scenario;
  scenario.servo.law.jacobian = JacobianSource::kModel;
  scenario.spin_rate_deg_per_s = 20.0;
  const StepResult r = runStep(scenario);
  report("model Jacobian, spinning", r);
  EXPECT_LT(r.calibration_s, 0.1);  // no strokes: the model needs none
  EXPECT_LE(r.settle_s, 2.0);
}

TEST(ClosedLoop, BoundedLeastSquaresBeatsTheClippedPseudoInverse) {
  const StepResult bvls = runStep(Scenario{});
  Scenario baseline;
  baseline.servo.law.solver = RateSolver::kClippedPseudoInverse;
  const StepResult pinv = runStep(baseline);
  report("Eq. 44 (BVLS)", bvls);
  report("Eq. 42 (clipped pseudo-inverse)", pinv);
  EXPECT_LT(bvls.settle_s, pinv.settle_s);
}

}  // namespace
}  // namespace vine::servo
