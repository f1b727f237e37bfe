// Fig. 16: open-loop bending Bode plots of the 30, 46, 66 and 91 inch robots, measured from
// the simulator running the shipped sweep scenarios (vine::experiments::measureBode, which
// `vine report` uses too): cutoff below 0.5 Hz, falling with length.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim_test_support.hpp"
#include "vine/experiments/open_loop.hpp"

namespace vine::sim {
namespace {

using experiments::BodePoint;
using experiments::cutoffHz;
using experiments::measureBode;

TEST(Bode, CutoffBelowHalfAHertzAndFallingWithLength) {
  double previous_cutoff = 1e9;
  for (int inches : {30, 46, 66, 91}) {
    Scenario s = testing::shippedScenario("fig16_bode_" + std::to_string(inches) + "in.yaml");
    s.physics_step_us = 2000;  // coarse ticks: the test stays fast
    s.shape_period_us = 10000;
    const std::vector<BodePoint> bode = measureBode(s);
    const double cutoff = cutoffHz(bode);
    std::string table;
    for (const BodePoint& p : bode) {
      table += std::to_string(p.frequency_hz) + " Hz: " + std::to_string(p.magnitude) + ", lag " +
               std::to_string(p.phase_lag_deg) + " deg; ";
    }
    RecordProperty("bode_" + std::to_string(inches) + "in", table);
    RecordProperty("cutoff_" + std::to_string(inches) + "in_hz", std::to_string(cutoff));
    std::printf("%d in: cutoff %.3f Hz | %s\n", inches, cutoff, table.c_str());
    EXPECT_GT(bode.front().magnitude, 0.9) << inches << " in: flat at low frequency";
    EXPECT_LT(bode.back().magnitude, 0.3) << inches << " in: rolled off by 2 Hz";
    EXPECT_GT(bode.back().phase_lag_deg, 60.0) << inches << " in: lag toward 90 deg (Fig. 16)";
    for (std::size_t i = 1; i < bode.size(); ++i) EXPECT_GT(bode[i].phase_lag_deg, bode[i - 1].phase_lag_deg);
    EXPECT_LT(cutoff, 0.5) << inches << " in";
    EXPECT_LT(cutoff, previous_cutoff) << inches << " in: the cutoff falls with length";
    previous_cutoff = cutoff;
  }
}

}  // namespace
}  // namespace vine::sim
