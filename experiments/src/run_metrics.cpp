#include "vine/experiments/run_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "vine/angles.hpp"
#include "vine/bus/servo_states.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/experiments/closed_loop.hpp"

namespace vine::experiments {
namespace {

namespace ch = bus::channels;
using Status = vine_lcm::servo_status_t;

double wrappedRad(double angle_rad) { return std::remainder(angle_rad, 2.0 * kPi); }

struct RmsAccumulator {
  void add(double x) {
    sum_sq += x * x;
    ++n;
  }
  double rmsDeg() const { return n > 0 ? std::sqrt(sum_sq / n) : std::numeric_limits<double>::quiet_NaN(); }
  double sum_sq = 0.0;
  int n = 0;
};

struct Accumulator {
  explicit Accumulator(const sim::Scenario& s) : scenario(s) {
    metrics.tracked_frames.assign(s.targets.size(), 0);
    metrics.false_lock_frames.assign(s.targets.size(), 0);
  }

  void truth(const vine_lcm::sim_truth_t& m) {
    last_truth_beta_rad = m.beta_rad;
    tip_Base = Eigen::Vector3d(m.tip_position_m[0], m.tip_position_m[1], m.tip_position_m[2]);
    has_truth = true;
    truth_target = m.target_index;
    truth_off_axis_deg = m.target_off_axis_deg;
    if (reached.empty()) reached.assign(scenario.targets.size(), false);
    for (std::size_t k = 0; k < reached.size(); ++k) {
      reached[k] = reached[k] || (tip_Base - scenario.targets[k].position_m).norm() <= scenario.targets[k].reach_radius_m;
    }
  }

  bool allReached() const {
    return !reached.empty() && std::all_of(reached.begin(), reached.end(), [](bool r) { return r; });
  }

  void calibration(const vine_lcm::jacobian_calibration_t& m) {
    metrics.calibration_status = m.status;
    if (m.ok && has_truth) {
      calibrated = true;
      truth_beta_at_calibration_rad = last_truth_beta_rad;
    }
  }

  void status(const Status& m) {
    if (m.state == Status::STATE_CALIBRATING) return;
    const bool lost = last_state == Status::STATE_TARGET_LOST || last_state == Status::STATE_SEARCHING;
    if (!metrics.final_servo_state.empty() && lost) {
      metrics.target_lost_s += (m.utime - last_status_us) * 1e-6;
    }
    metrics.final_servo_state = bus::servoStatusStateName(m.state);
    last_state = m.state;
    last_status_us = m.utime;
    if (!calibrated || allReached()) return;
    // Every estimator on the steps the one in use is measured on (the same samples).
    if (last_estimates && last_estimates->utime == m.utime) {
      for (int k = 0; k < servo::SpinEstimators::kCount; ++k) estimator_beta[k].add(betaErrorDeg(last_estimates->beta_rad[k]));
    }
    if (m.beta_estimator == 0) return;
    const double error_deg = betaErrorDeg(m.beta_rad);
    beta_sum_sq += error_deg * error_deg;
    metrics.beta_max_error_deg = metrics.beta_samples == 0 ? error_deg : std::max(metrics.beta_max_error_deg, error_deg);
    ++metrics.beta_samples;
  }

  /// |beta - the true spin since the calibration| [deg] (beta = 0 there by definition).
  double betaErrorDeg(double beta_rad) const {
    return std::abs(wrappedRad(beta_rad - (last_truth_beta_rad - truth_beta_at_calibration_rad))) * kDegPerRad;
  }

