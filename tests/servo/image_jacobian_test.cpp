// The Eigen image Jacobian (Eqs. 34-39) against finite differences of an actual projection
// through libvine's kinematics (finite depth and far targets, turned cameras included), a
// deliberately wrong Jacobian that the same check rejects, the equivalence of Eq. 51 with
// cV_f(beta), and the growth scaling of Sec. IV-B.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "support/finite_difference.hpp"
#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/kannala_brandt_camera.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::servo {
namespace {

using vine::testing::Sampler;

// A target point (finite depth) or direction (far) seen by the tip camera turned by beta.
struct Scene {
  Eigen::Vector3d target_Base;  // a point, or a direction when far
  bool far = false;
  double beta_rad = 0.0;
};

Eigen::Vector2d observe(const KinematicsModel& model, double alpha, const Pressures& p,
                        const Scene& scene) {
  const TipPose pose = model.tipPose(alpha, p);
  const Eigen::Matrix3d R_BaseCam = pose.R_BaseTip * rotationTipCam(scene.beta_rad);
  const Eigen::Vector3d d_Base =
      scene.far ? scene.target_Base : (scene.target_Base - pose.p_BaseTip_Base).eval();
  const Projection projection = projectDirection(R_BaseCam, d_Base);
  EXPECT_TRUE(projection.visible);
  return projection.s;
}

// Central differences in each pressure (one-sided second order at p = 0).
ImageJacobian finiteDifferenceImageJacobian(const KinematicsModel& model, double alpha,
                                            const Pressures& p, const Scene& scene) {
  Pressures step;
  for (int i = 0; i < 3; ++i) step[i] = p[i] < 1e-2 ? 1e-7 : 1e-5;
  return testing::finiteDifferenceJacobian([&](const Pressures& at) { return observe(model, alpha, at, scene); }, p,
                                           step, Pressures::Zero().eval(),
                                           [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return (a - b).eval(); });
}

ImageJacobianPoint pointFor(const KinematicsModel& model, double alpha, const Pressures& p,
                            const Scene& scene) {
  ImageJacobianPoint at;
  at.alpha = alpha;
  at.pressures_kpa = p;
  at.s = observe(model, alpha, p, scene);
  at.beta_rad = scene.beta_rad;
  if (!scene.far) {
    const TipPose pose = model.tipPose(alpha, p);
    const Eigen::Matrix3d R_BaseCam = pose.R_BaseTip * rotationTipCam(scene.beta_rad);
    const Eigen::Vector3d p_Cam = R_BaseCam.transpose() * (scene.target_Base - pose.p_BaseTip_Base);
    at.inverse_depth_per_m = 1.0 / p_Cam.z();
  }
  return at;
}

::testing::AssertionResult matchesFiniteDifferences(const KinematicsModel& model, double alpha,
                                                    const Pressures& p, const Scene& scene,
                                                    const ImageJacobian& J, double rel_tol) {
  const ImageJacobian J_fd = finiteDifferenceImageJacobian(model, alpha, p, scene);
  const double scale = std::max(1e-3, J_fd.norm());
  return vine::testing::matricesNear(J, J_fd, rel_tol * scale);
}

// A scene in front of the bent tip: a target near the optical axis.
Scene sceneFor(Sampler& sampler, const KinematicsModel& model, double alpha, const Pressures& p,
               bool far) {
  const TipPose pose = model.tipPose(alpha, p);
  Scene scene;
  scene.far = far;
  scene.beta_rad = sampler.uniform(-M_PI, M_PI);
  const Eigen::Vector3d d_Cam(sampler.uniform(-0.5, 0.5), sampler.uniform(-0.5, 0.5), 1.0);
  const Eigen::Vector3d d_Base = pose.R_BaseTip * rotationTipCam(scene.beta_rad) * d_Cam;
  scene.target_Base = far ? d_Base.normalized().eval()
                          : (pose.p_BaseTip_Base + sampler.uniform(0.3, 3.0) * d_Base).eval();
  return scene;
}

TEST(ImageJacobian, InteractionMatrixIsEq38AndFarFormIsEq39) {
  const Eigen::Vector2d s(0.3, -0.2);
  const InteractionMatrix L = pointInteractionMatrix(s, 0.5);
  InteractionMatrix expected;
  expected << -0.5, 0, 0.3 * 0.5, 0.3 * -0.2, -(1 + 0.09), -0.2,  //
      0, -0.5, -0.2 * 0.5, 1 + 0.04, -(0.3 * -0.2), -0.3;
  EXPECT_MATRIX_NEAR(L, expected, 1e-15);
  const InteractionMatrix L_far = pointInteractionMatrix(s, 0.0);
  EXPECT_MATRIX_NEAR(L_far.leftCols<3>(), (Eigen::Matrix<double, 2, 3>::Zero()), 0.0);
  EXPECT_MATRIX_NEAR(L_far.rightCols<3>(), expected.rightCols<3>(), 0.0);
}

TEST(ImageJacobian, EqualsFiniteDifferencesOfTheProjection) {
  Sampler sampler(41);
  for (int trial = 0; trial < 200; ++trial) {
    const KinematicsModel model(sampler.robot());
    const double alpha = sampler.uniform(0.1, 1.0);
    const Pressures p = trial % 10 == 0 ? Pressures::Zero().eval() : sampler.pressures(14.0);
    for (const bool far : {true, false}) {
      const Scene scene = sceneFor(sampler, model, alpha, p, far);
      const ImageJacobian J = modelImageJacobian(model, pointFor(model, alpha, p, scene));
      EXPECT_TRUE(matchesFiniteDifferences(model, alpha, p, scene, J, 1e-5))
          << "trial " << trial << (far ? " far" : " near");
    }
  }
}

// The check can fail: the opposite sign of beta in Eq. 36 (or a missing cV_f) is rejected.
TEST(ImageJacobian, CheckRejectsAWrongSpinSign) {
  Sampler sampler(42);
  int rejected = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const KinematicsModel model(sampler.robot());
    const Pressures p = sampler.pressures(14.0);
    Scene scene = sceneFor(sampler, model, 1.0, p, true);
    scene.beta_rad = sampler.uniform(0.3, 2.8);
    ImageJacobianPoint wrong = pointFor(model, 1.0, p, scene);
    wrong.beta_rad = -scene.beta_rad;
    const ImageJacobian J_wrong = modelImageJacobian(model, wrong);
    rejected += !matchesFiniteDifferences(model, 1.0, p, scene, J_wrong, 1e-3);
  }
  EXPECT_EQ(rejected, 50);
}

