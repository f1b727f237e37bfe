// The online Jacobian (online_jacobian.hpp): RLS with forgetting converges on a plant whose
// Jacobian differs from the calibration (twice as large and turned, as a robot grown to
// twice its calibration length with a wrong model), keeps growth and spin out of J_hat,
// waits for excitation, bounds each step, and is reset by a recalibration. Then the servo
// with it on: a plant calibrated at alpha 0.5 that grows to alpha 1.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>

#include "servo_plant.hpp"
#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/servo/online_jacobian.hpp"

namespace vine::servo {
namespace {

using vine::testing::Sampler;

ImageJacobian calibratedJacobian() {
  ImageJacobian J;
  for (int i = 0; i < 3; ++i) {
    const double psi = M_PI / 2 + 2 * M_PI * i / 3;
    J.col(i) = 0.05 * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  return J;
}

// A linear plant ds = J_true dp + j_alpha dalpha (+ noise), seen by a camera spinning by
// beta: s_cam = R2(beta)^T s_0.
struct LinearPlant {
  ImageJacobian J_true;
  Eigen::Vector2d growth_column = Eigen::Vector2d(0.02, -0.03);  // per unit alpha
  double noise = 0.0005;
  Eigen::Vector2d s0 = Eigen::Vector2d(0.1, -0.05);
  Pressures p = Pressures::Constant(3.0);
  double alpha = 0.5;
  double beta = 0.0;
  std::int64_t utime_us = 0;

  OnlineJacobianSample step(Sampler& sampler, double pressure_step_kpa, double alpha_step,
                            double beta_step) {
    Pressures dp;
    for (int i = 0; i < 3; ++i) dp[i] = sampler.uniform(-1, 1) * pressure_step_kpa;
    dp = (p + dp).cwiseMax(0.0).cwiseMin(10.0) - p;
    p += dp;
    alpha += alpha_step;
    beta += beta_step;
    s0 += J_true * dp + growth_column * alpha_step;
    utime_us += 33333;
    OnlineJacobianSample sample;
    sample.utime_us = utime_us;
    sample.s = imagePlaneRotation(beta).transpose() * s0 +
               noise * Eigen::Vector2d(sampler.uniform(-1.7, 1.7), sampler.uniform(-1.7, 1.7));
    sample.beta_rad = beta;
    sample.pressures_kpa = p;
    sample.alpha = alpha;
    return sample;
  }
};

double relativeError(const ImageJacobian& J, const ImageJacobian& truth) {
  return (J - truth).norm() / truth.norm();
}

TEST(OnlineJacobian, ConvergesToAJacobianTwiceAsLargeAndTurned) {
  const ImageJacobian J_cal = calibratedJacobian();
  LinearPlant plant;
  plant.J_true = 2.0 * imagePlaneRotation(0.5) * J_cal;  // x2 and 29 deg off
  OnlineJacobianOptions options;
  options.enabled = true;
  OnlineJacobian online(options);
  online.reset(J_cal, plant.alpha);
  Sampler sampler(71);
  ASSERT_GT(relativeError(J_cal, plant.J_true), 0.6);
  for (int k = 0; k < 600; ++k) {  // 20 s at 30 Hz, growing and spinning
    online.update(plant.step(sampler, 0.15, 0.001, 0.002));
  }
  EXPECT_GT(online.updates(), 40);
  EXPECT_LT(relativeError(online.jacobian(), plant.J_true), 0.05)
      << online.jacobian() << "\nvs\n" << plant.J_true;
  EXPECT_NEAR(online.alphaRef(), plant.alpha, 0.05);
}

// Without the growth regressor, growth would leak into J_hat; without the spin rotation, the
// camera's spin would. Here pressures barely move (below the excitation threshold) while the
// robot grows and the camera spins: J_hat must stay exactly as calibrated.
TEST(OnlineJacobian, NoUpdateWithoutExcitation) {
  const ImageJacobian J_cal = calibratedJacobian();
  LinearPlant plant;
  plant.J_true = 2.0 * J_cal;
  OnlineJacobianOptions options;
  options.enabled = true;
  OnlineJacobian online(options);
  online.reset(J_cal, plant.alpha);
  Sampler sampler(72);
  for (int k = 0; k < 300; ++k) online.update(plant.step(sampler, 0.002, 0.002, 0.01));
  EXPECT_EQ(online.updates(), 0);
  EXPECT_MATRIX_NEAR(online.jacobian(), J_cal, 0.0);
}

// Growth and spin with excitation: the growth column and the rotation keep J_hat right
// where the plant's J equals the calibration.
TEST(OnlineJacobian, GrowthAndSpinDoNotLeakIntoTheEstimate) {
  const ImageJacobian J_cal = calibratedJacobian();
  LinearPlant plant;
  plant.J_true = J_cal;
  plant.growth_column = Eigen::Vector2d(0.3, -0.4);  // strong parallax
  OnlineJacobianOptions options;
  options.enabled = true;
  OnlineJacobian online(options);
  online.reset(J_cal, plant.alpha);
  Sampler sampler(73);
  for (int k = 0; k < 600; ++k) online.update(plant.step(sampler, 0.15, 0.001, 0.005));
  EXPECT_GT(online.updates(), 40);
  EXPECT_LT(relativeError(online.jacobian(), J_cal), 0.05) << online.jacobian();
}

TEST(OnlineJacobian, EachUpdateIsBoundedAndARecalibrationResets) {
  const ImageJacobian J_cal = calibratedJacobian();
  LinearPlant plant;
  plant.J_true = 5.0 * J_cal;
  plant.noise = 0.0;
  OnlineJacobianOptions options;
  options.enabled = true;
  options.max_step_fraction = 0.05;
  OnlineJacobian online(options);
  online.reset(J_cal, plant.alpha);
  Sampler sampler(74);
  for (int k = 0; k < 200; ++k) {
    const ImageJacobian before = online.jacobian();
    if (online.update(plant.step(sampler, 0.2, 0.0, 0.0))) {
      EXPECT_LE((online.jacobian() - before).norm(), 0.05 * before.norm() * (1 + 1e-12));
    }
  }
  EXPECT_GT(online.updates(), 10);
  EXPECT_GT(online.jacobian().norm(), 1.3 * J_cal.norm());
  online.reset(J_cal, 0.7);
  EXPECT_MATRIX_NEAR(online.jacobian(), J_cal, 0.0);
  EXPECT_EQ(online.updates(), 0);
  EXPECT_EQ(online.alphaRef(), 0.7);
}

// An update that would leave J_hat (near) rank-deficient is refused: the plant here moves
// the feature along one image direction only.
TEST(OnlineJacobian, RefusesARankDeficientUpdate) {
  const ImageJacobian J_cal = calibratedJacobian();
  LinearPlant plant;
  plant.J_true = J_cal;
  plant.J_true.row(1).setZero();
  plant.noise = 0.0;
  OnlineJacobianOptions options;
  options.enabled = true;
  options.max_step_fraction = 1.0;
  OnlineJacobian online(options);
  online.reset(J_cal, plant.alpha);
  Sampler sampler(75);
  for (int k = 0; k < 300; ++k) online.update(plant.step(sampler, 0.2, 0.0, 0.0));
  EXPECT_GT(online.refusals(), 0);
  const Eigen::Vector2d sigma = Eigen::JacobiSVD<ImageJacobian>(online.jacobian()).singularValues();
  EXPECT_GE(sigma[1] / sigma[0], options.min_singular_value_ratio);
}

// The message of validate()'s exception starts with the field's name.
std::string validationMessage(const OnlineJacobianOptions& o) {
  try {
    o.validate();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(OnlineJacobian, BadOptionsNameTheField) {
  OnlineJacobianOptions o;
  o.forgetting = 0.0;
  EXPECT_EQ(validationMessage(o).rfind("online_jacobian.forgetting:", 0), 0u);
  o = {};
  o.min_excitation_kpa = -1;
  EXPECT_EQ(validationMessage(o).rfind("online_jacobian.min_excitation_kpa:", 0), 0u);
  o = {};
  o.max_covariance_per_kpa2 = 0.5;
  EXPECT_EQ(validationMessage(o).rfind("online_jacobian.max_covariance_per_kpa2:", 0), 0u);
  EXPECT_EQ(validationMessage(OnlineJacobianOptions{}), "");
}

// The servo with the online Jacobian on: calibrated at alpha 0.5, the plant (libvine's
// kinematics, 0.5 Hz pressure dynamics, feature noise) grows to alpha 1 in 10 s, where its
// J_s is about twice the calibrated one, while the servo follows a new target every 2 s
// (14 s more at alpha 1). The J_hat the
// servo uses ends nearer the true J_s (finite differences on the plant) than the calibrated
// one; with the option off it stays as calibrated.
double jacobianErrorAfterGrowth(bool online) {
  testing::PlantOptions plant_options;
  plant_options.alpha = 0.5;
  plant_options.feature_noise = 0.0005;
  testing::SimulatedVine plant(plant_options);
  ServoOptions options;
  options.waypoints.advance_when_aligned = false;
  options.online_jacobian.enabled = online;
  ServoController servo(options, plant_options.robot, plant_options.camera);
  testing::ClosedLoop loop(plant, servo);
  for (int id = 1; id <= 14; ++id) servo.addWaypoint({id, DesignationKind::kObject, {}});
  loop.setTarget(1, Eigen::Vector3d::UnitZ());
  loop.runUntilCalibrated(120.0);
  EXPECT_EQ(servo.state(), ServoState::kServoing);
  plant.setGrowthRate(0.05);
  for (int id = 2; id <= 14; ++id) {  // a new target every 2 s, 12 deg off the base axis
    if (id == 7) plant.setGrowthRate(0.0);  // alpha 1 reached (10 s at 5 %/s)
    loop.setTarget(id, testing::directionOffAxis(12.0 * M_PI / 180.0, 1.3 * id));
    bool first = true;
    loop.run(2.0, [&](double) {
      const OperatorCommand command = first ? OperatorCommand::kNextWaypoint : OperatorCommand::kNone;
      first = false;
      return command;
    });
  }
  // The truth at the final pose: the model's J_s at beta 0, s = 0 (the plant is the model).
  ImageJacobianPoint at;
  at.alpha = plant.alpha();
  at.pressures_kpa = plant.pressures();
  const ImageJacobian truth = modelImageJacobian(plant.model(), at);
  const ImageJacobian used = compensateSpin(servo.output().status.image_jacobian, -plant.beta());
  if (online) {
    EXPECT_GT(servo.output().status.online_jacobian_updates, 5);
    std::printf("online updates: %d\n", servo.output().status.online_jacobian_updates);
  }
  return relativeError(online ? used : servo.calibration()->D_p_s, truth);
}

TEST(OnlineJacobian, ServoTracksTheJacobianOfAGrowingRobot) {
  const double fixed = jacobianErrorAfterGrowth(false);
  const double online = jacobianErrorAfterGrowth(true);
  std::printf("J_hat relative error at alpha ~1: fixed %.2f, online %.2f\n", fixed, online);
  EXPECT_GT(fixed, 0.3);
  EXPECT_LT(online, 0.5 * fixed);
}

}  // namespace
}  // namespace vine::servo
