// Camera spin (Sec. IV-D.2): the sign of Eq. 50 against Eq. 36, spin correction (Eq. 51) undoing
// a turned camera, the 60-degree diagonal bend where Eq. 50 is ~18 degrees off and the
// model-aided estimate is right, and the unobservable case (gravity on the optical axis).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/servo/image_jacobian.hpp"
#include "vine/servo/spin_estimator.hpp"

namespace vine::servo {
namespace {

using vine::testing::Sampler;
constexpr double kDeg = M_PI / 180.0;

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

// What the camera-mounted IMU reads for a tip at R_BaseTip and a camera turned by beta.
Eigen::Vector3d imuReading(const Eigen::Matrix3d& R_BaseTip, double beta_rad,
                           const Eigen::Vector3d& g_Base) {
  return 9.81 * (R_BaseTip * rotationTipCam(beta_rad)).transpose() * g_Base;
}

// sPAM pressures (p2 = 0) that bend the robot by theta toward phi, by Newton on (u, v).
Pressures bendToward(const KinematicsModel& model, double theta_rad, double phi_rad) {
  const Eigen::Vector2d target(theta_rad * std::cos(phi_rad), theta_rad * std::sin(phi_rad));
  Pressures p(1.0, 0.0, 1.0);
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d uv = model.arcCoordinates(1.0, p).tail<2>();
    const Eigen::Matrix<double, 3, 4> D = model.D_q_arcCoordinates(1.0, p);
    Eigen::Matrix2d D_p13;
    D_p13 << D(1, 1), D(1, 3), D(2, 1), D(2, 3);
    const Eigen::Vector2d step = D_p13.partialPivLu().solve(target - uv);
    p[0] = std::max(p[0] + step[0], 0.0);
    p[2] = std::max(p[2] + step[1], 0.0);
  }
  return p;
}

TEST(Spin, Eq50SignMatchesEq36) {
  Sampler sampler(61);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d g_Tip(sampler.uniform(-1, 1), sampler.uniform(-1, 1),
                                sampler.uniform(-1, 1));
    const double beta = sampler.uniform(-3.0, 3.0);
    // The camera turned by Eq. 36 (R_TipCam = Rz(beta)) reads g_Cam = Rz(beta)^T g_Tip.
    const Eigen::Vector3d g_Cam = rotationTipCam(beta).transpose() * g_Tip;
    EXPECT_NEAR(wrap(eq50BetaRad(g_Tip, g_Cam) - beta), 0.0, 1e-12);
    // The printed order, atan2(g_y, g_x) - atan2(g0_y, g0_x), returns -beta.
    const double printed = std::atan2(g_Cam.y(), g_Cam.x()) - std::atan2(g_Tip.y(), g_Tip.x());
    EXPECT_NEAR(wrap(printed + beta), 0.0, 1e-12);
  }
}

// The camera turned by beta (unknown to the calibration, made at beta = 0): the calibrated
// Jacobian compensated with the IMU's beta (Eq. 51) predicts the feature motion of the turned
// camera; the uncompensated one does not.
TEST(Spin, CorrectionUndoesATurnedCamera) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Eigen::Vector3d g_Base = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d d_Base = Eigen::Vector3d(0.05, -0.03, 1.0).normalized();  // far target
  auto feature = [&](const Pressures& p, double beta) {
    const Eigen::Matrix3d R_BaseCam = model.tipPose(1.0, p).R_BaseTip * rotationTipCam(beta);
    return projectDirection(R_BaseCam, d_Base).s;
  };
  auto measuredJacobian = [&](double beta) {  // finite-difference "calibration"
    ImageJacobian J;
    for (int i = 0; i < 3; ++i) {
      const Pressures p = 1e-4 * Pressures::Unit(i);
      J.col(i) = (feature(p, beta) - feature(Pressures::Zero(), beta)) / 1e-4;
    }
    return J;
  };
  const ImageJacobian J_hat = measuredJacobian(0.0);
  SpinEstimator estimator;
  const Eigen::Matrix3d R_straight = Eigen::Matrix3d::Identity();
  estimator.setReference(gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, g_Base)));
  for (const double beta : {25 * kDeg, -70 * kDeg, 160 * kDeg}) {
    const SpinEstimate& estimate =
        estimator.update(imuReading(R_straight, beta, g_Base), R_straight);
    ASSERT_TRUE(estimate.observable);
    EXPECT_NEAR(wrap(estimate.beta_rad - beta), 0.0, 1e-12);
    const ImageJacobian J_turned = measuredJacobian(beta);
    EXPECT_MATRIX_NEAR(compensateSpin(J_hat, estimate.beta_rad), J_turned, 2e-3 * J_hat.norm());
    EXPECT_GT((J_hat - J_turned).norm(), 0.3 * J_hat.norm());
  }
}

