// Fig. 16: open-loop bending Bode plots of the 30, 46, 66 and 91 inch robots, measured from
// the simulator running the shipped sweep scenarios: cutoff below 0.5 Hz, falling with length.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim_test_support.hpp"
#include "vine/kinematics.hpp"
#include "vine/sim/scenario_operator.hpp"

namespace vine::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Signed backbone curvature toward base +x (sPAM 1 at psi = 0): sum of the segments' bends
/// u_j over their lengths (no wrap-around however far a long robot curls; v = 0 here).
double curvature(const DiscreteBackbone& backbone) {
  const Eigen::VectorXd& X = backbone.coordinates();
  double bend = 0.0, length = 0.0;
  for (int j = 0; j < backbone.segments(); ++j) {
    length += X[3 * j];
    bend += X[3 * j + 1];
  }
  return bend / length;
}

struct BodePoint {
  double frequency_hz;
  double magnitude;  // half peak-to-peak curvature / the static one (the paper's kappa_omega)
  double phase_lag_deg;
};

/// Static half peak-to-peak curvature: libvine's response to the sweep's extreme pressures.
double staticAmplitude(const Scenario& s) {
  const KinematicsModel truth(s.truth);
  const SweepSpec& w = s.open_loop.sweep;
  Pressures high = Pressures::Zero(), low = Pressures::Zero();
  high[w.spams[0]] = low[w.spams[1]] = w.offset_kpa + w.amplitude_kpa;
  high[w.spams[1]] = low[w.spams[0]] = w.offset_kpa - w.amplitude_kpa;
  const Eigen::Vector3d x_high = truth.arcCoordinates(1.0, high), x_low = truth.arcCoordinates(1.0, low);
  return 0.5 * (x_high[1] / x_high[0] - x_low[1] / x_low[0]);
}

/// Runs the sweep (the scenario's operator at 100 Hz) and measures each frequency over all
/// but its first cycle: magnitude from the extremes, phase from a least-squares sinusoid.
std::vector<BodePoint> measureBode(const Scenario& s) {
  Simulator sim(s);
  ScenarioOperator op(s);
  const double reference = staticAmplitude(s);
  std::vector<BodePoint> points;
  for (const SweepSegment& segment : sweepSchedule(s.open_loop.sweep)) {
    const double w = 2 * kPi * segment.frequency_hz;
    double high = -1e9, low = 1e9;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    while (sim.nowUs() * 1e-6 < segment.end_s - 1e-9) {
      op.act(sim);
      sim.step(0.01);
      const double t = sim.nowUs() * 1e-6 - segment.start_s;
      if (t < 1.0 / segment.frequency_hz) continue;  // the transient cycle
      const double angle = curvature(sim.backbone());
      high = std::max(high, angle);
      low = std::min(low, angle);
      const Eigen::Vector3d basis(1.0, std::sin(w * t), std::cos(w * t));
      normal += basis * basis.transpose();
      rhs += basis * angle;
    }
    const Eigen::Vector3d fit = normal.ldlt().solve(rhs);  // c + A sin + B cos
    points.push_back({segment.frequency_hz, 0.5 * (high - low) / reference,
                      std::atan2(-fit[2], fit[1]) * 180.0 / kPi});
  }
  return points;
}

/// Where the magnitude first drops below 1/sqrt(2), interpolated in log frequency.
double cutoffHz(const std::vector<BodePoint>& bode) {
  const double level = 1.0 / std::sqrt(2.0);
  for (std::size_t i = 1; i < bode.size(); ++i) {
    if (bode[i].magnitude < level) {
      const double w = (bode[i - 1].magnitude - level) / (bode[i - 1].magnitude - bode[i].magnitude);
      return std::exp(std::log(bode[i - 1].frequency_hz) + w * (std::log(bode[i].frequency_hz) - std::log(bode[i - 1].frequency_hz)));
    }
  }
  return bode.back().frequency_hz;
}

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
