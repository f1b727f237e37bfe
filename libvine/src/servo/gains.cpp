#include "vine/servo/gains.hpp"

#include <algorithm>
#include <cmath>

#include "vine/config_error.hpp"

namespace vine::servo {

void GainOptions::validate() const {
  if (!std::isfinite(kp_tuned_per_s) || kp_tuned_per_s <= 0.0) {
    throw ConfigError("gains.kp_tuned_per_s", "must be finite and > 0");
  }
  if (!std::isfinite(kd_tuned) || kd_tuned < 0.0) {
    throw ConfigError("gains.kd_tuned", "must be finite and >= 0 (damping opposes motion)");
  }
  if (!std::isfinite(conservative_factor) || conservative_factor <= 0.0 ||
      conservative_factor > 1.0) {
    throw ConfigError("gains.conservative_factor", "must be in (0, 1]");
  }
  if (!std::isfinite(max_length_scale) || max_length_scale < 1.0) {
    throw ConfigError("gains.max_length_scale", "must be finite and >= 1");
  }
  if (!std::isfinite(loop_delay_s) || loop_delay_s < 0.0 || loop_delay_s > 1.0) {
    throw ConfigError("gains.loop_delay_s", "must be in [0, 1] s");
  }
}

Gains conservativeGains(const GainOptions& options) {
  return {options.conservative_factor * options.kp_tuned_per_s,
          options.conservative_factor * options.kd_tuned};
}

double lengthGainScale(const GainOptions& options, double alpha_ref,
                       std::optional<double> alpha) {
  if (!options.length_aware || !alpha || !(*alpha > 0.0)) return 1.0;
  VINE_DEMAND(alpha_ref > 0.0);
  return std::clamp(alpha_ref / *alpha, 1.0 / options.max_length_scale,
                    options.max_length_scale);
}

Gains scheduledGains(const GainOptions& options, double alpha_ref, std::optional<double> alpha) {
  const Gains base = conservativeGains(options);
  const double scale = lengthGainScale(options, alpha_ref, alpha);
  return {scale * base.kp_per_s, scale * base.kd};
}

}  // namespace vine::servo
