// Property tests of the reduced kinematics (DESIGN.md section 2) over seeded random robots.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "support/six_equation_solver.hpp"
#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/kinematics.hpp"

namespace vine {
namespace {

using testing::Sampler;
constexpr int kTrials = 200;

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

TEST(Kinematics, ReducedSolveEqualsSixEquationSolve) {
  Sampler sampler(11);
  int compared = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const RobotParameters robot = sampler.robot();
    const KinematicsModel model(robot);
    const double alpha = sampler.uniform(0.05, 1.0);
    const Pressures p = sampler.pressures(14.0);
    const ArcParameters arc = model.arcParameters(alpha, p);
    if (arc.theta_rad < 1e-3) continue;  // the six-equation form is singular when straight
    const testing::SixEquationSolution ref = testing::solveSixEquations(robot, alpha, p);
    ASSERT_TRUE(ref.converged) << "trial " << trial << " residual " << ref.max_residual;
    const double scale = alpha * robot.backbone.equilibrium_length_m;
    EXPECT_NEAR(arc.length_m, ref.length_m, 1e-10 * scale) << trial;
    EXPECT_NEAR(arc.theta_rad, ref.theta_rad, 1e-9) << trial;
    EXPECT_NEAR(wrapAngle(arc.phi_rad - ref.phi_rad), 0.0, 1e-9 / arc.theta_rad) << trial;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(arc.spam_lengths_m[i], ref.spam_lengths_m[i], 1e-10 * scale) << trial;
    }
    ++compared;
  }
  EXPECT_GT(compared, kTrials / 2);
}

TEST(Kinematics, GrowthKeepsPhiAndCurvature) {  // Eqs. 25-26
  Sampler sampler(12);
  for (int trial = 0; trial < kTrials; ++trial) {
    const KinematicsModel model(sampler.robot());
    const Pressures p = sampler.pressures(14.0);
    const ArcParameters a = model.arcParameters(1.0, p);
    const double alpha = sampler.uniform(0.05, 1.0);
    const ArcParameters b = model.arcParameters(alpha, p);
    EXPECT_NEAR(wrapAngle(a.phi_rad - b.phi_rad), 0.0, 1e-12);
    EXPECT_NEAR(a.theta_rad / a.length_m, b.theta_rad / b.length_m,
                1e-12 * (1.0 + a.theta_rad / a.length_m));
    EXPECT_NEAR(b.length_m, alpha * a.length_m, 1e-14);
  }
}

TEST(Kinematics, ZeroPressureIsStraightAtGrownEquilibriumLength) {
  Sampler sampler(13);
  for (int trial = 0; trial < kTrials; ++trial) {
    const RobotParameters robot = sampler.robot();
    const KinematicsModel model(robot);
    const double alpha = sampler.uniform(0.05, 1.0);
    const TipPose pose = model.tipPose(alpha, Pressures::Zero());
    const ArcParameters arc = model.arcParameters(alpha, Pressures::Zero());
    const double length = alpha * robot.backbone.equilibrium_length_m;
    EXPECT_EQ(arc.theta_rad, 0.0);
    EXPECT_MATRIX_NEAR(pose.p_BaseTip_Base, Eigen::Vector3d(0, 0, length), 1e-15);
    EXPECT_MATRIX_NEAR(pose.R_BaseTip, Eigen::Matrix3d::Identity(), 0.0);
  }
}