// Eq. 51 on the beta = 0 Jacobian at the tip-frame feature equals Eq. 34 with cV_f(beta) at
// the turned camera's feature s_Cam = R2(beta)^T s_Tip (the paper's remark under Eq. 51).
TEST(ImageJacobian, Eq51EqualsCameraTwistWithBeta) {
  Sampler sampler(43);
  for (int trial = 0; trial < 200; ++trial) {
    const KinematicsModel model(sampler.robot());
    ImageJacobianPoint at;
    at.alpha = sampler.uniform(0.1, 1.0);
    at.pressures_kpa = sampler.pressures(14.0);
    at.s = Eigen::Vector2d(sampler.uniform(-1, 1), sampler.uniform(-1, 1));
    at.inverse_depth_per_m = trial % 2 ? 0.0 : sampler.uniform(0.1, 3.0);
    const ImageJacobian J0 = modelImageJacobian(model, at);
    const double beta = sampler.uniform(-M_PI, M_PI);
    ImageJacobianPoint turned = at;
    turned.beta_rad = beta;
    turned.s = imagePlaneRotation(beta).transpose() * at.s;
    EXPECT_MATRIX_NEAR(compensateSpin(J0, beta), modelImageJacobian(model, turned),
                       1e-12 * std::max(1.0, J0.norm()));
  }
}

TEST(ImageJacobian, TwistTransformsAreEqs35And36) {
  const double beta = 0.7;
  const TwistTransform cVf = cameraTwistFromTip(beta);
  // A tip-frame angular velocity about tip x appears rotated by -beta in the camera frame.
  Eigen::Matrix<double, 6, 1> twist_Tip = Eigen::Matrix<double, 6, 1>::Zero();
  twist_Tip[3] = 1.0;
  const Eigen::Matrix<double, 6, 1> twist_Cam = cVf * twist_Tip;
  EXPECT_NEAR(twist_Cam[3], std::cos(beta), 1e-15);
  EXPECT_NEAR(twist_Cam[4], -std::sin(beta), 1e-15);
  const Eigen::Matrix3d R_BaseTip =
      rotationTipCam(0.3) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const TwistTransform fVn = tipTwistFromBase(R_BaseTip);
  EXPECT_MATRIX_NEAR((fVn.topLeftCorner<3, 3>()), R_BaseTip.transpose(), 0.0);
  EXPECT_MATRIX_NEAR((fVn.topRightCorner<3, 3>()), Eigen::Matrix3d::Zero(), 0.0);
}