  /// One trace row per valid feature of a scenario target (StepMetrics' input).
  void feature(const vine_lcm::image_feature_t& m) {
    if (!m.valid || !has_truth || m.target_id < 0 || m.target_id >= static_cast<int>(scenario.targets.size())) return;
    const Eigen::Vector2d s(m.normalised_xy[0], m.normalised_xy[1]);
    const double off_axis_deg = std::atan(s.norm()) * kDegPerRad;
    ++metrics.tracked_frames[m.target_id];
    if (truth_target == m.target_id && std::abs(off_axis_deg - truth_off_axis_deg) > kFalseLockDeg) {
      ++metrics.false_lock_frames[m.target_id];
    }
    trace.t_s.push_back(m.frame_utime * 1e-6);
    trace.designated.push_back(m.target_id);
    trace.error_s.push_back(s);
    trace.error_deg.push_back(off_axis_deg);
    trace.distance_m.push_back((tip_Base - scenario.targets[m.target_id].position_m).norm());
  }

  void add(const nodes::RecordedMessage& r) {
    const std::uint8_t* data = r.bytes.data();
    const std::size_t size = r.bytes.size();
    if (r.channel == ch::kSimTruth) {
      if (auto m = bus::decodeChecked<vine_lcm::sim_truth_t>(data, size, counters)) truth(*m);
    } else if (r.channel == ch::kServoStatus) {
      if (auto m = bus::decodeChecked<Status>(data, size, counters)) status(*m);
    } else if (r.channel == ch::kJacobianCalibration) {
      if (auto m = bus::decodeChecked<vine_lcm::jacobian_calibration_t>(data, size, counters)) calibration(*m);
    } else if (r.channel == ch::kSpinEstimates) {
      last_estimates = bus::decodeChecked<vine_lcm::spin_estimates_t>(data, size, counters);
    } else if (r.channel == ch::kFeature) {
      if (auto m = bus::decodeChecked<vine_lcm::image_feature_t>(data, size, counters)) feature(*m);
    }
  }

  /// StepMetrics of each target's own rows (it takes the last target engaged: the only one).
  void finish() {
    if (metrics.beta_samples > 0) metrics.beta_rms_error_deg = std::sqrt(beta_sum_sq / metrics.beta_samples);
    for (int k = 0; k < servo::SpinEstimators::kCount; ++k) metrics.beta_rms_error_deg_by_estimator[k] = estimator_beta[k].rmsDeg();
    for (std::size_t k = 0; k < scenario.targets.size(); ++k) {
      ClosedLoopTrace rows;
      for (std::size_t i = 0; i < trace.t_s.size(); ++i) {
        if (trace.designated[i] != static_cast<int>(k)) continue;
        rows.t_s.push_back(trace.t_s[i]);
        rows.designated.push_back(trace.designated[i]);
        rows.error_s.push_back(trace.error_s[i]);
        rows.error_deg.push_back(trace.error_deg[i]);
        rows.distance_m.push_back(trace.distance_m[i]);
      }
      metrics.overshoot_percent.push_back(rows.t_s.empty() ? std::numeric_limits<double>::quiet_NaN()
                                                           : stepMetrics(rows).overshoot_percent);
    }
  }

  const sim::Scenario& scenario;
  LoopMetrics metrics;
  bus::ChannelCounters counters;
  ClosedLoopTrace trace;
  Eigen::Vector3d tip_Base = Eigen::Vector3d::Zero();
  std::vector<bool> reached;  // per target, by the truth
  bool has_truth = false, calibrated = false;
  int truth_target = -1;
  double truth_off_axis_deg = 0.0;
  double last_truth_beta_rad = 0.0, truth_beta_at_calibration_rad = 0.0, beta_sum_sq = 0.0;
  std::optional<vine_lcm::spin_estimates_t> last_estimates;
  std::array<RmsAccumulator, servo::SpinEstimators::kCount> estimator_beta;
  int last_state = -1;
  std::int64_t last_status_us = 0;
};

}  // namespace

LoopMetrics loopMetrics(const std::vector<nodes::RecordedMessage>& messages, const sim::Scenario& scenario) {
  Accumulator accumulator(scenario);
  for (const nodes::RecordedMessage& m : messages) accumulator.add(m);
  accumulator.finish();
  return accumulator.metrics;
}

}  // namespace vine::experiments
