// The start-up Jacobian calibration (Eqs. 45-47): recovers a known Jacobian from a simulated
// linear plant (first-order pressures, feature noise), stays within [0, p_max] from the
// straight robot, and refuses a dead plant, a lost target, a feature that never settles,
// near-degenerate and not positively spanning columns. And the persisted record.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/servo/jacobian_calibration.hpp"

namespace vine::servo {
namespace {

constexpr std::int64_t kFrameUs = 33333;

ImageJacobian columnsAt(double a0_deg, double a1_deg, double a2_deg, double gain) {
  ImageJacobian J;
  const double angles[3] = {a0_deg, a1_deg, a2_deg};
  for (int i = 0; i < 3; ++i) {
    const double a = angles[i] * M_PI / 180;
    J.col(i) = gain * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  return J;
}

struct LinearPlant {
  ImageJacobian J;
  Eigen::Vector2d s0 = Eigen::Vector2d(0.02, -0.01);
  double noise = 0.002;
  double tau_s = 1.0 / (2 * M_PI * 0.5);
  Eigen::Vector2d drift_per_s = Eigen::Vector2d::Zero();
  bool visible = true;
};

struct CalibrationRun {
  JacobianCalibrator calibrator;
  double duration_s = 0.0;
  double max_setpoint = 0.0, min_setpoint = 0.0;
};

CalibrationRun calibrate(LinearPlant plant, const CalibrationOptions& options = {},
                         double max_s = 200.0) {
  CalibrationRun run{JacobianCalibrator(options, 13.8)};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Pressures p = Pressures::Zero();
  std::int64_t now = 5000000;
  run.calibrator.start(now, 0.8);
  for (int k = 0; k < max_s * 30 && run.calibrator.phase() == CalibrationPhase::kRunning; ++k) {
    const double t_s = 1e-6 * now;
    TimedFeature frame{now, plant.s0 + plant.J * p + plant.drift_per_s * t_s +
                                plant.noise * Eigen::Vector2d(normal(rng), normal(rng))};
    const Pressures& setpoint = run.calibrator.step(now, plant.visible ? &frame : nullptr);
    run.max_setpoint = std::max(run.max_setpoint, setpoint.maxCoeff());
    run.min_setpoint = std::min(run.min_setpoint, setpoint.minCoeff());
    p = setpoint + (p - setpoint) * std::exp(-1.0 / 30 / plant.tau_s);
    now += kFrameUs;
    run.duration_s = 1e-6 * (now - 5000000);
  }
  return run;
}

TEST(JacobianCalibration, RecoversAKnownJacobianWithFeatureNoise) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);  // [1/kPa]: 0.5 kPa ~ 10 deg
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone)
      << calibrationFailureText(run.calibrator.failure());
  const CalibratedJacobian& result = run.calibrator.result();
  // Settled to |s_dot| < 0.02/s with tau = 0.32 s leaves <= ~3% of each stroke unfinished.
  EXPECT_MATRIX_NEAR(result.D_p_s, plant.J, 0.04 * plant.J.col(0).norm());
  EXPECT_NEAR(result.feature_noise, plant.noise, 0.25 * plant.noise);
  EXPECT_MATRIX_NEAR(result.s0, plant.s0, 3 * plant.noise);
  EXPECT_DOUBLE_EQ(result.alpha, 0.8);
  EXPECT_MATRIX_NEAR(result.pressures_kpa, Pressures::Zero(), 0.0);
  EXPECT_EQ(result.strokes_per_spam, options.strokes_per_spam);
  EXPECT_GE(run.min_setpoint, 0.0);
  EXPECT_LE(run.max_setpoint, options.delta_kpa);
  EXPECT_MATRIX_NEAR(run.calibrator.setpoint(), Pressures::Zero(), 0.0);  // ends straight
  std::printf("calibration took %.1f s (simulated); |J_hat - J| / |J| = %.3f\n", run.duration_s,
              (result.D_p_s - plant.J).norm() / plant.J.norm());
}