// DESIGN.md section 3: horizontal base, the robot bent 60 degrees toward a diagonal. Eq. 50
// reads the bend's own turn of gravity as spin (~18 degrees); the model-aided estimate does not.
TEST(Spin, ModelAidedStaysRightForADiagonalBendWhereEq50IsOff18Degrees) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Eigen::Vector3d g_Base = Eigen::Vector3d::UnitY();  // base +z horizontal
  const Pressures p = bendToward(model, 60 * kDeg, 45 * kDeg);
  const ArcParameters arc = model.arcParameters(1.0, p);
  ASSERT_NEAR(arc.theta_rad, 60 * kDeg, 1e-9);
  ASSERT_NEAR(arc.phi_rad, 45 * kDeg, 1e-9);
  const Eigen::Matrix3d R_straight = model.tipPose(1.0, Pressures::Zero()).R_BaseTip;
  const Eigen::Matrix3d R_bent = model.tipPose(1.0, p).R_BaseTip;
  SpinOptions eq50_options, model_options;
  eq50_options.estimator = SpinEstimatorKind::kEq50;
  model_options.estimator = SpinEstimatorKind::kModelAided;
  SpinEstimator eq50(eq50_options), aided(model_options);
  const GravityReference reference =
      gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, g_Base));
  eq50.setReference(reference);
  aided.setReference(reference);
  for (const double beta : {0.0, 30 * kDeg, -100 * kDeg}) {
    const Eigen::Vector3d g_Cam = imuReading(R_bent, beta, g_Base);
    const double eq50_error = wrap(eq50.update(g_Cam, R_bent).beta_rad - beta);
    const double aided_error = wrap(aided.update(g_Cam, R_bent).beta_rad - beta);
    std::printf("diagonal 60 deg bend, beta %.0f deg: Eq. 50 off by %.2f deg, "
                "model-aided by %.2g deg\n",
                beta / kDeg, eq50_error / kDeg, aided_error / kDeg);
    EXPECT_NEAR(std::fabs(eq50_error) / kDeg, 18.0, 1.0);
    EXPECT_NEAR(aided_error, 0.0, 1e-9);
    EXPECT_EQ(aided.estimate().estimator, SpinEstimatorKind::kModelAided);
  }
}

// Base vertical (gravity along the straight robot's optical axis): beta is unobservable when
// straight (held and flagged), observable again when bent.
TEST(Spin, GravityOnTheOpticalAxisHoldsBeta) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Eigen::Vector3d g_Base = Eigen::Vector3d::UnitZ();  // looking straight down
  const Eigen::Matrix3d R_straight = model.tipPose(1.0, Pressures::Zero()).R_BaseTip;
  const Eigen::Matrix3d R_bent = model.tipPose(1.0, Pressures(2.0, 0.0, 0.0)).R_BaseTip;
  SpinOptions model_options;
  model_options.estimator = SpinEstimatorKind::kModelAided;
  SpinEstimator aided(model_options);
  aided.setReference(gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, g_Base)));
  const SpinEstimate first = aided.update(imuReading(R_bent, 0.4, g_Base), R_bent);
  ASSERT_TRUE(first.observable);
  EXPECT_NEAR(first.beta_rad, 0.4, 1e-9);
  const SpinEstimate held = aided.update(imuReading(R_straight, 1.2, g_Base), R_straight);
  EXPECT_FALSE(held.observable);
  EXPECT_TRUE(held.held);
  EXPECT_EQ(held.beta_rad, first.beta_rad);
  // Eq. 50's reference is itself on the axis: never observable here.
  SpinOptions eq50_options;
  eq50_options.estimator = SpinEstimatorKind::kEq50;
  SpinEstimator eq50(eq50_options);
  eq50.setReference(gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, g_Base)));
  EXPECT_FALSE(eq50.update(imuReading(R_bent, 0.4, g_Base), R_bent).observable);
  EXPECT_EQ(eq50.estimate().beta_rad, 0.0);
}

