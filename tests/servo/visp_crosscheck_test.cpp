// libvine's Eigen servo math against ViSP's: vpFeaturePoint's interaction matrix,
// vpVelocityTwistMatrix for Eqs. 35-36, the whole Eq. 34, the Kannala-Brandt camera
// (vpPixelMeterConversion / vpMeterPixelConversion / vpFeatureBuilder), and BVLS against
// vpQuadProg with the box written as inequalities.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_helpers.hpp"
#include "vine/servo/bounded_least_squares.hpp"
#include "vine/kannala_brandt_camera.hpp"
#include "vine/servo/image_jacobian.hpp"
#include "vine/visp/camera.hpp"
#include "vine/visp/eigen_conversions.hpp"
#include "vine/visp/image_jacobian_visp.hpp"
#include "vine/visp/quadprog_box.hpp"

namespace vine {
namespace {

using testing::Sampler;

TEST(VispCrossCheck, InteractionMatrixEqualsVpFeaturePoint) {
  Sampler sampler(81);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector2d s(sampler.uniform(-2, 2), sampler.uniform(-2, 2));
    const double depth = sampler.uniform(0.1, 10.0);
    EXPECT_MATRIX_NEAR(servo::pointInteractionMatrix(s, 1.0 / depth),
                       visp::toEigen(visp::interactionMatrix(s, depth)), 1e-14);
    EXPECT_MATRIX_NEAR(servo::pointInteractionMatrix(s, 0.0),
                       visp::toEigen(visp::interactionMatrix(s, visp::kFarTargetDepth_m)), 1e-11);
  }
}

TEST(VispCrossCheck, TwistTransformsEqualVpVelocityTwistMatrix) {
  Sampler sampler(82);
  const KinematicsModel model(RobotParameters::paperDefault());
  for (int trial = 0; trial < 200; ++trial) {
    const double beta = sampler.uniform(-M_PI, M_PI);
    EXPECT_MATRIX_NEAR(servo::cameraTwistFromTip(beta),
                       visp::toEigen(visp::cameraTwistFromTip(beta)), 1e-15);
    const Pressures p = sampler.pressures(13.8);
    const Eigen::Matrix3d R = model.tipPose(sampler.uniform(0.1, 1), p).R_BaseTip;
    EXPECT_MATRIX_NEAR(servo::tipTwistFromBase(R), visp::toEigen(visp::tipTwistFromBase(R)), 1e-15);
  }
}

TEST(VispCrossCheck, ImageJacobianEqualsViSPsProduct) {
  Sampler sampler(83);
  for (int trial = 0; trial < 300; ++trial) {
    const KinematicsModel model(sampler.robot());
    servo::ImageJacobianPoint at;
    at.alpha = sampler.uniform(0.05, 1.0);
    at.pressures_kpa = trial % 10 == 0 ? Pressures::Zero().eval() : sampler.pressures(14.0);
    at.s = Eigen::Vector2d(sampler.uniform(-1, 1), sampler.uniform(-1, 1));
    at.beta_rad = sampler.uniform(-M_PI, M_PI);
    const double depth = trial % 2 ? visp::kFarTargetDepth_m : sampler.uniform(0.2, 5.0);
    at.inverse_depth_per_m = trial % 2 ? 0.0 : 1.0 / depth;
    const servo::ImageJacobian J = servo::modelImageJacobian(model, at);
    const servo::ImageJacobian J_visp =
        visp::imageJacobian(model, at.alpha, at.pressures_kpa, at.s, depth, at.beta_rad);
    EXPECT_MATRIX_NEAR(J, J_visp, 1e-11 * std::max(1.0, J.norm())) << trial;
  }
}

TEST(VispCrossCheck, KannalaBrandtEqualsViSP) {
  KannalaBrandtCamera intrinsics;
  intrinsics.px = 220.0;
  intrinsics.py = 218.0;
  intrinsics.u0 = 321.5;
  intrinsics.v0 = 239.0;
  intrinsics.kb_coefficients = {-0.012, 0.003, -0.0004, 0.00002, 0.0};
  const vpCameraParameters camera = visp::toVispCamera(intrinsics);
  Sampler sampler(84);
  for (int trial = 0; trial < 1000; ++trial) {
    const double off_axis = sampler.uniform(0.0, 1.45);  // up to 83 deg (the 170 deg lens)
    const double azimuth = sampler.uniform(-M_PI, M_PI);
    const Eigen::Vector2d s =
        std::tan(off_axis) * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth));
    const Eigen::Vector2d uv = visp::pixelFromNormalized(camera, s);
    EXPECT_MATRIX_NEAR(vine::pixelFromNormalized(intrinsics, s), uv, 1e-9);
    const Eigen::Vector2d s_visp = visp::normalisedFromPixel(camera, uv);
    EXPECT_MATRIX_NEAR(vine::normalisedFromPixel(intrinsics, uv), s_visp,
                       1e-7 * std::max(1.0, s.squaredNorm()));
    EXPECT_MATRIX_NEAR(s_visp, s, 1e-7 * std::max(1.0, s.squaredNorm()));
  }
  const Eigen::Vector2d uv(400, 300);
  const servo::FeatureInput feature = visp::featureInputFromPixel(camera, uv, 3, 9, 1234);
  EXPECT_EQ(feature.target_id, 3);
  EXPECT_TRUE(feature.valid);
  EXPECT_MATRIX_NEAR(feature.s, vine::normalisedFromPixel(intrinsics, uv), 1e-9);
}