TEST(JacobianCalibration, MoreStrokesAverageTheNoise) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.noise = 0.01;
  plant.tau_s = 0.02;  // fast pressures: what remains is the noise
  CalibrationOptions one, six;
  one.strokes_per_spam = 1;
  six.strokes_per_spam = 6;
  one.settle_speed_per_s = six.settle_speed_per_s = 0.2;  // noisy: a looser settle test
  const CalibrationRun a = calibrate(plant, one), b = calibrate(plant, six);
  ASSERT_EQ(a.calibrator.phase(), CalibrationPhase::kDone);
  ASSERT_EQ(b.calibrator.phase(), CalibrationPhase::kDone);
  const double error_one = (a.calibrator.result().D_p_s - plant.J).norm();
  const double error_six = (b.calibrator.result().D_p_s - plant.J).norm();
  EXPECT_LT(error_six, error_one);
}

TEST(JacobianCalibration, RefusesADeadPlant) {
  LinearPlant plant;
  plant.J = ImageJacobian::Zero();
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.phase(), CalibrationPhase::kFailed);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kResponseBelowNoise);
  EXPECT_EQ(run.calibrator.failedSpam(), 0);
  EXPECT_MATRIX_NEAR(run.calibrator.setpoint(), Pressures::Zero(), 0.0);
}

TEST(JacobianCalibration, RefusesOneDeadSpam) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.J.col(2).setZero();
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kResponseBelowNoise);
  EXPECT_EQ(run.calibrator.failedSpam(), 2);
}

TEST(JacobianCalibration, RefusesWhenTheTargetIsLost) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.visible = false;
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kTargetLost);
  EXPECT_LT(run.duration_s, 1.0);
}

TEST(JacobianCalibration, RefusesAFeatureThatNeverSettles) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.drift_per_s = Eigen::Vector2d(0.05, 0.0);  // faster than the settle threshold
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kDidNotSettle);
  EXPECT_NEAR(run.duration_s, options.settle_timeout_s, 0.1);
}

TEST(JacobianCalibration, RefusesNearDegenerateColumns) {
  LinearPlant plant;
  plant.J = columnsAt(90, 92, 270, 0.35);  // all on one line: cannot steer sideways
  plant.J.col(1) *= 0.5;
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kDegenerateColumns);
}

TEST(JacobianCalibration, RefusesColumnsThatDoNotPositivelySpan) {
  LinearPlant plant;
  plant.J = columnsAt(0, 60, 120, 0.35);  // nothing pulls toward -y
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kNotPositivelySpanning);
  CalibrationOptions lenient;
  lenient.require_positive_span = false;
  EXPECT_EQ(calibrate(plant, lenient).calibrator.phase(), CalibrationPhase::kDone);
}

TEST(JacobianCalibration, OptionsNameTheField) {
  CalibrationOptions options;
  options.delta_kpa = 20.0;
  EXPECT_THROW(options.validate(13.8), InvalidInput);
  options = {};
  options.window_samples = 2;
  try {
    options.validate(13.8);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("calibration.window_samples:", 0), 0u) << e.what();
  }
}

TEST(JacobianCalibration, RecordRoundTripAndChecks) {
  CalibratedJacobian c;
  c.D_p_s = columnsAt(90, 210, 330, 0.3);
  c.alpha = 0.6;
  c.pressures_kpa = Pressures(0, 0.1, 0);
  c.utime_us = 123456789;
  c.s0 = Eigen::Vector2d(0.01, 0.02);
  c.feature_noise = 0.001;
  c.delta_kpa = 0.5;
  c.strokes_per_spam = 2;
  c.gravity_Cam = Eigen::Vector3d(0, 9.81, 0.1);
  const CalibratedJacobian back = fromRecord(toRecord(c));
  EXPECT_MATRIX_NEAR(back.D_p_s, c.D_p_s, 0.0);
  EXPECT_EQ(back.alpha, c.alpha);
  EXPECT_EQ(back.utime_us, c.utime_us);
  EXPECT_MATRIX_NEAR(*back.gravity_Cam, *c.gravity_Cam, 0.0);
  JacobianCalibrationRecord bad = toRecord(c);
  bad.image_jacobian_y_per_kpa[2] = std::nan("");
  try {
    fromRecord(bad);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("image_jacobian_per_kpa.y[2]:", 0), 0u) << e.what();
  }
  bad = toRecord(c);
  bad.alpha = 0.0;
  EXPECT_THROW(fromRecord(bad), InvalidInput);
  bad = toRecord(c);
  bad.image_jacobian_y_per_kpa = bad.image_jacobian_x_per_kpa;  // rank 1
  EXPECT_THROW(fromRecord(bad), InvalidInput);
}

}  // namespace
}  // namespace vine::servo
