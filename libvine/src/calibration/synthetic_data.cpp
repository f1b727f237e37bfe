#include <algorithm>
#include <cmath>
#include <numeric>

#include "internal.hpp"
#include "vine/demand.hpp"
#include "vine/random.hpp"

namespace vine {

// ---- Synthetic data ----

double SyntheticRandom::uniform(double a, double b) { return a + (b - a) * unitInterval(engine_()); }

double SyntheticRandom::normal() {
  const double u1 = 1.0 - uniform(0.0, 1.0);  // (0, 1]
  const double u2 = uniform(0.0, 1.0);
  return boxMuller(u1, u2).first;  // the sine half is not used (the shipped data's draws)
}

Eigen::Vector3d SyntheticRandom::unitVector() {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(), normal(), normal());
  } while (v.norm() < 1e-9);
  return v.normalized();
}

void SyntheticDataOptions::validate(const RobotLimits& limits) const {
  if (random_samples < 0) throw InvalidInput("samples: must be >= 0");
  if (!std::isfinite(primary_pressure_kpa) || primary_pressure_kpa < 0.0) {
    throw InvalidInput("primary_pressure_kpa: must be finite and >= 0");
  }
  if (!std::isfinite(alpha) || alpha < limits.alpha_min || alpha > limits.alpha_max) {
    throw InvalidInput("alpha: must be within the robot's [alpha_min, alpha_max]");
  }
  if (!std::isfinite(noise_m) || noise_m < 0.0) throw InvalidInput("noise_m: must be finite and >= 0");
  if (outliers < 0 || outliers > random_samples) {
    throw InvalidInput("outliers: must be in [0, samples]");
  }
  if (!(outlier_min_m > 0.0) || !(outlier_max_m >= outlier_min_m) || !std::isfinite(outlier_max_m)) {
    throw InvalidInput("outlier_min_m, outlier_max_m: need 0 < min <= max");
  }
}

SyntheticData synthesizeTipSamples(const RobotParameters& truth, const RigidTransform& base_in_tracker,
                                   const SyntheticDataOptions& o) {
  o.validate(truth.limits);
  truth.validate();
  SyntheticRandom random(o.seed);
  SyntheticData data;
  const double p_max = truth.limits.max_pressure_kpa;
  auto commanded = [&] {  // like a set-point: whole Pa
    return std::round(random.uniform(0.0, p_max) * 1000.0) / 1000.0;
  };
  for (int j = 0; j < o.random_samples; ++j) {
    const double p1 = commanded(), p2 = commanded();
    data.samples.push_back({o.alpha, Pressures(p1, p2, commanded()), Eigen::Vector3d::Zero()});
  }
  if (o.primary_pressure_kpa > 0.0) {  // Sec. V-A: [P,0,0], [0,P,0], [0,0,P]
    for (int i = 0; i < kNumSpams; ++i) {
      data.samples.push_back({o.alpha, Pressures::Unit(i) * o.primary_pressure_kpa,
                              Eigen::Vector3d::Zero()});
    }
  }
  data.true_x_tracker_m = calibration_internal::predictedTrackerTips(truth, base_in_tracker, data.samples);
  for (std::size_t j = 0; j < data.samples.size(); ++j) {
    data.samples[j].x_tracker_m = data.true_x_tracker_m[j] +
        o.noise_m * Eigen::Vector3d(random.normal(), random.normal(), random.normal());
  }
  std::vector<std::size_t> order(o.random_samples);
  std::iota(order.begin(), order.end(), 0);
  for (int k = 0; k < o.outliers; ++k) {  // partial Fisher-Yates: distinct random samples
    const auto pick = k + static_cast<std::size_t>(random.uniform(0.0, static_cast<double>(o.random_samples - k)));
    std::swap(order[k], order[std::min<std::size_t>(pick, o.random_samples - 1)]);
    const std::size_t j = order[k];
    data.samples[j].x_tracker_m += random.uniform(o.outlier_min_m, o.outlier_max_m) * random.unitVector();
    data.outlier_indices.push_back(j);
  }
  std::sort(data.outlier_indices.begin(), data.outlier_indices.end());
  return data;
}

}  // namespace vine
