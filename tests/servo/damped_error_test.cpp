// s_dot from timestamps (dropped, repeated and late frames, gaps, resets), the damped error of
// Eq. 43, and damping that reduces overshoot on a second-order plant (a linear image plant
// behind first-order pressure dynamics), where the paper's printed sign does the opposite.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/servo/damped_error.hpp"
#include "vine/servo/servo_law.hpp"

namespace vine::servo {
namespace {

constexpr std::int64_t kFrameUs = 33333;

TEST(FeatureRate, FromTimestampsWithDroppedFrames) {
  FeatureRateOptions options;
  options.filter_time_constant_s = 0.05;
  FeatureRateEstimator rate(options);
  const Eigen::Vector2d v(0.3, -0.1);  // per second
  std::int64_t t_us = 1000000;
  for (int frame = 0; frame < 40; ++frame) {
    if (frame % 7 == 3 || frame % 11 == 5) {  // dropped frames: the timestamp jumps
      t_us += kFrameUs;
      continue;
    }
    ASSERT_TRUE(rate.update(t_us, Eigen::Vector2d(0.1, 0.2) + 1e-6 * t_us * v));
    if (frame > 0) {
      EXPECT_MATRIX_NEAR(rate.rate(), v, 1e-9) << frame;
    }
    t_us += kFrameUs + (frame % 3) * 1000;  // and jitter
  }
}

TEST(FeatureRate, RepeatedAndLateFramesChangeNothing) {
  FeatureRateEstimator rate;
  rate.update(0, Eigen::Vector2d(0, 0));
  rate.update(kFrameUs, Eigen::Vector2d(0.01, 0));
  const Eigen::Vector2d before = rate.rate();
  EXPECT_FALSE(rate.update(kFrameUs, Eigen::Vector2d(0.01, 0)));  // the same frame again
  EXPECT_FALSE(rate.update(kFrameUs / 2, Eigen::Vector2d(5, 5)));  // an older frame
  EXPECT_MATRIX_NEAR(rate.rate(), before, 0.0);
  EXPECT_GT(rate.rate().x(), 0.29);
}

TEST(FeatureRate, GapAndResetRestartTheTrack) {
  FeatureRateOptions options;
  options.max_gap_s = 0.25;
  FeatureRateEstimator rate(options);
  rate.update(0, Eigen::Vector2d(0, 0));
  rate.update(kFrameUs, Eigen::Vector2d(0.01, 0));
  EXPECT_TRUE(rate.hasRate());
  rate.update(kFrameUs + 300000, Eigen::Vector2d(0.5, 0));  // re-acquired elsewhere
  EXPECT_FALSE(rate.hasRate());
  EXPECT_MATRIX_NEAR(rate.rate(), Eigen::Vector2d::Zero(), 0.0);
  rate.update(2 * kFrameUs + 300000, Eigen::Vector2d(0.5, 0.01));
  EXPECT_NEAR(rate.rate().y(), 0.01 / 0.033333, 1e-9);
  rate.reset();
  EXPECT_FALSE(rate.hasSample());
  EXPECT_MATRIX_NEAR(rate.rate(), Eigen::Vector2d::Zero(), 0.0);
}

TEST(FeatureRate, LowPassHasItsTimeConstant) {
  FeatureRateOptions options;
  options.filter_time_constant_s = 0.1;
  FeatureRateEstimator rate(options);
  std::int64_t t = 0;
  double s = 0.0;
  rate.update(t, Eigen::Vector2d(s, 0));
  t += 1000;
  rate.update(t, Eigen::Vector2d(s, 0));  // at rest: s_dot = 0
  for (int k = 0; k < 100; ++k) {  // then 1/s for 0.1 s in 1 ms frames
    t += 1000;
    s += 1e-3;
    rate.update(t, Eigen::Vector2d(s, 0));
  }
  EXPECT_NEAR(rate.rate().x(), 1.0 - std::exp(-1.0), 1e-9);
}

TEST(FeatureRate, OptionsNameTheField) {
  FeatureRateOptions options;
  options.max_gap_s = 0;
  try {
    options.validate();
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("rate.max_gap_s:", 0), 0u) << e.what();
  }
}

TEST(DampedError, IsEq43WithDampingOpposingMotion) {
  const Gains gains{4.0, 1.5};
  const Eigen::Vector2d e = dampedError(Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, -0.2),
                                        Eigen::Vector2d(-0.3, 0.1), gains);
  EXPECT_MATRIX_NEAR(e, Eigen::Vector2d(4 * -0.1 - 1.5 * -0.3, 4 * 0.2 - 1.5 * 0.1), 1e-15);
  // Moving toward s* already: damping reduces the commanded feature rate.
  const Eigen::Vector2d undamped = dampedError(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, 0),
                                               Eigen::Vector2d(-0.2, 0), Gains{4.0, 0.0});
  const Eigen::Vector2d damped = dampedError(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, 0),
                                             Eigen::Vector2d(-0.2, 0), Gains{4.0, 1.0});
  EXPECT_LT(std::fabs(damped.x()), std::fabs(undamped.x()));
}

// s = s_target_offset + J p, with tau p' = p_cmd - p (first-order pressures): with the
// integrating law the closed loop is tau s'' + (1 + Kd) s' + Kp s = 0, second order.
double stepOvershoot(const Gains& gains) {
  Matrix23 J;
  for (int i = 0; i < 3; ++i) {
    const double psi = M_PI / 2 + 2 * M_PI * i / 3;
    J.col(i) = 0.25 * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  const double tau = 1.0 / (2 * M_PI * 0.5), dt = 1.0 / 30;
  ServoLaw law(LawOptions{}, 13.8);
  FeatureRateOptions rate_options;
  rate_options.filter_time_constant_s = 0.0;
  FeatureRateEstimator rate(rate_options);
  const Eigen::Vector2d offset(0.15, 0.1);  // the target jumps to here (the step)
  Pressures p = Pressures::Zero(), p_cmd = Pressures::Zero();
  double overshoot = 0.0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector2d s = offset + J * p;
    rate.update(k * kFrameUs, s);
    p_cmd = law.step(J, Eigen::Vector2d::Zero(), s, rate.rate(), gains, p_cmd, dt).setpoint_kpa;
    overshoot = std::max(overshoot, -s.dot(offset.normalized()) / offset.norm());
    p = p_cmd + (p - p_cmd) * std::exp(-dt / tau);
  }
  return overshoot;
}

TEST(DampedError, DampingReducesOvershootOnASecondOrderPlant) {
  const double kp = 6.0;
  const double none = stepOvershoot({kp, 0.0});
  const double damped = stepOvershoot({kp, 1.0});
  const double printed_sign = stepOvershoot({kp, -1.0});  // "+ Kd s_dot" as printed
  std::printf("overshoot: Kd = 0: %.3f, Kd = 1: %.3f, Kd = 1 with the printed sign: %.3f\n", none,
              damped, printed_sign);
  EXPECT_GT(none, 0.15);
  EXPECT_LT(damped, 0.5 * none);
  EXPECT_GT(printed_sign, none);
}

}  // namespace
}  // namespace vine::servo