// The bend-checked estimate (the default) on a robot growing from alpha_start to full length
// at fixed pressures, whose true bend is true_fraction of the model's (bending toward phi;
// phi = 90 deg is in the vertical plane through the optical axis, where the elevation from
// gravity sees the bend) and which sags as a cantilever, pitched down by true_droop_deg
// alpha^3 |z x g| (the model has no gravity), with the camera turned by beta. Returns the
// errors [deg] of Eq. 50, model-aided and bend-checked after `samples` IMU samples, and the
// bend scale k and droop coefficient c [deg].
struct BendCheck {
  double eq50_deg, model_deg, checked_deg, k, droop_deg;
};

struct GrowingRobot {
  double model_theta_deg = 40.0;  // the model's bend at full length
  double true_fraction = 1.0;
  double true_droop_deg = 0.0;
  double phi_deg = 60.0;
  double beta_deg = 25.0;
  double alpha_start = 0.4;
  int samples = 600;
  bool estimate_droop = false;  // spin.bend_check_droop (off by default)
};

BendCheck bendCheck(const GrowingRobot& robot) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Eigen::Vector3d g_Base = Eigen::Vector3d::UnitY();  // horizontal base, image down
  const Eigen::Matrix3d R_straight = model.tipPose(robot.alpha_start, Pressures::Zero()).R_BaseTip;
  const Pressures p = bendToward(model, robot.model_theta_deg * kDeg, robot.phi_deg * kDeg);
  const GravityReference reference =
      gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, g_Base));
  SpinOptions options;
  options.bend_check_droop = robot.estimate_droop;
  SpinEstimators estimators(options);  // all three on the same samples
  estimators.setReference(reference);
  Sampler noise(81);
  const double beta = robot.beta_deg * kDeg;
  for (int k = 0; k < robot.samples; ++k) {
    const double alpha = robot.alpha_start + (1.0 - robot.alpha_start) * k / (robot.samples - 1);
    const Eigen::Matrix3d R_model = model.tipPose(alpha, p).R_BaseTip;
    const Eigen::Matrix3d R_bent = scaledBend(R_model, robot.true_fraction);
    const Eigen::Vector3d across = R_bent.col(2).cross(g_Base);  // turning z toward g: down
    const double droop_rad = robot.true_droop_deg * kDeg * alpha * alpha * alpha * across.norm();
    const Eigen::Matrix3d R_true = Eigen::AngleAxisd(droop_rad, across.normalized()) * R_bent;
    Eigen::Vector3d g_Cam = imuReading(R_true, beta, g_Base);
    for (int i = 0; i < 3; ++i) g_Cam[i] += noise.uniform(-0.05, 0.05);  // m/s^2
    estimators.update(g_Cam, R_model, alpha);
  }
  const auto& all = estimators.all();
  const auto errorDeg = [&](SpinEstimatorKind kind) {
    return wrap(all[SpinEstimators::kindIndex(kind)].beta_rad - beta) / kDeg;
  };
  const SpinEstimate& checked = all[SpinEstimators::kindIndex(SpinEstimatorKind::kBendChecked)];
  return {errorDeg(SpinEstimatorKind::kEq50), errorDeg(SpinEstimatorKind::kModelAided),
          errorDeg(SpinEstimatorKind::kBendChecked), checked.bend_scale,
          checked.droop_coefficient_rad / kDeg};
}

void print(const char* what, const BendCheck& c) {
  std::printf("%s: Eq. 50 %.2f, model-aided %.2f, bend-checked %.2f deg, k %.3f, c %.2f deg\n", what,
              c.eq50_deg, c.model_deg, c.checked_deg, c.k, c.droop_deg);
}

