// Pneumatics: ISO 6358 valves, isothermal chambers whose volume grows with length.
#include <gtest/gtest.h>

#include <cmath>

#include "vine/sim/pneumatics.hpp"

namespace vine::sim {
namespace {

constexpr double kLength = 0.42;

std::array<double, kNumChambers> uniform(double value) { return {value, value, value, value}; }

// Fully open from the supply into a chamber at atmosphere: the rated flow; closed: none;
// venting flows out; nothing flows between equal pressures.
TEST(Pneumatics, ValveFlowFollowsIso6358) {
  const PneumaticParameters p;
  const Pneumatics pn(p, kLength);
  const double rated = p.spam.valve_max_flow_nl_per_min * 1e-3 / 60.0;
  EXPECT_NEAR(pn.inflow_m3n_per_s(0, 1.0, 0.0), rated, 1e-12);
  EXPECT_NEAR(pn.inflow_m3n_per_s(0, 0.5, 0.0), 0.5 * rated, 1e-12);
  EXPECT_EQ(pn.inflow_m3n_per_s(0, 0.0, 5.0), 0.0);
  EXPECT_LT(pn.inflow_m3n_per_s(0, -1.0, 5.0), 0.0);
  EXPECT_EQ(pn.inflow_m3n_per_s(0, -1.0, 0.0), 0.0);
  EXPECT_EQ(pn.inflow_m3n_per_s(0, 1.0, p.supply_kpa), 0.0);
  // Venting slows as the chamber nears atmosphere (subsonic flow).
  EXPECT_GT(-pn.inflow_m3n_per_s(0, -1.0, 10.0), -pn.inflow_m3n_per_s(0, -1.0, 1.0));
}

double timeToReach(Pneumatics& pn, double alpha, double target_kpa) {
  pn.setPressures(uniform(0.0));
  pn.setSetpoints(uniform(2.0 * target_kpa));
  double t = 0.0;
  while (pn.pressures_kpa()[0] < target_kpa && t < 100.0) {
    pn.step(1e-4, alpha, 0.0);
    t += 1e-4;
  }
  return t;
}

// The regulators hold their set-points, never leave [atmosphere, supply], and a longer
// robot (a larger chamber) fills more slowly, in proportion to its volume.
TEST(Pneumatics, RegulatorsHoldSetpointsAndLargerChambersFillSlower) {
  const PneumaticParameters p;
  Pneumatics pn(p, kLength);
  pn.setSetpoints({5.0, 13.8, 0.0, 13.8});
  pn.setPressures({0.0, 0.0, 10.0, 0.0});
  for (int k = 0; k < 10000; ++k) {
    pn.step(1e-3, 1.0, 0.0);
    for (double q : pn.pressures_kpa()) {
      ASSERT_GE(q, 0.0);
      ASSERT_LE(q, p.supply_kpa);
    }
  }
  EXPECT_NEAR(pn.pressures_kpa()[0], 5.0, 1e-3);
  EXPECT_NEAR(pn.pressures_kpa()[1], 13.8, 1e-3);
  EXPECT_NEAR(pn.pressures_kpa()[2], 0.0, 0.01);
  EXPECT_NEAR(pn.pressures_kpa()[3], 13.8, 1e-3);
  const double short_time = timeToReach(pn, 0.3, 4.0), long_time = timeToReach(pn, 1.0, 4.0);
  const double volume_ratio = pn.volume_m3(0, 1.0) / pn.volume_m3(0, 0.3);
  EXPECT_NEAR(long_time / short_time, volume_ratio, 0.02 * volume_ratio);
}

// Drive mode: an open fill valve raises the pressure, an open vent lowers it.
TEST(Pneumatics, ValveOpeningsDriveTheChambers) {
  Pneumatics pn(PneumaticParameters{}, kLength);
  pn.setPressures(uniform(5.0));
  pn.setValveOpenings({0.5, -0.5, 0.0, 0.0});
  EXPECT_FALSE(pn.setpointMode());
  pn.step(0.1, 1.0, 0.0);
  EXPECT_GT(pn.pressures_kpa()[0], 5.5);
  EXPECT_LT(pn.pressures_kpa()[1], 4.9);  // venting is slower: subsonic to atmosphere
  EXPECT_DOUBLE_EQ(pn.pressures_kpa()[2], 5.0);
}

// Growth draws air: with valves shut, P V stays constant (isothermal) as V grows.
TEST(Pneumatics, GrowthLowersTheMainTubePressureIsothermally) {
  const PneumaticParameters p;
  Pneumatics pn(p, kLength);
  pn.setPressures(uniform(13.8));
  pn.setValveOpenings(uniform(0.0));
  const double v0 = pn.volume_m3(kMainTube, 0.5), v1 = pn.volume_m3(kMainTube, 0.51);
  for (int k = 0; k < 1000; ++k) pn.step(1e-3, 0.5 + 0.01 * k / 1000.0, 0.01);
  const double expected = (13.8 + p.atmosphere_kpa) * v0 / v1 - p.atmosphere_kpa;
  EXPECT_NEAR(pn.pressures_kpa()[kMainTube], expected, 0.01);
}

}  // namespace
}  // namespace vine::sim
