// The discretised backbone (Eqs. 10-12): equal to libvine's kinematics without gravity, an
// analytic gradient that matches finite differences, and a cantilever's sag under gravity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>

#include "support/finite_difference.hpp"
#include "support/test_helpers.hpp"
#include "vine/kinematics.hpp"
#include "vine/sim/discrete_backbone.hpp"

namespace vine::sim {
namespace {

RobotPhysics physicsWith(int segments) {
  RobotPhysics physics;
  physics.segments = segments;
  return physics;
}

// Without gravity and tip mass the discretised robot is libvine's constant-curvature robot:
// same tip position and rotation, every segment x / N -- through both solver paths (equal
// segments, and the general N-segment Newton).
TEST(DiscreteBackbone, WithoutGravityEqualsLibvineKinematics) {
  vine::testing::Sampler sampler(51);
  double worst_m = 0.0, worst_rotation = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const RobotParameters robot = sampler.robot();
    const double alpha = sampler.uniform(0.1, 1.0);
    const Pressures p = sampler.pressures(robot.limits.max_pressure_kpa);
    const KinematicsModel model(robot);
    const TipPose expected = model.tipPose(alpha, p);
    const Eigen::Vector3d x = model.arcCoordinates(alpha, p);
    for (int segments : {1, 7, 16}) {
      for (bool general : {false, true}) {
        DiscreteBackbone backbone(robot, physicsWith(segments), false);
        backbone.setAlwaysGeneral(general);
        const ShapeSolveReport& report = backbone.solve(alpha, p, BackboneLoad{});
        ASSERT_TRUE(report.converged) << "trial " << trial;
        const TipPose tip = backbone.tipPose();
        const double scale = robot.backbone.equilibrium_length_m;
        worst_m = std::max(worst_m, (tip.p_BaseTip_Base - expected.p_BaseTip_Base).norm() / scale);
        worst_rotation = std::max(worst_rotation, (tip.R_BaseTip - expected.R_BaseTip).cwiseAbs().maxCoeff());
        EXPECT_MATRIX_NEAR(tip.p_BaseTip_Base, expected.p_BaseTip_Base, 1e-10 * scale);
        EXPECT_MATRIX_NEAR(tip.R_BaseTip, expected.R_BaseTip, 1e-10);
        for (int j = 0; j < segments; ++j) {
          EXPECT_MATRIX_NEAR(backbone.coordinates().segment<3>(3 * j), x / segments, 1e-12 * scale);
        }
      }
    }
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", worst_m);
  RecordProperty("worst_relative_tip_error", text);
  std::snprintf(text, sizeof text, "%.3g", worst_rotation);
  RecordProperty("worst_rotation_error", text);
}

/// Central differences of E against the analytic gradient, relative to the gradient's size.
::testing::AssertionResult gradientMatchesEnergy(DiscreteBackbone& b, const Eigen::VectorXd& X,
                                                 const Eigen::VectorXd& gradient, double tolerance) {
  Eigen::VectorXd scratch;
  const Eigen::VectorXd numeric =
      testing::finiteDifferenceJacobian([&](const Eigen::VectorXd& at) { return b.energyAndGradient(at, scratch); }, X,
                                        Eigen::VectorXd::Constant(X.size(), 1e-6).eval(),
                                        Eigen::VectorXd::Constant(X.size(), -std::numeric_limits<double>::infinity()).eval(),
                                        [](double plus, double minus) { return Eigen::VectorXd::Constant(1, plus - minus); })
          .transpose();
  const double error = (numeric - gradient).cwiseAbs().maxCoeff() / gradient.cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "relative gradient error " << error << " > " << tolerance;
}

struct GravityCase {
  RobotParameters robot = RobotParameters::paperDefault();
  BackboneLoad load;
  Eigen::VectorXd X;
};

GravityCase gravityCase() {
  GravityCase c;
  c.load.gravity_Base_mps2 = Eigen::Vector3d(1.0, 9.0, -3.0);
  c.load.backbone_kg_per_m = 0.02;
  c.load.tip_kg = 0.01;
  vine::testing::Sampler sampler(7);
  c.X.resize(3 * 8);
  for (int j = 0; j < 8; ++j) {  // a crooked shape, far from any equilibrium
    c.X.segment<3>(3 * j) = Eigen::Vector3d(0.05 + sampler.uniform(-0.01, 0.01), sampler.uniform(-0.3, 0.3),
                                            sampler.uniform(-0.3, 0.3));
  }
  return c;
}

// The gravity gradient (through libvine's D_x_tipTwist, backward over the chain) and the
// elastic one match central differences of the potential.
TEST(DiscreteBackbone, AnalyticGradientMatchesFiniteDifferences) {
  GravityCase c = gravityCase();
  for (bool saturation : {false, true}) {
    DiscreteBackbone backbone(c.robot, physicsWith(8), saturation);
    backbone.setConditions(0.7, Pressures(6.0, 2.0, 9.0), c.load);
    Eigen::VectorXd gradient;
    backbone.energyAndGradient(c.X, gradient);
    EXPECT_TRUE(gradientMatchesEnergy(backbone, c.X, gradient, 1e-6)) << "saturation " << saturation;
  }
}

// The check can fail: the gradient with gravity's part reversed is rejected.
TEST(DiscreteBackbone, GradientCheckRejectsAWrongGradient) {
  GravityCase c = gravityCase();
  DiscreteBackbone backbone(c.robot, physicsWith(8), false);
  Eigen::VectorXd total, elastic;
  backbone.setConditions(0.7, Pressures(6.0, 2.0, 9.0), BackboneLoad{});
  backbone.energyAndGradient(c.X, elastic);
  backbone.setConditions(0.7, Pressures(6.0, 2.0, 9.0), c.load);
  backbone.energyAndGradient(c.X, total);
  const Eigen::VectorXd wrong = elastic - (total - elastic);
  EXPECT_FALSE(gradientMatchesEnergy(backbone, c.X, wrong, 1e-6));
}

/// A horizontal robot with gravity along base +y (as in the scenarios: base y points down).
BackboneLoad horizontalLoad(double backbone_kg_per_m, double tip_kg) {
  BackboneLoad load;
  load.gravity_Base_mps2 = Eigen::Vector3d(0.0, 9.80665, 0.0);
  load.backbone_kg_per_m = backbone_kg_per_m;
  load.tip_kg = tip_kg;
  return load;
}

// Small loads: the sag is a cantilever's, EI = kappa l_eq (kappa^(N) = N kappa on segments
// of l / N, Eq. 10): tip deflection P L^2 / (3 kappa) + w L^3 / (8 kappa), downward, with the
// curvature largest at the base (not constant).
TEST(DiscreteBackbone, HorizontalRobotSagsLikeACantilever) {
  const RobotParameters robot = RobotParameters::paperDefault();
  DiscreteBackbone backbone(robot, physicsWith(32), false);
  const double tip_kg = 0.0005, backbone_kg_per_m = 0.001;
  const ShapeSolveReport& report = backbone.solve(1.0, Pressures::Zero(), horizontalLoad(backbone_kg_per_m, tip_kg));
  ASSERT_TRUE(report.converged);
  const double L = robot.backbone.equilibrium_length_m, kappa = robot.backbone.bending_stiffness_nm_per_rad;
  const double g = 9.80665;
  const double expected = tip_kg * g * L * L / (3 * kappa) + backbone_kg_per_m * g * L * L * L / (8 * kappa);
  const Eigen::Vector3d tip = backbone.tipPose().p_BaseTip_Base;
  EXPECT_NEAR(tip.y(), expected, 0.02 * expected);  // down, along gravity
  EXPECT_NEAR(tip.x(), 0.0, 1e-12);
  EXPECT_GT(backbone.tipPose().R_BaseTip(1, 2), 0.0);  // the tip tangent points down
  // Bending toward +y is v = theta sin(phi) > 0, largest at the base where the moment is.
  const Eigen::VectorXd& X = backbone.coordinates();
  for (int j = 0; j + 1 < 32; ++j) {
    EXPECT_NEAR(X[3 * j + 1], 0.0, 1e-12);
    EXPECT_GT(X[3 * j + 2], X[3 * (j + 1) + 2]);
  }
  EXPECT_GT(X[2], 20.0 * X[3 * 31 + 2]);
  RecordProperty("sag_m", std::to_string(tip.y()));
  RecordProperty("sag_expected_m", std::to_string(expected));
}

// The paper-like robot's own masses (config/robots/paper_physics.yaml): a large sag, less
// than linear beam theory (the bent beam's lever arm shortens), more with a heavier camera,
// and none in the plane that gravity does not act in.
TEST(DiscreteBackbone, PaperRobotSagGrowsWithTipMassAndStaysBelowLinearTheory) {
  const RobotParameters robot = RobotParameters::paperDefault();
  const RobotPhysics physics = physicsWith(16);
  double previous_sag = 0.0;
  for (double tip_kg : {0.0, 0.004, 0.008}) {
    DiscreteBackbone backbone(robot, physics, false);
    ASSERT_TRUE(backbone.solve(1.0, Pressures::Zero(), horizontalLoad(0.012, tip_kg)).converged);
    const Eigen::Vector3d tip = backbone.tipPose().p_BaseTip_Base;
    const double L = robot.backbone.equilibrium_length_m, kappa = robot.backbone.bending_stiffness_nm_per_rad;
    const double linear = 9.80665 * (tip_kg * L * L / (3 * kappa) + 0.012 * L * L * L / (8 * kappa));
    EXPECT_GT(tip.y(), previous_sag);
    EXPECT_LT(tip.y(), linear);
    EXPECT_GT(tip.y(), 0.6 * linear);
    EXPECT_NEAR(tip.x(), 0.0, 1e-12);
    previous_sag = tip.y();
    RecordProperty("sag_tip_" + std::to_string(int(tip_kg * 1000)) + "g_m", std::to_string(tip.y()));
  }
}

// Warm starts: a sequence of nearby solves (1 ms of a moving robot) converges in a few
// Newton steps, reusing the cached Hessian most of the time.
TEST(DiscreteBackbone, WarmStartedSolvesTakeFewIterations) {
  DiscreteBackbone backbone(RobotParameters::paperDefault(), physicsWith(16), false);
  const BackboneLoad load = horizontalLoad(0.012, 0.004);
  backbone.solve(0.5, Pressures(2.0, 1.0, 0.0), load);
  int iterations = 0, refreshes = 0;
  for (int k = 1; k <= 200; ++k) {
    const double t = k * 1e-3;
    const ShapeSolveReport& r = backbone.solve(0.5 + 0.04 * t, Pressures(2.0 + 3.0 * t, 1.0, 2.0 * t), load);
    ASSERT_TRUE(r.converged);
    iterations += r.iterations;
    refreshes += r.hessian_updates;
  }
  // A refresh costs ~3N gradient evaluations, a Newton step one: a stale Hessian that still
  // shrinks |g| fast is kept.
  EXPECT_LE(iterations, 6 * 200);
  EXPECT_LE(refreshes, 20);
  RecordProperty("mean_iterations", std::to_string(iterations / 200.0));
  RecordProperty("hessian_refreshes_per_200", std::to_string(refreshes));
}

// Saturation (T = T_max tanh(K_i e / T_max), T_max = f p): less bending than the linear law
// at every pressure, still rising with pressure, and the linear law again when T_max is far
// above the tension (f -> infinity).
TEST(DiscreteBackbone, SaturationLimitsBending) {
  const RobotParameters robot = RobotParameters::paperDefault();
  const auto bend = [&](bool saturation, double p, double f) {
    RobotPhysics physics = physicsWith(4);
    physics.spam_force.max_tension_per_kpa_n = f;
    DiscreteBackbone backbone(robot, physics, saturation);
    EXPECT_TRUE(backbone.solve(1.0, Pressures(p, 0.0, 0.0), BackboneLoad{}).converged);
    return std::acos(std::min(1.0, backbone.tipPose().R_BaseTip(2, 2)));
  };
  const double f = RobotPhysics{}.spam_force.max_tension_per_kpa_n;
  EXPECT_EQ(bend(true, 0.0, f), 0.0);
  double previous = 0.0;
  for (double p : {0.5, 2.0, 5.0, 9.0, 13.8}) {
    const double saturated = bend(true, p, f), linear = bend(false, p, f);
    EXPECT_LT(saturated, linear - 0.01) << p << " kPa";  // weaker at high p, where the stretch is small
    EXPECT_GT(saturated, previous);
    EXPECT_NEAR(bend(true, p, 1e6), linear, 1e-6 * linear);
    previous = saturated;
  }
}

}  // namespace
}  // namespace vine::sim