// Sec. IV-B: for a far target J_s scales with alpha. Exactly at the straight configuration
// (where the tip rotation vector is 0: Eqs. 40, 41 with no change of direction), and about
// linearly elsewhere: the deviation from alpha J_s(1) grows with the bend (it is the change
// of the left Jacobian of SO(3) with theta = alpha theta_1): within 6% for bends up to ~40
// degrees (pressures <= 2 kPa on the paper-like robot), ~14% up to ~65 degrees.
double worstDeviationFromLinear(const KinematicsModel& model, double max_pressure_kpa,
                                std::uint64_t seed) {
  Sampler sampler(seed);
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    ImageJacobianPoint at;
    at.pressures_kpa = sampler.pressures(max_pressure_kpa);
    at.alpha = 1.0;
    const ImageJacobian J_full = modelImageJacobian(model, at);
    at.alpha = sampler.uniform(0.2, 1.0);
    const ImageJacobian J_alpha = modelImageJacobian(model, at);
    worst = std::max(worst, (J_alpha - at.alpha * J_full).norm() / (at.alpha * J_full.norm()));
  }
  return worst;
}

TEST(ImageJacobian, ScalesAboutLinearlyWithGrowthForAFarTarget) {
  const KinematicsModel model(RobotParameters::paperDefault());
  ImageJacobianPoint straight;
  straight.alpha = 1.0;
  const ImageJacobian J1 = modelImageJacobian(model, straight);
  for (const double alpha : {0.05, 0.3, 0.7}) {
    ImageJacobianPoint at = straight;
    at.alpha = alpha;
    EXPECT_MATRIX_NEAR(modelImageJacobian(model, at), alpha * J1, 1e-12 * J1.norm());
  }
  const double moderate = worstDeviationFromLinear(model, 2.0, 44);
  const double large = worstDeviationFromLinear(model, 4.0, 45);
  const double full = worstDeviationFromLinear(model, 13.8, 46);
  std::printf("J_s(alpha) vs alpha J_s(1), worst relative deviation: %.3f (p <= 2 kPa), "
              "%.3f (p <= 4 kPa), %.3f (p <= 13.8 kPa)\n", moderate, large, full);
  EXPECT_LT(moderate, 0.06);
  EXPECT_LT(large, 0.15);
  EXPECT_GT(full, large);  // it is the bend, not growth, that breaks linearity
}

TEST(ImageJacobian, BearingAngle) {
  EXPECT_NEAR(bearingAngleRad(Eigen::Vector2d(std::tan(0.25), 0), Eigen::Vector2d::Zero()), 0.25,
              1e-15);
  EXPECT_NEAR(bearingAngleRad(Eigen::Vector2d(1e-9, 0), Eigen::Vector2d::Zero()), 1e-9, 1e-22);
  EXPECT_NEAR(bearingAngleRad(Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)), M_PI / 3, 1e-15);
}

TEST(FisheyeCamera, PixelAndNormalisedRoundTrip) {
  KannalaBrandtCamera camera;
  camera.kb_coefficients = {-0.01, 0.002, -0.0003, 0.00001, 0.0};
  Sampler sampler(45);
  for (int trial = 0; trial < 1000; ++trial) {
    const double off_axis = sampler.uniform(0.0, 1.45);  // up to 83 deg
    const double azimuth = sampler.uniform(-M_PI, M_PI);
    const Eigen::Vector2d s =
        std::tan(off_axis) * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth));
    const Eigen::Vector2d uv = pixelFromNormalized(camera, s);
    EXPECT_MATRIX_NEAR(normalisedFromPixel(camera, uv), s, 1e-9 * std::max(1.0, s.squaredNorm()));
  }
  EXPECT_MATRIX_NEAR(pixelFromNormalized(camera, Eigen::Vector2d::Zero()),
                     Eigen::Vector2d(camera.u0, camera.v0), 0.0);
  KannalaBrandtCamera bad;
  bad.px = -1;
  EXPECT_THROW(bad.validate(), InvalidInput);
}

}  // namespace
}  // namespace vine::servo
