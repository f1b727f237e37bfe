// The simulator as a whole: growth, spin, open-loop growth at constant pressure (Fig. 15),
// the step response that makes the paper's settle (Fig. 17) reachable, determinism.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "sim_test_support.hpp"
#include "support/test_helpers.hpp"
#include "vine/angles.hpp"
#include "vine/kinematics.hpp"
#include "vine/sim/scenario_operator.hpp"

namespace vine::sim {
namespace {

using testing::shippedScenario;

// Growth: alpha rises at the commanded rate only while the main tube is within
// [6.9, 20.7] kPa, stops at alpha_max, and never shrinks.
TEST(Simulator, GrowsAtTheCommandedRateOnlyWithinTheMainTubeBand) {
  Scenario s = shippedScenario("fig19_grow_to_light.yaml");
  s.growth.initial_alpha = 0.5;
  Simulator sim(s);
  sim.setGrowthRate(0.1);
  sim.step(1.0);
  EXPECT_NEAR(sim.growthState().alpha, 0.6, 1e-9);
  EXPECT_TRUE(sim.growthState().growing);
  EXPECT_NEAR(sim.growthState().rate_per_s, 0.1, 1e-12);
  sim.setPressureSetpoints({Pressures::Zero(), 0.0});  // vent the main tube: growth stops
  sim.step(3.0);
  const double vented_alpha = sim.growthState().alpha;
  EXPECT_LT(sim.groundTruth().main_tube_pressure_kpa, s.truth.limits.main_tube_min_kpa);
  sim.step(1.0);
  EXPECT_EQ(sim.growthState().alpha, vented_alpha);
  EXPECT_FALSE(sim.growthState().growing);
  sim.setGrowthRate(0.0);  // pressurise above the band, then command growth: none
  sim.setPressureSetpoints({Pressures::Zero(), 25.0});
  sim.step(5.0);
  EXPECT_GT(sim.groundTruth().main_tube_pressure_kpa, s.truth.limits.main_tube_max_kpa);
  sim.setGrowthRate(0.1);
  sim.step(1.0);
  EXPECT_EQ(sim.growthState().alpha, vented_alpha);
  sim.setPressureSetpoints({Pressures::Zero(), 13.8});
  sim.step(10.0);
  EXPECT_EQ(sim.growthState().alpha, s.truth.limits.alpha_max);  // stops at the limit
  EXPECT_THROW(sim.setGrowthRate(-0.1), InvalidInput);
  EXPECT_THROW(sim.setGrowthRate(std::nan("")), InvalidInput);
}

// Spin: beta drifts at rate_deg_per_s (plus a random walk) only while growing; a script
// overrides both.
TEST(Simulator, CameraSpinDriftsOnlyWhileGrowing) {
  Scenario s = shippedScenario("fig19_grow_to_light.yaml");
  s.spin = SpinModel{};
  s.spin.rate_deg_per_s = 2.0;
  Simulator sim(s);
  sim.step(1.0);
  EXPECT_EQ(sim.groundTruth().beta_rad, 0.0);
  sim.setGrowthRate(0.02);
  sim.step(2.0);
  EXPECT_NEAR(sim.groundTruth().beta_rad / kRadPerDeg, 4.0, 1e-9);
  s.spin.random_walk_deg_per_sqrt_s = 1.0;
  Simulator walking(s);
  walking.setGrowthRate(0.02);
  walking.step(2.0);
  EXPECT_GT(std::abs(walking.groundTruth().beta_rad / kRadPerDeg - 4.0), 1e-3);
  s.spin.script = {{0.0, 0.0}, {1.0, 30.0}, {2.0, -10.0}};
  Simulator scripted(s);
  scripted.step(1.5);
  EXPECT_NEAR(scripted.groundTruth().beta_rad / kRadPerDeg, 10.0, 1e-9);
}

// Fig. 15: grown open loop at constant pressure (gravity off) the robot keeps its curvature
// (Sec. III-C) and its tip follows libvine's prediction for the true robot all along.
TEST(Simulator, GrowthAtConstantPressureKeepsTheCurvature) {
  const Scenario s = shippedScenario("fig15_growth_3p83kpa.yaml");
  Simulator sim(s);
  ScenarioOperator op(s);
  const KinematicsModel truth(s.truth);
  double first_curvature = 0.0;
  for (int k = 0; k < 150; ++k) {
    op.act(sim);
    sim.step(0.1);
    const GroundTruth& g = sim.groundTruth();
    const TipPose expected = truth.tipPose(g.alpha, g.stiffness_pressure_kpa);
    EXPECT_LT((g.tip.p_BaseTip_Base - expected.p_BaseTip_Base).norm(), 1e-9);
    const ArcParameters arc = truth.arcParameters(g.alpha, g.stiffness_pressure_kpa);
    if (k == 0) first_curvature = arc.theta_rad / arc.length_m;
    EXPECT_NEAR(arc.theta_rad / arc.length_m, first_curvature, 0.01 * first_curvature);
  }
  EXPECT_GT(sim.growthState().alpha, 0.95);
}

// Fig. 17: the paper settles a 15 degree step in under 2 s; the simulated valves allow it. A
// set-point step on one sPAM of the fully grown 42 cm robot (horizontal, with gravity) turns
// the tip by 15 degrees and settles within 5 % in well under 2 s; full valve opening is
// faster still.
TEST(Simulator, FifteenDegreeStepSettlesWithinTwoSeconds) {
  const Scenario s = shippedScenario("fig17_step_15deg.yaml");
  const Eigen::Vector3d optical_axis_0 = Simulator(s).groundTruth().R_BaseCamera.col(2);
  const auto turn_deg = [&](const GroundTruth& g) {
    return std::acos(std::clamp(g.R_BaseCamera.col(2).dot(optical_axis_0), -1.0, 1.0)) / kRadPerDeg;
  };
  // The pressure on sPAM 3 that turns the tip 15 degrees at steady state (bisection).
  DiscreteBackbone statics(s.truth, s.physics, s.effects.spam_saturation);
  BackboneLoad load;
  load.gravity_Base_mps2 = s.base_pose.R_WorldBase.transpose() * Eigen::Vector3d(0, 0, -kStandardGravityMps2);
  load.backbone_kg_per_m = s.physics.mass.backbone_kg_per_m;
  load.tip_kg = s.physics.mass.tip_kg;
  const Eigen::Vector3d axis_0 = (statics.solve(1.0, Pressures::Zero(), load), statics.tipPose().R_BaseTip.col(2));
  double lo = 0.0, hi = s.truth.limits.max_pressure_kpa;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    statics.solve(1.0, Pressures(0.0, 0.0, mid), load);
    (std::acos(statics.tipPose().R_BaseTip.col(2).dot(axis_0)) / kRadPerDeg < 15.0 ? lo : hi) = mid;
  }
  const double p15 = lo;
  for (bool full_valve : {false, true}) {
    Simulator sim(s);
    double settled_at = -1.0;
    for (int k = 1; k <= 3000; ++k) {
      if (full_valve) {  // bang-bang to the set-point, as a fast valve controller would
        const double error = p15 - sim.groundTruth().spam_pressure_kpa[2];
        sim.setValveOutputs({{0.0, 0.0, std::clamp(error / 0.05, -1.0, 1.0)}, 0.0});
      } else {
        sim.setPressureSetpoints({Pressures(0.0, 0.0, p15), 13.8});
      }
      sim.step(1e-3);
      const bool within = std::abs(turn_deg(sim.groundTruth()) - 15.0) <= 0.05 * 15.0;
      if (within && settled_at < 0.0) settled_at = k * 1e-3;
      if (!within) settled_at = -1.0;
    }
    EXPECT_GT(settled_at, 0.0);
    EXPECT_LT(settled_at, full_valve ? 0.2 : 0.5) << (full_valve ? "valves" : "regulator");
    RecordProperty(full_valve ? "settle_full_valve_s" : "settle_regulator_s", std::to_string(settled_at));
  }
  RecordProperty("pressure_for_15deg_kpa", std::to_string(p15));
}

/// Everything the simulator puts out over a short closed run, as bytes.
std::string runBytes(const Scenario& s, int chunks_per_frame) {
  Simulator sim(s);
  ScenarioOperator op(s);
  std::string bytes;
  const auto append = [&bytes](const void* data, std::size_t size) {
    bytes.append(static_cast<const char*>(data), size);
  };
  CameraFrame frame;
  std::vector<ImuSample> imu;
  const std::int64_t frame_us = 33333;
  for (int k = 0; k < 12; ++k) {
    op.act(sim);
    sim.setPressureSetpoints({Pressures(1.0 + 0.1 * k, 0.5, 0.0), 13.8});
    for (int c = 1; c <= chunks_per_frame; ++c) sim.advanceTo(k * frame_us + c * frame_us / chunks_per_frame);
    sim.renderFrame(frame);
    append(frame.bgr.data(), frame.bgr.size());
    append(sim.sensorPressures().spam_kpa.data(), 3 * sizeof(double));
    append(&sim.sensorPressures().main_tube_kpa, sizeof(double));
    append(&sim.growthState().alpha, sizeof(double));
    imu.clear();
    sim.imuSamplesSince(0, imu);
    for (const ImuSample& m : imu) append(m.gravity_Imu_mps2.data(), 3 * sizeof(double));
    const GroundTruth& g = sim.groundTruth();
    append(g.tip.p_BaseTip_Base.data(), 3 * sizeof(double));
    append(&g.beta_rad, sizeof(double));
  }
  return bytes;
}

// Same seed and inputs, same bytes out -- also when time is advanced in other chunks;
// another seed changes the noise.
TEST(Simulator, SameSeedAndInputsGiveTheSameBytes) {
  Scenario s = shippedScenario("fig19_grow_to_light.yaml");
  const std::string a = runBytes(s, 1), b = runBytes(s, 1), chunked = runBytes(s, 7);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a == chunked);
  s.seed += 1;
  EXPECT_FALSE(runBytes(s, 1) == a);
}

