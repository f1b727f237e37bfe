// The step measures of `vine report` (vine::experiments::stepMetrics) on synthetic traces:
// settle time to 5% of the step, overshoot along the step's direction, and the segment that
// is the last target engaged, ending when the tip passes it.
#include <gtest/gtest.h>

#include <cmath>

#include "vine/experiments/closed_loop.hpp"
#include "vine/sample_statistics.hpp"
#include "vine/settling_time.hpp"

namespace vine::experiments {
namespace {

// A step from error0 along image x: exp(-t / tau), or with period_s > 0 the damped
// oscillation exp(-t / tau) cos(2 pi t / period), which goes past the target.
ClosedLoopTrace exponentialStep(double error0_deg, double tau_s, double period_s, double duration_s) {
  ClosedLoopTrace t;
  for (double time = 0.0; time <= duration_s + 1e-9; time += 0.033) {
    const double along = std::exp(-time / tau_s) * (period_s > 0.0 ? std::cos(2 * M_PI * time / period_s) : 1.0);
    t.t_s.push_back(time);
    t.designated.push_back(0);
    t.error_deg.push_back(std::fabs(along) * error0_deg);
    t.error_s.push_back(Eigen::Vector2d(along * 0.1, 0.0));
    t.distance_m.push_back(1.0);
    t.pressure_kpa.push_back(Pressures::Zero());
    t.alpha.push_back(1.0);
    t.p_BaseTip_Base.push_back(Eigen::Vector3d::Zero());
  }
  return t;
}

TEST(StepMetrics, SettleTimeOfAFirstOrderStep) {
  const StepMetrics m = stepMetrics(exponentialStep(15.0, 0.4, 0.0, 5.0));
  EXPECT_NEAR(m.initial_error_deg, 15.0, 1e-12);
  EXPECT_NEAR(m.settle_s, 0.4 * std::log(20.0), 0.04);  // exp(-t / tau) = 5%
  EXPECT_NEAR(m.overshoot_percent, 0.0, 1e-12);
}

TEST(StepMetrics, OvershootAlongTheStep) {
  const StepMetrics m = stepMetrics(exponentialStep(15.0, 0.4, 1.6, 5.0));
  // The first swing past: d/dt = 0 at w t = pi - atan(1 / (w tau)).
  const double w = 2 * M_PI / 1.6, t_past = (M_PI - std::atan(1.0 / (w * 0.4))) / w;
  EXPECT_NEAR(m.overshoot_percent, -100.0 * std::exp(-t_past / 0.4) * std::cos(w * t_past), 0.3);
  EXPECT_GT(m.settle_s, t_past);
  EXPECT_LE(m.settle_s, 0.4 * std::log(20.0) + 0.033);  // within the envelope's time
}

TEST(StepMetrics, TheStepIsTheLastTargetEngagedAndEndsWhenTheTipPassesIt) {
  // Aligned on target 0 for 1 s, then target 1 is designated 15 deg away (Fig. 17).
  const ClosedLoopTrace step = exponentialStep(15.0, 0.4, 0.0, 4.0);
  ClosedLoopTrace t = exponentialStep(0.5, 1e9, 0.0, 1.0 - 0.033);
  const double step_at_s = t.t_s.back() + 0.033;
  for (std::size_t k = 0; k < step.t_s.size(); ++k) {
    t.t_s.push_back(step_at_s + step.t_s[k]);
    t.designated.push_back(1);
    t.error_deg.push_back(step.error_deg[k]);
    t.error_s.push_back(step.error_s[k]);
    t.distance_m.push_back(1.0);
    t.pressure_kpa.push_back(Pressures::Zero());
    t.alpha.push_back(1.0);
    t.p_BaseTip_Base.push_back(Eigen::Vector3d::Zero());
  }
  StepMetrics m = stepMetrics(t);
  EXPECT_NEAR(m.step_at_s, step_at_s, 1e-9);
  EXPECT_NEAR(m.initial_error_deg, 15.0, 1e-12);
  EXPECT_NEAR(m.settle_s, 0.4 * std::log(20.0), 0.04);
  EXPECT_NEAR(m.end_s, t.t_s.back(), 1e-9);
  t = exponentialStep(15.0, 0.4, 0.0, 5.0);
  for (std::size_t k = 0; k < t.t_s.size(); ++k) {  // the tip passes the target at 3 s
    t.distance_m[k] = std::fabs(t.t_s[k] - 3.0) + 0.05;
    if (t.t_s[k] > 3.1) t.error_deg[k] = 90.0;
  }
  m = stepMetrics(t);
  EXPECT_NEAR(m.end_s, 3.0, 0.034);
  EXPECT_NEAR(m.settle_s, 0.4 * std::log(20.0), 0.04);
  for (auto& e : t.error_deg) e = std::min(e, 30.0);  // not passed: the late error counts
  EXPECT_TRUE(std::isinf(stepMetrics(t).settle_s));
}

// The report's error plots mark where the tip passed each target (targetPasses): the closest
// approach of every engaged segment after which the target ended up far off the axis; a
// segment whose target stays in front of the tip, and rows with no target, give none.
TEST(StepMetrics, TargetPassesAreTheClosestApproachesOfThePassedTargets) {
  ClosedLoopTrace t = exponentialStep(15.0, 0.4, 0.0, 6.0);
  for (std::size_t k = 0; k < t.t_s.size(); ++k) {
    const double time = t.t_s[k];
    t.designated[k] = time < 0.5 ? -1 : time < 3.5 ? 0 : 1;  // none yet, then target 0, then 1
    t.distance_m[k] = t.designated[k] == 0 ? std::fabs(time - 2.0) + 0.03 : 0.4;
    if (t.designated[k] == 0 && time > 2.2) t.error_deg[k] = 80.0;  // target 0 passed at 2 s
  }
  const std::vector<TargetPass> passes = targetPasses(t);
  ASSERT_EQ(passes.size(), 1u);
  EXPECT_EQ(passes[0].target, 0);
  EXPECT_NEAR(passes[0].t_s, 2.0, 0.034);
  EXPECT_NEAR(passes[0].distance_m, 0.03, 0.034);
  for (auto& e : t.error_deg) e = std::min(e, 30.0);  // never far off the axis: not passed
  EXPECT_TRUE(targetPasses(t).empty());
}

// The one mean and median of the sweep summaries, calibration figures and camera checks.
TEST(SampleStatistics, MeanAndMedianOfOddEvenAndEmptySamples) {
  EXPECT_DOUBLE_EQ(meanOf({1.0, 2.0, 6.0}), 3.0);
  EXPECT_DOUBLE_EQ(medianOf({6.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(medianOf({4.0, 1.0, 3.0, 2.0}), 2.5);  // the two middle values' mean
  EXPECT_DOUBLE_EQ(meanOf({}), 0.0);
  EXPECT_DOUBLE_EQ(medianOf({}), 0.0);
}

TEST(SettlingTime, StaysBelowToTheEnd) {
  EXPECT_EQ(settlingTime({0, 1, 2, 3}, {5, 0.5, 2, 0.5}, 1.0), 3.0);
  EXPECT_EQ(settlingTime({0, 1}, {0.1, 0.2}, 1.0), 0.0);
  EXPECT_TRUE(std::isinf(settlingTime({0, 1}, {0.1, 2.0}, 1.0)));
  EXPECT_TRUE(std::isinf(settlingTime({0, 1}, {0.1, NAN}, 1.0)));
  EXPECT_TRUE(std::isinf(settlingTime({}, {}, 1.0)));
}

}  // namespace
}  // namespace vine::experiments