// The estimators run side by side (VINE_SPIN_ESTIMATES) are each exactly the estimator of its
// kind run alone on the same samples; the one in use is servo.yaml's, and with none in use
// beta stays 0 and held while the others still estimate.
TEST(Spin, EstimatorsSideBySideAreEachTheEstimatorAlone) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Eigen::Matrix3d R_straight = model.tipPose(0.5, Pressures::Zero()).R_BaseTip;
  const Eigen::Matrix3d R_bent = model.tipPose(0.5, bendToward(model, 35 * kDeg, 50 * kDeg)).R_BaseTip;
  const GravityReference reference =
      gravityReferenceAt(R_straight, imuReading(R_straight, 0.0, Eigen::Vector3d::UnitY()));
  for (const SpinEstimatorKind in_use : {SpinEstimatorKind::kNone, SpinEstimatorKind::kEq50,
                                         SpinEstimatorKind::kModelAided, SpinEstimatorKind::kBendChecked}) {
    SpinOptions options;
    options.estimator = in_use;
    SpinEstimators together(options);
    together.setReference(reference);
    std::vector<SpinEstimator> alone;
    for (const SpinEstimatorKind kind : {SpinEstimatorKind::kEq50, SpinEstimatorKind::kModelAided,
                                         SpinEstimatorKind::kBendChecked}) {
      SpinOptions own;
      own.estimator = kind;
      alone.emplace_back(own).setReference(reference);
    }
    Sampler noise(3);
    for (int k = 0; k < 50; ++k) {
      // The robot bends only 60 % of the model's bend, the camera turned by 20 deg.
      Eigen::Vector3d g_Cam = imuReading(scaledBend(R_bent, 0.6), 20 * kDeg, Eigen::Vector3d::UnitY());
      for (int i = 0; i < 3; ++i) g_Cam[i] += noise.uniform(-0.05, 0.05);
      together.update(g_Cam, R_bent);
      for (SpinEstimator& e : alone) e.update(g_Cam, R_bent);
    }
    for (int k = 0; k < SpinEstimators::kCount; ++k) {
      EXPECT_EQ(together.all()[k].beta_rad, alone[k].estimate().beta_rad) << kSpinEstimatorNames[k];
      EXPECT_EQ(together.all()[k].bend_scale, alone[k].estimate().bend_scale) << kSpinEstimatorNames[k];
      EXPECT_FALSE(together.all()[k].held);
    }
    EXPECT_NE(together.all()[0].beta_rad, together.all()[1].beta_rad);  // they do differ here
    EXPECT_EQ(together.inUse().estimator, in_use);
    if (in_use == SpinEstimatorKind::kNone) {
      EXPECT_EQ(together.inUse().beta_rad, 0.0);
      EXPECT_TRUE(together.inUse().held);
    } else {
      EXPECT_EQ(together.inUse().beta_rad, together.all()[SpinEstimators::kindIndex(in_use)].beta_rad);
    }
  }
}

// The model says 40 deg of bend, the robot does not bend at all (a stuck robot, a model far
// off): the elevation from gravity shows it, k goes toward 0 and the estimate is near Eq. 50's
// (here exact, the robot being straight). Bent obliquely, the model-aided estimate is then
// off by degrees (bent in the vertical plane, phi = 90, the bend does not turn gravity in the
// image and all three agree).
TEST(Spin, BendCheckFallsBackToEq50WhenTheModelsBendIsWrong) {
  for (const double phi_deg : {90.0, 60.0, -20.0}) {  // toward gravity, oblique, slightly up
    GrowingRobot robot;
    robot.true_fraction = 0.0;
    robot.phi_deg = phi_deg;
    const BendCheck c = bendCheck(robot);
    print(("model 40 deg, robot straight, phi " + std::to_string(static_cast<int>(phi_deg))).c_str(), c);
    if (phi_deg != 90.0) EXPECT_GT(std::fabs(c.model_deg), 4.0);
    EXPECT_LT(c.k, 0.1);
    EXPECT_NEAR(c.checked_deg, c.eq50_deg, 0.3);
    EXPECT_LT(std::fabs(c.checked_deg), 0.3);
  }
}

// The model right: k stays at 1 and the estimate is the model-aided one (where Eq. 50 is off).
// The model's bend 40 % too large (as in Fig. 19): k ~ 0.7 and the estimate beats both.
TEST(Spin, BendCheckKeepsARightModelAndScalesAWrongOne) {
  GrowingRobot robot;
  robot.model_theta_deg = 45.0;
  robot.beta_deg = -40.0;
  const BendCheck right = bendCheck(robot);
  print("model 45 deg, robot 45 deg", right);
  EXPECT_NEAR(right.k, 1.0, 0.03);
  EXPECT_NEAR(right.checked_deg, right.model_deg, 0.3);
  EXPECT_GT(std::fabs(right.eq50_deg), 3.0);
  robot.true_fraction = 0.7;
  const BendCheck wrong = bendCheck(robot);
  print("model 45 deg, robot 31.5 deg", wrong);
  EXPECT_NEAR(wrong.k, 0.7, 0.03);
  EXPECT_LT(std::fabs(wrong.checked_deg), 0.5 * std::min(std::fabs(wrong.eq50_deg), std::fabs(wrong.model_deg)));
}