// True if x satisfies the KKT conditions of min |A x - b|^2 on the box.
bool satisfiesKkt(const servo::BoxLeastSquaresProblem& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d w = p.A.transpose() * (p.b - p.A * x);
  const double tol = 1e-7 * (1.0 + p.A.norm() * (p.b.norm() + p.A.norm() * x.norm()));
  for (int i = 0; i < 3; ++i) {
    const bool at_lower = x[i] <= p.lower[i] + 1e-8, at_upper = x[i] >= p.upper[i] - 1e-8;
    if (at_lower ? w[i] > tol : at_upper ? w[i] < -tol : std::fabs(w[i]) > tol) return false;
  }
  return true;
}

// Where vpQuadProg's answer is optimal (satisfies KKT) both agree on the optimal cost and on
// the fitted value A x (unique; x is not: vpQuadProg picks some minimiser, ours the least
// pressure one). ViSP 3.5's active set sometimes stops at a non-KKT point on this
// rank-deficient cost (2 rows, 3 unknowns): there ours must be strictly better, and such
// cases must stay rare.
TEST(VispCrossCheck, BvlsAgreesWithVpQuadProg) {
  Sampler sampler(85);
  visp::QuadProgBoxSolver quadprog;
  int agreed = 0, quadprog_not_optimal = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    servo::BoxLeastSquaresProblem p;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) p.A(r, c) = sampler.uniform(-1, 1);
    }
    p.b = Eigen::Vector2d(sampler.uniform(-3, 3), sampler.uniform(-3, 3));
    for (int i = 0; i < 3; ++i) {
      p.lower[i] = sampler.uniform(0, 1) < 0.3 ? 0.0 : -sampler.uniform(0.1, 3);
      p.upper[i] = sampler.uniform(0.1, 3);
    }
    p.preferred =
        Eigen::Vector3d(sampler.uniform(-5, 0), sampler.uniform(-5, 0), sampler.uniform(-5, 0));
    const servo::BoxLeastSquaresResult ours = servo::solveBoxLeastSquares(p);
    ASSERT_TRUE(satisfiesKkt(p, ours.x)) << trial;
    Eigen::Vector3d x_qp;
    ASSERT_TRUE(quadprog.solve(p, x_qp)) << trial;
    ASSERT_TRUE(((x_qp - p.lower).array() >= -1e-6).all());
    ASSERT_TRUE(((x_qp - p.upper).array() <= 1e-6).all());
    const double cost_qp = (p.A * x_qp - p.b).squaredNorm();
    if (!satisfiesKkt(p, x_qp)) {
      ++quadprog_not_optimal;
      EXPECT_LT(ours.residual_squared, cost_qp) << trial;
      continue;
    }
    EXPECT_NEAR(ours.residual_squared, cost_qp, 1e-7 * (1 + cost_qp)) << trial;
    EXPECT_MATRIX_NEAR(p.A * ours.x, p.A * x_qp, 1e-6) << "trial " << trial;
    ++agreed;
  }
  std::printf("BVLS vs vpQuadProg: agreed on %d of 2000; vpQuadProg stopped at a non-KKT point "
              "(ours strictly better) on %d\n", agreed, quadprog_not_optimal);
  EXPECT_LE(quadprog_not_optimal, 20);  // ~0.5% seen with ViSP 3.5.0
}

}  // namespace
}  // namespace vine