// Bad inputs are refused with the input named; ticks are whole (1 ms) steps.
TEST(Simulator, RefusesBadInputsAndKeepsWholeTicks) {
  Simulator sim(shippedScenario("fig17_step_15deg.yaml"));
  EXPECT_THROW(sim.setValveOutputs({{std::nan(""), 0.0, 0.0}, 0.0}), InvalidInput);
  EXPECT_THROW(sim.setPressureSetpoints({Pressures(-1.0, 0.0, 0.0), 13.8}), InvalidInput);
  EXPECT_THROW(sim.step(-1.0), InvalidInput);
  sim.advanceTo(2500);
  EXPECT_EQ(sim.nowUs(), 2000);
  sim.advanceTo(3000);
  EXPECT_EQ(sim.nowUs(), 3000);
  sim.advanceTo(1000);  // the past: nothing
  EXPECT_EQ(sim.nowUs(), 3000);
}

// sPAM hysteresis: the stiffness pressure lags the chamber pressure by half the play width,
// so the bend on the way up differs from the bend on the way down (a loop), and without the
// effect both ways agree.
TEST(Simulator, HysteresisMakesUpAndDownSweepsDiffer) {
  for (bool hysteresis : {false, true}) {
    Scenario s = shippedScenario("fig17_step_15deg.yaml");
    s.effects = Effects{false, false, false, hysteresis};
    Simulator sim(s);
    const auto bend_at = [&](double p) {
      sim.setPressureSetpoints({Pressures(p, 0.0, 0.0), 13.8});
      sim.step(1.5);
      return std::acos(sim.groundTruth().tip.R_BaseTip(2, 2));
    };
    bend_at(0.0);
    const double up = (bend_at(1.0), bend_at(2.0));
    bend_at(4.0);
    const double down = (bend_at(3.0), bend_at(2.0));
    const double width = s.physics.spam_force.hysteresis_kpa;
    if (hysteresis) {
      EXPECT_GT(down - up, 0.01) << "a loop";
      EXPECT_NEAR(sim.groundTruth().stiffness_pressure_kpa[0], 2.0 + 0.5 * width, 0.02);
    } else {
      EXPECT_NEAR(down, up, 1e-6);
      EXPECT_NEAR(sim.groundTruth().stiffness_pressure_kpa[0], sim.groundTruth().spam_pressure_kpa[0], 1e-12);
    }
  }
}

