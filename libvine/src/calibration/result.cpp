#include "internal.hpp"

#include <algorithm>
#include <cmath>

#include "vine/kinematics.hpp"
#include "vine/number_text.hpp"

namespace vine::calibration_internal {
namespace {

constexpr double kMedianNormOfUnitGaussian = 1.5382;  // median of |n|, n ~ N(0, I_3)

double meanOf(const std::vector<double>& values, const std::vector<std::size_t>& indices) {
  double sum = 0.0;
  for (std::size_t j : indices) sum += values[j];
  return indices.empty() ? 0.0 : sum / static_cast<double>(indices.size());
}

}  // namespace

std::vector<std::string> limitWarnings(const RobotLimits& limits,
                                       const std::vector<TipSample>& samples) {
  const std::size_t outside = std::count_if(samples.begin(), samples.end(), [&](const TipSample& s) {
    return s.alpha < limits.alpha_min || s.alpha > limits.alpha_max ||
           s.pressures_kpa.maxCoeff() > limits.max_pressure_kpa;
  });
  if (outside == 0) return {};
  return {std::to_string(outside) + " samples lie outside the robot's limits (alpha in [" +
          formatNumber(limits.alpha_min) + ", " + formatNumber(limits.alpha_max) +
          "], p <= " + formatNumber(limits.max_pressure_kpa) + " kPa); they were fitted anyway"};
}

std::vector<Eigen::Vector3d> predictedTrackerTips(const RobotParameters& robot,
                                                  const RigidTransform& base_in_tracker,
                                                  const std::vector<TipSample>& samples) {
  const KinematicsModel model(robot);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(samples.size());
  for (const TipSample& s : samples) {
    tips.push_back(base_in_tracker.trackerFromBase(model.tipPose(s.alpha, s.pressures_kpa).p_BaseTip_Base));
  }
  return tips;
}

void summariseErrors(CalibrationResult& r, const std::vector<TipSample>& samples) {
  r.predicted_x_tracker_m = predictedTrackerTips(r.robot, r.base_in_tracker, samples);
  for (std::size_t j = 0; j < samples.size(); ++j) {
    r.errors_m.push_back((r.predicted_x_tracker_m[j] - samples[j].x_tracker_m).norm());
  }
  std::vector<double> fit_errors;
  for (std::size_t j : r.fit_indices) fit_errors.push_back(r.errors_m[j]);
  std::sort(fit_errors.begin(), fit_errors.end());
  const std::size_t n = fit_errors.size();
  r.mean_error_m = meanOf(r.errors_m, r.fit_indices);
  r.median_error_m = n % 2 ? fit_errors[n / 2] : 0.5 * (fit_errors[n / 2 - 1] + fit_errors[n / 2]);
  r.max_error_m = fit_errors.back();
  r.noise_estimate_m = r.median_error_m / kMedianNormOfUnitGaussian;
  if (!r.holdout_indices.empty()) r.holdout_mean_error_m = meanOf(r.errors_m, r.holdout_indices);
}

void fillEstimates(CalibrationResult& r, const CalibrationProblem& p, const std::vector<int>& free,
                   const std::vector<HeldSlot>& held,
                   const std::optional<SlotVector<double>>& variances,
                   const std::array<bool, slot::kCount>& unreliable) {
  const SlotVector<double> v = physicalFromInternal(p.q.data(), p.scales);
  auto stdOf = [&](int k) -> std::optional<double> {
    if (!variances || unreliable[k]) return std::nullopt;
    return std::sqrt(std::max(0.0, (*variances)[k]));
  };
  for (int k : free) {
    if (k < slot::kRobotEnd) r.parameters.push_back({kSlotNames[k], v[k], stdOf(k)});
  }
  for (int a = 0; a < 3; ++a) {
    if (std::find(free.begin(), free.end(), slot::kRotation + a) == free.end()) continue;
    r.rotation_std_rad[a] = stdOf(slot::kRotation + a);
    r.translation_std_m[a] = stdOf(slot::kTranslation + a);
  }
  r.fixed.push_back({"backbone.diameter_m", r.robot.backbone.diameter_m,
                     "measured geometry: c = D / 2 is not fitted"});
  bool base_listed = false;
  for (const HeldSlot& h : held) {
    if (h.slot < slot::kRobotEnd) {
      r.fixed.push_back({kSlotNames[h.slot], v[h.slot], h.reason});
    } else if (!base_listed) {
      r.fixed.push_back({"base_in_tracker", 0.0, h.reason + " (identity)"});
      base_listed = true;
    }
  }
}

void addDiagnostics(CalibrationResult& r, const Identifiability& id, const std::vector<int>& at_bound,
                    bool covariance_ok, const CalibrationOptions& o) {
  for (std::size_t k = 0; k < id.null_directions.size(); ++k) {
    r.warnings.push_back(describeDirection(id.null_directions[k], id.relative_singular_values[k]));
  }
  for (int k : at_bound) {
    r.warnings.push_back(kSlotNames[k] + " ended at its bound: the data pull it outside the "
                         "physical range; it gets no std dev");
  }
  if (!covariance_ok) r.warnings.push_back("the covariance could not be computed: no std devs");
  if (o.noise_m && (r.noise_estimate_m > 2.0 * *o.noise_m || r.noise_estimate_m < 0.5 * *o.noise_m)) {
    r.warnings.push_back("the noise estimated from the median error, " +
                         formatNumber(r.noise_estimate_m) + " m, is far from the given noise " +
                         formatNumber(*o.noise_m) +
                         " m: model mismatch or a wrong noise; std devs assume the given noise");
  }
  for (const ParameterEstimate& e : r.parameters) {
    if (e.std_dev && e.name.find("angle") == std::string::npos && *e.std_dev > 0.5 * std::abs(e.value)) {
      r.warnings.push_back(e.name + " is poorly determined (std dev above half its value)");
    }
  }
}

}  // namespace vine::calibration_internal
