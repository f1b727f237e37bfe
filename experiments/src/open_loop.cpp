#include "vine/experiments/open_loop.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/kinematics.hpp"
#include "vine/sim/scenario_operator.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::experiments {
namespace {
}

BackboneBend backboneBend(const sim::DiscreteBackbone& backbone) {
  const Eigen::VectorXd& X = backbone.coordinates();
  double bend = 0.0, length = 0.0;
  for (int j = 0; j < backbone.segments(); ++j) {
    length += X[3 * j];
    bend += X[3 * j + 1];
  }
  return {length, bend / length};
}

double staticCurvatureAmplitude(const sim::Scenario& s) {
  const KinematicsModel truth(s.truth);
  const sim::SweepSpec& w = s.open_loop.sweep;
  Pressures high = Pressures::Zero(), low = Pressures::Zero();
  high[w.spams[0]] = low[w.spams[1]] = w.offset_kpa + w.amplitude_kpa;
  high[w.spams[1]] = low[w.spams[0]] = w.offset_kpa - w.amplitude_kpa;
  const Eigen::Vector3d x_high = truth.arcCoordinates(1.0, high), x_low = truth.arcCoordinates(1.0, low);
  return 0.5 * (x_high[1] / x_high[0] - x_low[1] / x_low[0]);
}

std::vector<BodePoint> measureBode(const sim::Scenario& s, double sample_period_s) {
  if (!s.open_loop.enabled || !s.open_loop.has_sweep) throw InvalidInput(s.source + ": open_loop.sweep: the Bode experiment needs a sweep");
  sim::Simulator sim(s);
  sim::ScenarioOperator op(s);
  const double reference = staticCurvatureAmplitude(s);
  std::vector<BodePoint> points;
  for (const sim::SweepSegment& segment : sim::sweepSchedule(s.open_loop.sweep)) {
    const double w = 2 * kPi * segment.frequency_hz;
    double high = -1e9, low = 1e9;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    while (sim.nowUs() * 1e-6 < segment.end_s - 1e-9) {
      op.act(sim);
      sim.step(sample_period_s);
      const double t = sim.nowUs() * 1e-6 - segment.start_s;
      if (t < 1.0 / segment.frequency_hz) continue;  // the transient cycle
      const double curvature = backboneBend(sim.backbone()).curvature_per_m;
      high = std::max(high, curvature);
      low = std::min(low, curvature);
      const Eigen::Vector3d basis(1.0, std::sin(w * t), std::cos(w * t));
      normal += basis * basis.transpose();
      rhs += basis * curvature;
    }
    const Eigen::Vector3d fit = normal.ldlt().solve(rhs);  // c + A sin + B cos
    points.push_back({segment.frequency_hz, 0.5 * (high - low) / reference, std::atan2(-fit[2], fit[1]) * 180.0 / kPi});
  }
  return points;
}

double cutoffHz(const std::vector<BodePoint>& bode) {
  VINE_DEMAND(!bode.empty());
  const double level = 1.0 / std::sqrt(2.0);
  for (std::size_t i = 1; i < bode.size(); ++i) {
    if (bode[i].magnitude < level) {
      const double w = (bode[i - 1].magnitude - level) / (bode[i - 1].magnitude - bode[i].magnitude);
      return std::exp(std::log(bode[i - 1].frequency_hz) + w * (std::log(bode[i].frequency_hz) - std::log(bode[i - 1].frequency_hz)));
    }
  }
  return bode.back().frequency_hz;
}

GrowthTrial runGrowthTrial(const sim::Scenario& s, double sample_period_s) {
  const Pressures& p = s.open_loop.spam_pressures_kpa;
  int spam = 0;
  for (int i = 1; i < kNumSpams; ++i) spam = p[i] > p[spam] ? i : spam;
  if (!s.open_loop.enabled || p[spam] <= 0.0 || p.sum() != p[spam]) {
    throw InvalidInput(s.source + ": open_loop.spam_pressures_kpa: a growth trial pressurises exactly one sPAM");
  }
  GrowthTrial trial;
  trial.spam_index = spam;
  trial.pressure_kpa = p[spam];
  const double psi = s.truth.spams[spam].angle_rad;
  const Eigen::Vector2d toward(std::cos(psi), std::sin(psi));  // the bending plane's lateral axis
  sim::Simulator sim(s);
  sim::ScenarioOperator op(s);
  while (sim.nowUs() * 1e-6 < s.duration_s - 1e-9) {
    op.act(sim);
    sim.step(sample_period_s);
    if (!sim.groundTruth().growing && !trial.points.empty()) continue;
    const Eigen::Vector3d& tip = sim.groundTruth().tip.p_BaseTip_Base;
    trial.points.push_back({backboneBend(sim.backbone()).length_m, Eigen::Vector2d(tip.z(), toward.dot(tip.head<2>()))});
  }
  trial.fit = fitGrowthTrialCurvature(trial.points);
  return trial;
}

}  // namespace vine::experiments