// spin.bend_check_droop (opt-in). A robot that bends as the model says but sags as it grows (10 deg at full length, as a
// cantilever): the sag lowers the optical axis without turning gravity in the image, so beta
// is the model-aided one. Read as bend (the droop term off), the sag drives k away from 1 and
// beta off by degrees; with it, c takes the sag and k and beta stay right. The sag beside a
// wrong bend (k 0.7): both are found, growth telling them apart (the bend grows with alpha,
// the sag with alpha^3), partly: over the 2 s memory the robot grows from 0.8 to 1, where the
// two still look alike (k 0.77, c 7.7 deg; beta 0.8 deg off where Eq. 50 is 3.5 and
// model-aided 4.0).
TEST(Spin, BendCheckTellsASagFromAWrongBend) {
  GrowingRobot robot;
  robot.true_droop_deg = 10.0;
  robot.phi_deg = 45.0;
  const BendCheck read_as_bend = bendCheck(robot);  // the default: no droop term
  print("sag 10 deg, droop term off", read_as_bend);
  EXPECT_GT(std::fabs(read_as_bend.k - 1.0), 0.1);
  EXPECT_GT(std::fabs(read_as_bend.checked_deg), 1.0);
  robot.estimate_droop = true;
  const BendCheck sag = bendCheck(robot);
  print("sag 10 deg", sag);
  EXPECT_NEAR(sag.droop_deg, 10.0, 1.5);
  EXPECT_NEAR(sag.k, 1.0, 0.05);
  EXPECT_LT(std::fabs(sag.checked_deg), 0.3);
  EXPECT_LT(std::fabs(sag.model_deg), 0.3);  // the sag does not turn beta
  robot.true_fraction = 0.7;
  const BendCheck both = bendCheck(robot);
  print("sag 10 deg, bend 0.7 of the model's", both);
  EXPECT_NEAR(both.k, 0.7, 0.1);
  EXPECT_NEAR(both.droop_deg, 10.0, 3.0);
  EXPECT_LT(std::fabs(both.checked_deg), 0.5 * std::min(std::fabs(both.eq50_deg), std::fabs(both.model_deg)));
}

// Bending across gravity (phi = 0: the bend turns the optical axis sideways, its elevation
// unchanged to first order) the elevation says nothing about k: it stays near its prior, the
// model (k = 1), instead of following noise.
TEST(Spin, BendCheckHoldsWhereTheElevationSaysNothing) {
  GrowingRobot robot;
  robot.model_theta_deg = 30.0;
  robot.phi_deg = 0.0;
  robot.beta_deg = 10.0;
  robot.samples = 100;
  const BendCheck c = bendCheck(robot);
  print("bend across gravity", c);
  EXPECT_NEAR(c.k, 1.0, 0.1);
  EXPECT_NEAR(c.checked_deg, c.model_deg, 1.0);
}

TEST(Spin, ObservabilityConeAndOptions) {
  const double cone = 10 * kDeg;
  EXPECT_FALSE(gravityObservable(Eigen::Vector3d(std::sin(9 * kDeg), 0, std::cos(9 * kDeg)), cone));
  const double s11 = std::sin(11 * kDeg), c11 = std::cos(11 * kDeg);
  const double s5 = std::sin(5 * kDeg), c5 = std::cos(5 * kDeg);
  EXPECT_TRUE(gravityObservable(Eigen::Vector3d(s11, 0, -c11), cone));
  EXPECT_FALSE(gravityObservable(Eigen::Vector3d(0, s5, -c5), cone));
  SpinOptions none;
  none.estimator = SpinEstimatorKind::kNone;
  SpinEstimator off(none);
  off.setReference(GravityReference{});
  EXPECT_EQ(off.update(Eigen::Vector3d(1, 0, 0), Eigen::Matrix3d::Identity()).beta_rad, 0.0);
  SpinOptions bad;
  bad.unobservable_cone_rad = 2.0;
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = {};
  bad.max_bend_scale = 0.5;
  EXPECT_THROW(bad.validate(), InvalidInput);
  bad = {};
  bad.bend_scale_forgetting = 0.0;
  EXPECT_THROW(bad.validate(), InvalidInput);
}

}  // namespace
}  // namespace vine::servo