// Pressure sensors: white noise of the configured sigma on the true pressure, on the ADC
// grid when one is set.
TEST(Simulator, PressureSensorsReadTheChambersWithNoise) {
  Scenario s = shippedScenario("fig17_step_15deg.yaml");
  s.noise.pressure_kpa = 0.1;
  s.initial_spam_pressures_kpa = Pressures(2.0, 3.0, 4.0);
  Simulator sim(s);
  double sum = 0.0, sum2 = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    sim.step(1e-3);
    const double e = sim.sensorPressures().spam_kpa[1] - sim.groundTruth().spam_pressure_kpa[1];
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.1, 0.01);
  EXPECT_EQ(sim.sensorPressures().utime, sim.nowUs());
  s.noise.pressure_quantum_kpa = 0.25;
  Simulator quantised(s);
  quantised.step(0.01);
  const double reading = quantised.sensorPressures().spam_kpa[2];
  EXPECT_NEAR(reading / 0.25, std::round(reading / 0.25), 1e-9);
}

// One stream per sensor: rendering frames (the camera's stream) leaves the IMU and pressure
// noise unchanged.
TEST(Simulator, SensorStreamsAreIndependent) {
  const Scenario s = shippedScenario("fig19_grow_to_light.yaml");
  Simulator quiet(s), filming(s);
  CameraFrame frame;
  for (int k = 0; k < 5; ++k) {
    quiet.step(0.05);
    filming.step(0.05);
    filming.renderFrame(frame);
  }
  EXPECT_EQ(quiet.latestImu().gravity_Imu_mps2, filming.latestImu().gravity_Imu_mps2);
  EXPECT_EQ(quiet.sensorPressures().spam_kpa, filming.sensorPressures().spam_kpa);
}

