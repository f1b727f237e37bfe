// The analytic physical Jacobian against finite differences (central, one-sided where a
// pressure sits at 0), the straight configuration included; and a deliberately wrong
// Jacobian that the same check rejects (as Ceres' GradientChecker tests itself).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "support/finite_difference.hpp"
#include "support/test_helpers.hpp"
#include "vine/kinematics.hpp"

namespace vine {
namespace {

using testing::Sampler;

// Angular velocity w from R(+) R(-)^T = exp(2 h [w]x) + O(h^3).
Eigen::Vector3d rotationDifference(const Eigen::Matrix3d& R_plus, const Eigen::Matrix3d& R_minus) {
  const Eigen::AngleAxisd delta(R_plus * R_minus.transpose());
  return delta.angle() * delta.axis();
}

// Central differences, one-sided where q - h would leave the domain (a pressure at 0).
PhysicalJacobian finiteDifferenceJacobian(const KinematicsModel& model, double alpha,
                                          const Pressures& p) {
  const Eigen::Vector4d q(alpha, p[0], p[1], p[2]);
  auto pose = [&](const Eigen::Vector4d& at) { return model.tipPose(at[0], at.tail<3>()); };
  auto difference = [](const TipPose& a, const TipPose& b) {
    Eigen::Matrix<double, 6, 1> d;
    d << a.p_BaseTip_Base - b.p_BaseTip_Base, rotationDifference(a.R_BaseTip, b.R_BaseTip);
    return d;
  };
  Eigen::Vector4d step;
  for (int k = 0; k < 4; ++k) {
    // Near p = 0 the response is steepest (Eq. 52): a smaller step there.
    step[k] = k == 0 ? 1e-5 : (q[k] < 1e-2 ? 1e-7 : 1e-4);
  }
  return testing::finiteDifferenceJacobian(pose, q, step, Eigen::Vector4d(1e-3, 0.0, 0.0, 0.0), difference);
}

// The check itself: every column within `relative_tolerance` of the finite difference.
::testing::AssertionResult jacobianMatchesFiniteDifferences(const KinematicsModel& model,
                                                            double alpha, const Pressures& p,
                                                            const PhysicalJacobian& J,
                                                            double relative_tolerance) {
  const PhysicalJacobian J_fd = finiteDifferenceJacobian(model, alpha, p);
  for (int k = 0; k < 4; ++k) {
    for (int block = 0; block < 2; ++block) {
      const Eigen::Vector3d a = J.block<3, 1>(3 * block, k), b = J_fd.block<3, 1>(3 * block, k);
      const double scale = std::max(1.0, b.norm());
      if ((a - b).norm() > relative_tolerance * scale) {
        return ::testing::AssertionFailure()
               << "column " << k << (block ? " angular" : " linear") << ": analytic "
               << a.transpose() << " vs finite difference " << b.transpose();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(PhysicalJacobian, EqualsFiniteDifferencesOnRandomConfigurations) {
  Sampler sampler(21);
  for (int trial = 0; trial < 300; ++trial) {
    const KinematicsModel model(sampler.robot());
    const double alpha = sampler.uniform(0.05, 1.0);
    Pressures p = sampler.pressures(14.0);
    if (trial % 4 == 0) p[trial % 3] = 0.0;  // a pressure at its bound: one-sided there
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(model, alpha, p, model.physicalJacobian(alpha, p),
                                                 1e-6))
        << "trial " << trial;
  }
}

TEST(PhysicalJacobian, EqualsFiniteDifferencesThroughTheStraightConfiguration) {
  Sampler sampler(22);
  for (int trial = 0; trial < 50; ++trial) {
    const KinematicsModel model(sampler.robot());
    const double alpha = sampler.uniform(0.05, 1.0);
    // Exactly straight (all zero: one-sided everywhere) and tiny bends near the series switch.
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(model, alpha, Pressures::Zero(),
                                                 model.physicalJacobian(alpha, Pressures::Zero()),
                                                 1e-6));
    const Pressures tiny(1e-4 * sampler.uniform(0, 1), 0.0, 3e-4);
    EXPECT_TRUE(jacobianMatchesFiniteDifferences(model, alpha, tiny,
                                                 model.physicalJacobian(alpha, tiny), 1e-6));
  }
  const KinematicsModel paper(RobotParameters::paperDefault());
  EXPECT_TRUE(jacobianMatchesFiniteDifferences(paper, 1.0, Pressures(2, 2, 2),
                                               paper.physicalJacobian(1.0, Pressures(2, 2, 2)),
                                               1e-6));
}

TEST(PhysicalJacobian, StraightConfigurationIsSmoothAndFinite) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const PhysicalJacobian J0 = model.physicalJacobian(1.0, Pressures::Zero());
  const PhysicalJacobian J1 = model.physicalJacobian(1.0, Pressures(1e-9, 0, 0));
  EXPECT_TRUE(J0.allFinite());
  EXPECT_MATRIX_NEAR(J0, J1, 1e-7);
  // Growth at zero pressure only lengthens: v = (0, 0, l_eq), w = 0.
  EXPECT_MATRIX_NEAR(J0.col(0), (Eigen::Matrix<double, 6, 1>() << 0, 0, 0.42, 0, 0, 0).finished(),
                     1e-15);
}

TEST(PhysicalJacobian, DeliberatelyWrongJacobianFailsTheCheck) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const Pressures p(3.0, 1.0, 0.5);
  PhysicalJacobian wrong = model.physicalJacobian(0.7, p);
  ASSERT_TRUE(jacobianMatchesFiniteDifferences(model, 0.7, p, wrong, 1e-6));
  wrong(0, 1) *= -1.0;  // the paper's Eq. 15 sign on the lateral term
  EXPECT_FALSE(jacobianMatchesFiniteDifferences(model, 0.7, p, wrong, 1e-6));
  PhysicalJacobian forgot_growth = model.physicalJacobian(0.7, p);
  forgot_growth.col(0).setZero();
  EXPECT_FALSE(jacobianMatchesFiniteDifferences(model, 0.7, p, forgot_growth, 1e-6));
}

TEST(PhysicalJacobian, ArcCoordinateJacobianScalesWithGrowth) {
  // x = alpha x(1, p): d x / d p scales linearly with alpha, d x / d alpha does not change.
  const KinematicsModel model(RobotParameters::paperDefault());
  const Pressures p(4.0, 0.0, 1.0);
  const auto D1 = model.D_q_arcCoordinates(1.0, p), D2 = model.D_q_arcCoordinates(0.5, p);
  EXPECT_MATRIX_NEAR(D2.rightCols<3>(), 0.5 * D1.rightCols<3>(), 1e-15);
  EXPECT_MATRIX_NEAR(D2.col(0), D1.col(0), 1e-15);
}

}  // namespace
}  // namespace vine
