#include "vine/experiments/model_accuracy.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "vine/sim/simulator.hpp"

namespace vine::experiments {
namespace {

// Where the tracker sits: its frame is the base frame turned and moved (unknown to the fit).
RigidTransform trackerPlacement() {
  RigidTransform t;
  t.R_TrackerBase = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX())).toRotationMatrix();
  t.p_TrackerBase_Tracker = Eigen::Vector3d(0.31, -0.12, 0.05);
  return t;
}

std::vector<Pressures> randomTriples(int count, double p_max, SyntheticRandom& random) {
  std::vector<Pressures> triples;
  for (int j = 0; j < count; ++j) triples.emplace_back(random.uniform(0, p_max), random.uniform(0, p_max), random.uniform(0, p_max));
  return triples;
}

// Holds each triple on the true robot and measures its tip with the tracker.
std::vector<TipSample> measure(sim::Simulator& sim, const std::vector<Pressures>& triples, const ModelAccuracyOptions& o,
                               double main_tube_kpa, SyntheticRandom& random) {
  const RigidTransform tracker = trackerPlacement();
  std::vector<TipSample> samples;
  for (const Pressures& p : triples) {
    sim.setPressureSetpoints({p, main_tube_kpa});
    sim.step(o.settle_s);
    const Eigen::Vector3d noise(random.normal(), random.normal(), random.normal());
    samples.push_back({o.alpha, p, tracker.trackerFromBase(sim.groundTruth().tip.p_BaseTip_Base) + o.noise_m * noise});
  }
  return samples;
}

}  // namespace

ErrorStats errorStats(const std::vector<double>& errors_m) {
  ErrorStats s;
  for (double e : errors_m) {
    s.mean_m += e;
    s.max_m = std::max(s.max_m, e);
  }
  if (!errors_m.empty()) s.mean_m /= static_cast<double>(errors_m.size());
  return s;
}

ModelAccuracy measureModelAccuracy(const sim::Scenario& scenario, const ModelAccuracyOptions& o) {
  sim::Scenario s = scenario;
  s.targets.clear();
  s.open_loop = sim::OpenLoopSpec{};
  s.growth.initial_alpha = o.alpha;
  s.growth.rate_per_s = 0.0;
  s.spin = sim::SpinModel{};
  sim::Simulator sim(s);
  SyntheticRandom random(o.seed);
  const double p_max = s.truth.limits.max_pressure_kpa;
  std::vector<Pressures> fitted = randomTriples(o.random_triples, p_max, random);
  for (int i = 0; o.primary_fraction > 0.0 && i < kNumSpams; ++i) fitted.push_back(o.primary_fraction * p_max * Pressures::Unit(i));
  const std::vector<Pressures> held_out = randomTriples(o.validation_triples, p_max, random);
  ModelAccuracy out;
  out.samples = measure(sim, fitted, o, s.growth.main_tube_kpa, random);
  out.validation = measure(sim, held_out, o, s.growth.main_tube_kpa, random);
  out.robot_length_m = o.alpha * s.robot.backbone.equilibrium_length_m;
  CalibrationOptions registration_only;
  registration_only.fit_robot = false;
  out.before = calibrate(s.robot, out.samples, registration_only);
  out.after = calibrate(s.robot, out.samples, CalibrationOptions{});
  out.before_fit = errorStats(out.before.errors_m);
  out.after_fit = errorStats(out.after.errors_m);
  out.before_validation = errorStats(tipErrors(s.robot, out.before.base_in_tracker, out.validation));
  out.after_validation = errorStats(tipErrors(out.after.robot, out.after.base_in_tracker, out.validation));
  return out;
}

}  // namespace vine::experiments
