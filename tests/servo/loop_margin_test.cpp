// The sampled loop's stability margins (loop_margin.hpp): the eigenvalue analysis agrees with
// a direct time-domain simulation of the same loop, the default gains keep a stated margin
// at the delay the multi-process system has, and the former defaults did not.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "vine/servo/gains.hpp"
#include "vine/servo/loop_margin.hpp"

namespace vine::servo {
namespace {

// The scalar loop of loop_margin.hpp simulated in 0.1 ms sub-steps (exact lag per sub-step,
// the delay as a queue of set-point changes), from y = 1: the error's envelope over the last
// frames relative to the first, per frame (about the spectral radius).
double simulatedGrowthPerFrame(const Gains& gains, const SampledLoop& loop, double g, int frames = 600) {
  const double sub_s = 1e-4;
  const int subs_per_frame = static_cast<int>(std::lround(loop.frame_period_s / sub_s));
  const int delay_subs = static_cast<int>(std::lround(loop.delay_s / sub_s));
  const double decay = loop.pressure_time_constant_s > 0.0 ? std::exp(-sub_s / loop.pressure_time_constant_s) : 0.0;
  const double T = subs_per_frame * sub_s;
  const double a = loop.rate_filter_time_constant_s > 0.0 ? -std::expm1(-T / loop.rate_filter_time_constant_s) : 1.0;
  double x = 1.0 / g, applied = x, c = x, y_prev = 1.0, r = 0.0;
  std::deque<std::pair<int, double>> pending;  // (sub-step due, set-point)
  double first_peak = 0.0, last_peak = 0.0;
  for (int k = 0; k < frames; ++k) {
    const double y = g * x;
    r += a * ((y - y_prev) / T - r);
    y_prev = y;
    c += T * (-gains.kp_per_s * y - gains.kd * r);
    pending.emplace_back(k * subs_per_frame + delay_subs, c);
    for (int j = 0; j < subs_per_frame; ++j) {
      const int now = k * subs_per_frame + j;
      while (!pending.empty() && pending.front().first <= now) {
        applied = pending.front().second;
        pending.pop_front();
      }
      x = applied + (x - applied) * decay;
    }
    if (k < 60) first_peak = std::max(first_peak, std::abs(y));
    if (k >= frames - 60) last_peak = std::max(last_peak, std::abs(y));
  }
  return std::pow(last_peak / first_peak, 1.0 / (frames - 60));
}

Gains formerDefaultGains() {
  GainOptions former;
  former.kp_tuned_per_s = 8.0;
  former.kd_tuned = 2.0;
  return conservativeGains(former);
}

TEST(LoopMargin, TheEigenvalueAnalysisAgreesWithASimulationOfTheLoop) {
  for (const double tau_s : {0.01, 0.32}) {
    for (const double delay_s : {0.0, 0.012, 0.045}) {
      for (const Gains& gains : {conservativeGains(GainOptions{}), formerDefaultGains()}) {
        SampledLoop loop;
        loop.pressure_time_constant_s = tau_s;
        loop.delay_s = delay_s;
        const double margin = gainMargin(gains, loop);
        ASSERT_GT(margin, 0.5);
        if (margin >= 100.0) continue;  // stable beyond the search range (tau 0.32, no delay)
        SCOPED_TRACE(testing::Message() << "tau " << tau_s << " delay " << delay_s << " Kd " << gains.kd << " margin " << margin);
        EXPECT_LT(loopSpectralRadius(gains, loop, 0.97 * margin), 1.0);
        EXPECT_GT(loopSpectralRadius(gains, loop, 1.03 * margin), 1.0);
        EXPECT_LT(simulatedGrowthPerFrame(gains, loop, 0.9 * margin), 1.0);   // decays below ...
        EXPECT_GT(simulatedGrowthPerFrame(gains, loop, 1.1 * margin), 1.0);   // ... grows above
        EXPECT_NEAR(simulatedGrowthPerFrame(gains, loop, 0.5 * margin), loopSpectralRadius(gains, loop, 0.5 * margin), 0.02);
      }
    }
  }
}

// The loop the processes have (docs/system.md, Latency): 30 Hz frames answered within
// gains.loop_delay_s, pressures that follow a set-point within ~10 ms (the simulator's
// regulated valves, docs/simulator.md) up to the paper's 0.5 Hz (tau = 0.32 s); frames a
// frame late, and 10 Hz frames, as on a loaded machine.
TEST(LoopMargin, DefaultGainsStayStableUpToFiveTimesTheCalibratedJacobianAtTheMeasuredDelay) {
  const GainOptions defaults;
  const Gains gains = conservativeGains(defaults);
  for (const double tau_s : {0.0, 0.01, 0.03, 0.1, 0.32}) {
    for (const double delay_s : {0.0, defaults.loop_delay_s, 1.0 / 30.0, 0.05}) {
      SampledLoop loop;
      loop.pressure_time_constant_s = tau_s;
      loop.delay_s = delay_s;
      EXPECT_GE(gainMargin(gains, loop), 5.0) << "tau " << tau_s << " delay " << delay_s;
    }
    SampledLoop slow_frames;
    slow_frames.frame_period_s = 0.1;
    slow_frames.pressure_time_constant_s = tau_s;
    slow_frames.delay_s = defaults.loop_delay_s;
    EXPECT_GE(gainMargin(gains, slow_frames), 3.0) << "10 Hz frames, tau " << tau_s;
  }
}

TEST(LoopMargin, TheFormerGainsToleratedLessThanThreeTimesTheCalibratedJacobian) {
  const Gains gains = formerDefaultGains();  // Kp = 4/s, Kd = 1
  SampledLoop fast_pressures;
  fast_pressures.pressure_time_constant_s = 0.01;
  fast_pressures.delay_s = GainOptions{}.loop_delay_s;
  EXPECT_LT(gainMargin(gains, fast_pressures), 3.0);
  fast_pressures.delay_s = 1.0 / 30.0;  // a frame late
  EXPECT_LT(gainMargin(gains, fast_pressures), 2.0);
  fast_pressures.frame_period_s = 0.1;  // 10 Hz frames: at the edge with a perfect Jacobian
  EXPECT_LT(gainMargin(gains, fast_pressures), 1.1);
}

}  // namespace
}  // namespace vine::servo
