// Servo files: config/servo.yaml holds exactly the in-class defaults, options round-trip
// through their echo, and errors name the file, the line and the key; the calibrated
// Jacobian file round-trips exactly and reports bad content by file, line and key.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/io/jacobian_calibration_file.hpp"
#include "vine/io/servo_yaml.hpp"

namespace vine::io {
namespace {

const RobotParameters kRobot = RobotParameters::paperDefault();

void expectSameOptions(const servo::ServoOptions& a, const servo::ServoOptions& b) {
  EXPECT_EQ(a.law.jacobian, b.law.jacobian);
  EXPECT_EQ(a.law.solver, b.law.solver);
  EXPECT_DOUBLE_EQ(a.law.control_period_s, b.law.control_period_s);
  EXPECT_DOUBLE_EQ(a.law.max_step_interval_s, b.law.max_step_interval_s);
  EXPECT_EQ(a.law.rate_limit_kpa_per_s, b.law.rate_limit_kpa_per_s);
  EXPECT_DOUBLE_EQ(a.law.target_inverse_depth_per_m, b.law.target_inverse_depth_per_m);
  EXPECT_DOUBLE_EQ(a.gains.kp_tuned_per_s, b.gains.kp_tuned_per_s);
  EXPECT_DOUBLE_EQ(a.gains.kd_tuned, b.gains.kd_tuned);
  EXPECT_DOUBLE_EQ(a.gains.conservative_factor, b.gains.conservative_factor);
  EXPECT_EQ(a.gains.length_aware, b.gains.length_aware);
  EXPECT_DOUBLE_EQ(a.gains.max_length_scale, b.gains.max_length_scale);
  EXPECT_DOUBLE_EQ(a.rate.filter_time_constant_s, b.rate.filter_time_constant_s);
  EXPECT_DOUBLE_EQ(a.rate.max_gap_s, b.rate.max_gap_s);
  const servo::CalibrationOptions &c = a.calibration, &d = b.calibration;
  EXPECT_DOUBLE_EQ(c.delta_kpa, d.delta_kpa);
  EXPECT_EQ(c.strokes_per_spam, d.strokes_per_spam);
  EXPECT_DOUBLE_EQ(c.min_settle_wait_s, d.min_settle_wait_s);
  EXPECT_DOUBLE_EQ(c.settle_speed_per_s, d.settle_speed_per_s);
  EXPECT_EQ(c.window_samples, d.window_samples);
  EXPECT_DOUBLE_EQ(c.settle_timeout_s, d.settle_timeout_s);
  EXPECT_DOUBLE_EQ(c.target_lost_timeout_s, d.target_lost_timeout_s);
  EXPECT_DOUBLE_EQ(c.reacquire_timeout_s, d.reacquire_timeout_s);
  EXPECT_EQ(c.max_target_losses, d.max_target_losses);
  EXPECT_DOUBLE_EQ(c.min_response_to_noise, d.min_response_to_noise);
  EXPECT_DOUBLE_EQ(c.min_response, d.min_response);
  EXPECT_DOUBLE_EQ(c.min_column_ratio, d.min_column_ratio);
  EXPECT_DOUBLE_EQ(c.min_singular_value_ratio, d.min_singular_value_ratio);
  EXPECT_EQ(c.require_positive_span, d.require_positive_span);
  EXPECT_DOUBLE_EQ(c.max_bend_deg, d.max_bend_deg);
  EXPECT_DOUBLE_EQ(c.max_stroke_growth, d.max_stroke_growth);
  EXPECT_DOUBLE_EQ(c.min_preload_response, d.min_preload_response);
  EXPECT_DOUBLE_EQ(c.max_repeat_disagreement, d.max_repeat_disagreement);
  EXPECT_DOUBLE_EQ(c.max_up_return_disagreement, d.max_up_return_disagreement);
  EXPECT_EQ(c.hold_growth, d.hold_growth);
  EXPECT_DOUBLE_EQ(c.retry_after_growth_alpha, d.retry_after_growth_alpha);
  EXPECT_EQ(c.retries_at_once, d.retries_at_once);
  EXPECT_EQ(a.spin.estimator, b.spin.estimator);
  EXPECT_DOUBLE_EQ(a.spin.unobservable_cone_rad, b.spin.unobservable_cone_rad);
  EXPECT_DOUBLE_EQ(a.spin.imu_timeout_s, b.spin.imu_timeout_s);
  EXPECT_DOUBLE_EQ(a.spin.bend_scale_forgetting, b.spin.bend_scale_forgetting);
  EXPECT_DOUBLE_EQ(a.spin.max_bend_scale, b.spin.max_bend_scale);
  EXPECT_DOUBLE_EQ(a.spin.bend_scale_prior_weight, b.spin.bend_scale_prior_weight);
  EXPECT_EQ(a.spin.bend_check_droop, b.spin.bend_check_droop);
  EXPECT_DOUBLE_EQ(a.spin.max_droop_rad, b.spin.max_droop_rad);
  EXPECT_DOUBLE_EQ(a.spin.droop_prior_weight, b.spin.droop_prior_weight);
  EXPECT_DOUBLE_EQ(a.waypoints.aligned_threshold_rad, b.waypoints.aligned_threshold_rad);
  EXPECT_DOUBLE_EQ(a.waypoints.aligned_dwell_s, b.waypoints.aligned_dwell_s);
  EXPECT_EQ(a.waypoints.advance_when_aligned, b.waypoints.advance_when_aligned);
  EXPECT_DOUBLE_EQ(a.target_lost_timeout_s, b.target_lost_timeout_s);
  EXPECT_EQ(a.stop_growth_on_loss, b.stop_growth_on_loss);
  EXPECT_EQ(a.desired_feature_px.has_value(), b.desired_feature_px.has_value());
}

TEST(ServoYaml, ConfigFileHoldsTheDefaults) {
  const servo::ServoOptions loaded = loadServoYaml(VINE_SOURCE_DIR "/config/servo.yaml", kRobot);
  expectSameOptions(loaded, servo::ServoOptions{});
}

TEST(ServoYaml, EchoRoundTrips) {
  servo::ServoOptions options;
  options.law.jacobian = servo::JacobianSource::kModel;
  options.law.solver = servo::RateSolver::kClippedPseudoInverse;
  options.law.rate_limit_kpa_per_s = 12.5;
  options.gains.kd_tuned = 1.25;
  options.spin.estimator = servo::SpinEstimatorKind::kEq50;
  options.spin.unobservable_cone_rad = 0.2;
  options.desired_feature_px = Eigen::Vector2d(300.5, 250.25);
  options.stop_growth_on_loss = true;
  const servo::ServoOptions back = parseServoYaml(servoYamlText(options), "echo", kRobot);
  expectSameOptions(back, options);
  EXPECT_EQ(*back.desired_feature_px, *options.desired_feature_px);
  expectSameOptions(parseServoYaml(servoYamlText(servo::ServoOptions{}), "echo", kRobot),
                    servo::ServoOptions{});
}

std::string errorOf(const std::string& text) {
  try {
    parseServoYaml(text, "servo.yaml", kRobot);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(ServoYaml, ErrorsNameFileLineAndKey) {
  const std::string kd = errorOf("gains:\n  kp_tuned_per_s: 8\n  kd_tuned: -1\n");
  EXPECT_EQ(kd.rfind("servo.yaml:3: gains.kd_tuned:", 0), 0u) << kd;
  EXPECT_NE(errorOf("law:\n  jacobain: model\n").find("servo.yaml:2: unknown key 'law.jacobain'"),
            std::string::npos)
      << errorOf("law:\n  jacobain: model\n");
  EXPECT_NE(errorOf("law:\n  solver: newton\n")
                .find("law.solver: 'newton' is not one of bvls, pseudo_inverse"),
            std::string::npos);
  const std::string cone = errorOf("spin:\n  unobservable_cone_deg: 95\n");
  EXPECT_EQ(cone.rfind("servo.yaml:2: spin.unobservable_cone_deg:", 0), 0u) << cone;
  const std::string droop = errorOf("spin:\n  bend_check_droop: true\n  max_droop_deg: 95\n");
  EXPECT_EQ(droop.rfind("servo.yaml:3: spin.max_droop_deg:", 0), 0u) << droop;
  const std::string droop_prior = errorOf("spin:\n  droop_prior_weight: 0\n");
  EXPECT_EQ(droop_prior.rfind("servo.yaml:2: spin.droop_prior_weight:", 0), 0u) << droop_prior;
  EXPECT_NE(errorOf("spin:\n  bend_check_droop: maybe\n").find("spin.bend_check_droop"), std::string::npos)
      << errorOf("spin:\n  bend_check_droop: maybe\n");
  EXPECT_NE(errorOf("calibration:\n  delta_kpa: 50\n").find("calibration.delta_kpa:"),
            std::string::npos);
  EXPECT_NE(errorOf("desired_feature_px: [1, 2, 3]\n").find("desired_feature_px"),
            std::string::npos);
}

servo::JacobianCalibrationRecord sampleRecord() {
  servo::JacobianCalibrationRecord r;
  r.image_jacobian_x_per_kpa = {0.1, -0.05 + 1e-17, -0.05};
  r.image_jacobian_y_per_kpa = {0.0, 0.0866, -0.0866};
  r.alpha = 0.7;
  r.pressures_kpa = {0, 0, 0};
  r.utime_us = 1700000000123456;
  r.s0 = {0.012, -1.0 / 3.0};
  r.feature_noise = 0.0011;
  r.delta_kpa = 0.5;
  r.strokes_per_spam = 2;
  r.has_gravity = true;
  r.gravity_camera = {0.01, 9.8, -0.3};
  return r;
}

TEST(JacobianCalibrationFile, RoundTripsExactly) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "vine_servo_io_test_calibration.yaml").string();
  const servo::JacobianCalibrationRecord r = sampleRecord();
  writeJacobianCalibration(r, path);
  const servo::JacobianCalibrationRecord back = loadJacobianCalibration(path);
  EXPECT_EQ(back.image_jacobian_x_per_kpa, r.image_jacobian_x_per_kpa);
  EXPECT_EQ(back.image_jacobian_y_per_kpa, r.image_jacobian_y_per_kpa);
  EXPECT_EQ(back.alpha, r.alpha);
  EXPECT_EQ(back.pressures_kpa, r.pressures_kpa);
  EXPECT_EQ(back.utime_us, r.utime_us);
  EXPECT_EQ(back.s0, r.s0);
  EXPECT_EQ(back.feature_noise, r.feature_noise);
  EXPECT_EQ(back.delta_kpa, r.delta_kpa);
  EXPECT_EQ(back.strokes_per_spam, r.strokes_per_spam);
  EXPECT_TRUE(back.has_gravity);
  EXPECT_EQ(back.gravity_camera, r.gravity_camera);
  const servo::CalibratedJacobian c = loadCalibratedJacobian(path);
  EXPECT_EQ(c.D_p_s(1, 2), -0.0866);
  servo::JacobianCalibrationRecord no_gravity = r;
  no_gravity.has_gravity = false;
  EXPECT_FALSE(parseJacobianCalibration(jacobianCalibrationYamlText(no_gravity), "x").has_gravity);
  std::remove(path.c_str());
}

TEST(JacobianCalibrationFile, ErrorsNameFileLineAndKey) {
  std::string text = jacobianCalibrationYamlText(sampleRecord());
  auto errorOf = [](const std::string& t) {
    try {
      parseJacobianCalibration(t, "cal.yaml");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string bad = text;
  bad.replace(bad.find("alpha: 0.7"), 10, "alpha: -1");
  EXPECT_EQ(errorOf(bad).rfind("cal.yaml:4: alpha:", 0), 0u) << errorOf(bad);
  bad = text;
  bad.replace(bad.find("  y: [") + 6, 1, "abc");  // the first number of row y
  EXPECT_NE(errorOf(bad).find("image_jacobian_per_kpa.y[0]"), std::string::npos) << errorOf(bad);
  bad = text + "extra: 1\n";
  EXPECT_NE(errorOf(bad).find("unknown key 'extra'"), std::string::npos);
  bad = text;
  bad.replace(bad.find("format: vine.jacobian_calibration.v1"), 36, "format: something.else");
  EXPECT_NE(errorOf(bad).find("cal.yaml:2: format:"), std::string::npos) << errorOf(bad);
  EXPECT_THROW(loadJacobianCalibration("/nonexistent/cal.yaml"), InvalidInput);
}

}  // namespace
}  // namespace vine::io