TEST(Kinematics, OneSpamBendsTowardItsOwnAngle) {
  Sampler sampler(14);
  for (int trial = 0; trial < kTrials; ++trial) {
    const RobotParameters robot = sampler.robot();
    const KinematicsModel model(robot);
    const int i = trial % 3;
    Pressures p = Pressures::Zero();
    p[i] = sampler.uniform(0.1, 14.0);
    const ArcParameters arc = model.arcParameters(sampler.uniform(0.05, 1.0), p);
    EXPECT_GT(arc.theta_rad, 0.0);
    EXPECT_NEAR(wrapAngle(arc.phi_rad - robot.spams[i].angle_rad), 0.0, 1e-12);
    // The pressurised side is the short side (Eq. 7).
    for (int j = 0; j < 3; ++j) {
      if (j != i) {
        EXPECT_LT(arc.spam_lengths_m[i], arc.spam_lengths_m[j]);
      }
    }
    // The tip moves toward psi_i: its horizontal direction is psi_i.
    const Eigen::Vector3d tip = model.tipPose(1.0, p).p_BaseTip_Base;
    EXPECT_NEAR(wrapAngle(std::atan2(tip[1], tip[0]) - robot.spams[i].angle_rad), 0.0, 1e-12);
  }
}

TEST(Kinematics, SymmetricRobotEqualPressuresIsStraightAndShorter) {
  const KinematicsModel model(RobotParameters::paperDefault());
  for (double p : {0.5, 3.0, 13.8}) {
    const ArcParameters arc = model.arcParameters(1.0, Pressures(p, p, p));
    EXPECT_NEAR(arc.theta_rad, 0.0, 1e-13);
    EXPECT_LT(arc.length_m, model.robot().backbone.equilibrium_length_m);
  }
}

TEST(Kinematics, ScalingAllStiffnessesChangesNothing) {
  Sampler sampler(15);
  for (int trial = 0; trial < kTrials; ++trial) {
    RobotParameters robot = sampler.robot();
    const KinematicsModel model(robot);
    const double s = sampler.uniform(0.01, 100.0);
    robot.backbone.axial_stiffness_n_per_m *= s;
    robot.backbone.bending_stiffness_nm_per_rad *= s;
    for (SpamParameters& spam : robot.spams) spam.stiffness_per_kpa_n_per_m *= s;
    const KinematicsModel scaled(robot);
    const double alpha = sampler.uniform(0.05, 1.0);
    const Pressures p = sampler.pressures(14.0);
    EXPECT_MATRIX_NEAR(scaled.arcCoordinates(alpha, p), model.arcCoordinates(alpha, p), 1e-13);
  }
}

TEST(Kinematics, TipFormsMatchDesignConventions) {
  // p = (l/theta)[(1 - cos theta) cos phi, (1 - cos theta) sin phi, sin theta]; R = rotation
  // by theta about (-sin phi, cos phi, 0); R's z column is the tip tangent.
  Sampler sampler(16);
  for (int trial = 0; trial < kTrials; ++trial) {
    const KinematicsModel model(sampler.robot());
    const double alpha = sampler.uniform(0.05, 1.0);
    const Pressures p = sampler.pressures(14.0);
    const ArcParameters arc = model.arcParameters(alpha, p);
    const TipPose pose = model.tipPose(alpha, p);
    if (arc.theta_rad < 1e-6) continue;
    const double th = arc.theta_rad, ph = arc.phi_rad, r = arc.length_m / th;
    const Eigen::Vector3d expected_p(r * (1 - std::cos(th)) * std::cos(ph),
                                     r * (1 - std::cos(th)) * std::sin(ph), r * std::sin(th));
    EXPECT_MATRIX_NEAR(pose.p_BaseTip_Base, expected_p, 1e-13);
    const Eigen::Matrix3d expected_R =
        Eigen::AngleAxisd(th, Eigen::Vector3d(-std::sin(ph), std::cos(ph), 0)).toRotationMatrix();
    EXPECT_MATRIX_NEAR(pose.R_BaseTip, expected_R, 1e-13);
    EXPECT_MATRIX_NEAR(pose.R_BaseTip.col(2),
                       Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                       std::cos(th)),
                       1e-13);
  }
}

