#include "vine/servo/damped_error.hpp"

#include <cmath>

#include "vine/config_error.hpp"

namespace vine::servo {

void FeatureRateOptions::validate() const {
  if (!std::isfinite(filter_time_constant_s) || filter_time_constant_s < 0.0) {
    throw ConfigError("rate.filter_time_constant_s", "must be finite and >= 0");
  }
  if (!std::isfinite(max_gap_s) || max_gap_s <= 0.0) {
    throw ConfigError("rate.max_gap_s", "must be finite and > 0");
  }
}

FeatureRateEstimator::FeatureRateEstimator(const FeatureRateOptions& options)
    : options_(options) {
  options_.validate();
}

void FeatureRateEstimator::reset() {
  has_sample_ = false;
  has_rate_ = false;
  rate_.setZero();
}

bool FeatureRateEstimator::update(std::int64_t frame_utime_us, const Eigen::Vector2d& s) {
  if (has_sample_ && frame_utime_us <= last_utime_us_) return false;
  const double dt_s = has_sample_ ? 1e-6 * static_cast<double>(frame_utime_us - last_utime_us_)
                                  : 0.0;
  if (has_sample_ && dt_s > options_.max_gap_s) reset();
  if (has_sample_) {
    const Eigen::Vector2d raw = (s - last_s_) / dt_s;
    const double T = options_.filter_time_constant_s;
    const double a = (!has_rate_ || T == 0.0) ? 1.0 : -std::expm1(-dt_s / T);
    rate_ += a * (raw - rate_);
    has_rate_ = true;
  }
  has_sample_ = true;
  last_utime_us_ = frame_utime_us;
  last_s_ = s;
  return true;
}

Eigen::Vector2d dampedError(const Eigen::Vector2d& s_desired, const Eigen::Vector2d& s,
                            const Eigen::Vector2d& s_dot, const Gains& gains) {
  return gains.kp_per_s * (s_desired - s) - gains.kd * s_dot;
}

}  // namespace vine::servo