// The operator designates targets in order: at a time (Fig. 17) and when reached (Fig. 1).
TEST(ScenarioOperator, SwitchesTargetsAtTheirTimeOrWhenReached) {
  const Scenario step = shippedScenario("fig17_step_15deg.yaml");
  Simulator sim(step);
  ScenarioOperator op(step);
  op.act(sim);
  EXPECT_EQ(op.designatedTarget(), 0);
  while (sim.nowUs() < 990000) {
    sim.step(0.01);
    op.act(sim);
  }
  EXPECT_EQ(op.designatedTarget(), 0);
  sim.step(0.01);
  op.act(sim);
  EXPECT_EQ(op.designatedTarget(), 1);
  EXPECT_EQ(op.designatedSinceUs(), 1000000);
  EXPECT_GT(sim.targetTruth(1).off_axis_deg, 10.0);

  Scenario reach = shippedScenario("fig1_two_targets.yaml");
  reach.targets[0].position_m = Simulator(reach).groundTruth().tip.p_BaseTip_Base;  // already there
  Simulator sim2(reach);
  ScenarioOperator op2(reach);
  op2.act(sim2);
  EXPECT_EQ(op2.designatedTarget(), 1);
  EXPECT_EQ(op2.reachedUs()[0], 0);
  EXPECT_EQ(op2.reachedUs()[1], -1);
}

}  // namespace
}  // namespace vine::sim