TEST(Kinematics, PaperRobotBendsLikeFigure14) {
  // The robot file's stated calibration: 1.24, 3.83, 6.41, 9.0 kPa -> about 28, 60, 76, 87 deg.
  const KinematicsModel model(RobotParameters::paperDefault());
  const double pressures[] = {1.24, 3.83, 6.41, 9.0}, degrees[] = {28, 60, 76, 87};
  for (int k = 0; k < 4; ++k) {
    const ArcParameters arc = model.arcParameters(1.0, Pressures(pressures[k], 0, 0));
    EXPECT_NEAR(arc.theta_rad * 180 / M_PI, degrees[k], 1.0) << pressures[k] << " kPa";
  }
}

TEST(Kinematics, CurvatureCoefficientsAreExactEq52) {
  Sampler sampler(17);
  for (int trial = 0; trial < kTrials; ++trial) {
    const KinematicsModel model(sampler.robot());
    const int i = trial % 3;
    const auto coefficients = model.curvatureCoefficients(i);
    Pressures p = Pressures::Zero();
    p[i] = sampler.uniform(0.0, 14.0);
    const ArcParameters arc = model.arcParameters(sampler.uniform(0.05, 1.0), p);
    const double curvature = arc.theta_rad / arc.length_m;
    EXPECT_NEAR(coefficients.curvatureAt(p[i]), curvature, 1e-12 * (1 + curvature));
  }
}

TEST(Kinematics, ArcFunctionsSeriesAgreeWithClosedFormsAtTheSwitch) {
  // Just below and just above the series threshold the two forms must agree.
  for (double t : {kSeriesThresholdT * (1 - 1e-9), kSeriesThresholdT * (1 + 1e-9)}) {
    const ArcFunctions<double> a = arcFunctions(t);
    const double th = std::sqrt(t);
    EXPECT_NEAR(a.f, (1 - std::cos(th)) / t, 1e-14);  // closed form: ~eps / t cancellation
    EXPECT_NEAR(a.g, std::sin(th) / th, 1e-15);
    EXPECT_NEAR(a.h, (th - std::sin(th)) / (t * th), 1e-13);
  }
  const ArcFunctions<double> below = arcFunctions(kSeriesThresholdT * (1 - 1e-12));
  const ArcFunctions<double> above = arcFunctions(kSeriesThresholdT * (1 + 1e-12));
  EXPECT_NEAR(below.f_t, above.f_t, 1e-12);
  EXPECT_NEAR(below.g_t, above.g_t, 1e-12);
}

TEST(Kinematics, InvalidRobotIsRejectedWithTheKey) {
  RobotParameters robot = RobotParameters::paperDefault();
  robot.spams[1].equilibrium_length_m = robot.backbone.equilibrium_length_m;
  try {
    KinematicsModel model(robot);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("spams[1].equilibrium_length_m"), std::string::npos);
  }
}

TEST(Kinematics, JointLimitsAreChecked) {
  const KinematicsModel model(RobotParameters::paperDefault());
  EXPECT_NO_THROW(model.checkJoints(1.0, Pressures(0, 13.8, 1), LimitPolicy::kEnforce));
  EXPECT_THROW(model.checkJoints(1.0, Pressures(0, 13.9, 1), LimitPolicy::kEnforce), InvalidInput);
  EXPECT_THROW(model.checkJoints(1.01, Pressures::Zero(), LimitPolicy::kEnforce), InvalidInput);
  EXPECT_THROW(model.checkJoints(0.01, Pressures::Zero(), LimitPolicy::kEnforce), InvalidInput);
  EXPECT_NO_THROW(
      model.checkJoints(1.5, Pressures(0, 20, 1), LimitPolicy::kAllowUpperExtrapolation));
  EXPECT_THROW(model.checkJoints(1.0, Pressures(0, -0.1, 1), LimitPolicy::kAllowUpperExtrapolation),
               InvalidInput);
  EXPECT_THROW(model.checkJoints(1.0, Pressures(0, NAN, 1), LimitPolicy::kAllowUpperExtrapolation),
               InvalidInput);
}

}  // namespace
}  // namespace vine
