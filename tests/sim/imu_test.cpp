// The tip IMU: gravity in the camera frame, consistent with the true tip, base and beta.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "sim_test_support.hpp"
#include "support/test_helpers.hpp"
#include "vine/angles.hpp"

namespace vine::sim {
namespace {

Scenario imuScenario() {
  Scenario s = testing::shippedScenario("fig19_grow_to_light.yaml");
  s.noise.imu_mps2 = 0.0;
  s.noise.imu_bias_mps2 = 0.0;
  return s;
}

// Noiseless, the IMU reads R_CameraWorld g_World: through the base pose, the true (sagging,
// bent) tip rotation and beta; 9.81 m/s^2 long.
TEST(Imu, GravityIsWorldGravitySeenFromTheTrueCamera) {
  Scenario s = imuScenario();
  s.initial_spam_pressures_kpa = Pressures(3.0, 0.5, 1.5);
  s.spin.script = {{0.0, 10.0}, {2.0, 70.0}};
  Simulator sim(s);
  sim.setPressureSetpoints({Pressures(6.0, 0.0, 2.0), 13.8});
  for (int k = 0; k < 20; ++k) {
    sim.step(0.1);
    const GroundTruth& truth = sim.groundTruth();
    const Eigen::Matrix3d R_WorldCamera = s.base_pose.R_WorldBase * truth.tip.R_BaseTip *
                                          Eigen::AngleAxisd(truth.beta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d expected = R_WorldCamera.transpose() * Eigen::Vector3d(0, 0, -kStandardGravityMps2);
    const ImuSample& imu = sim.latestImu();
    ASSERT_EQ(imu.utime, sim.nowUs());  // 100 ms steps land on the 100 Hz grid
    EXPECT_MATRIX_NEAR(imu.gravity_Camera_mps2, expected, 1e-12);
    EXPECT_NEAR(imu.gravity_Camera_mps2.norm(), kStandardGravityMps2, 1e-12);
    EXPECT_MATRIX_NEAR(imu.q_WorldImu.toRotationMatrix(), R_WorldCamera, 1e-12);
  }
  std::vector<ImuSample> samples;
  sim.imuSamplesSince(0, samples);
  EXPECT_EQ(samples.size(), 64u);  // the ring keeps the last 64 of 201 samples
  EXPECT_EQ(sim.imuSampleCount(), 201u);
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_EQ(samples[i].utime - samples[i - 1].utime, 10000);
}

// With the robot straight and horizontal, spin alone turns gravity in the image plane by
// -beta (R_TipCamera = Rz(beta), Eq. 36); the paper's Eq. 50 recovers beta from it with
// the terms in the order atan2(g0) - atan2(g).
TEST(Imu, SpinTurnsGravityInTheImagePlaneByMinusBeta) {
  Scenario s = imuScenario();
  s.effects.gravity = false;  // straight
  Simulator straight(s);
  const Eigen::Vector3d g0 = straight.latestImu().gravity_Camera_mps2;
  for (double beta_deg : {5.0, 45.0, -120.0}) {
    s.spin.initial_deg = beta_deg;
    Simulator sim(s);
    const Eigen::Vector3d g = sim.latestImu().gravity_Camera_mps2;
    const double turn = std::remainder(std::atan2(g.y(), g.x()) - std::atan2(g0.y(), g0.x()), 2 * M_PI);
    EXPECT_NEAR(turn / kRadPerDeg, -beta_deg, 1e-9);
    EXPECT_NEAR(g.z(), g0.z(), 1e-12);
  }
}

// Noise and bias: white noise of the configured sigma about R g + bias, the bias fixed per
// seed; a rotated mount reports in its own frame.
TEST(Imu, NoiseBiasAndMountFollowTheScenario) {
  Scenario s = imuScenario();
  s.effects.gravity = false;
  s.noise.imu_mps2 = 0.05;
  s.noise.imu_bias_mps2 = 0.1;
  s.R_CameraImu = rotationFromRpyDeg(Eigen::Vector3d(0, 0, 90));
  Simulator sim(s);
  const Eigen::Vector3d truth_Camera = sim.groundTruth().gravity_Camera_mps2;
  std::vector<ImuSample> samples;
  std::uint64_t seen = 0;
  for (int k = 0; k < 50; ++k) {
    sim.step(0.5);
    sim.imuSamplesSince(seen, samples);
    seen = sim.imuSampleCount();
  }
  ASSERT_GT(samples.size(), 2000u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), mean2 = Eigen::Vector3d::Zero();
  for (const ImuSample& m : samples) {
    EXPECT_MATRIX_NEAR(m.gravity_Camera_mps2, s.R_CameraImu * m.gravity_Imu_mps2, 1e-12);
    const Eigen::Vector3d e = m.gravity_Imu_mps2 - s.R_CameraImu.transpose() * truth_Camera;
    mean += e;
    mean2 += e.cwiseProduct(e);
  }
  mean /= samples.size();
  const Eigen::Vector3d sd = (mean2 / samples.size() - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sd[k], 0.05, 0.005);
  EXPECT_GT(mean.norm(), 0.01);  // a bias, drawn once
  EXPECT_LT(mean.norm(), 0.6);
  Simulator again(s);
  again.step(0.5);
  std::vector<ImuSample> replay;
  again.imuSamplesSince(0, replay);
  EXPECT_EQ(replay.back().gravity_Imu_mps2, samples[replay.size() - 1].gravity_Imu_mps2);  // same seed, same bytes
}

}  // namespace
}  // namespace vine::sim
