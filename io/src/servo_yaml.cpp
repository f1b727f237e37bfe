#include "vine/io/servo_yaml.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/strict_yaml.hpp"

namespace vine::io {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Enumerations by name, both ways.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};
constexpr EnumName<servo::JacobianSource> kJacobianNames[] = {
    {servo::JacobianSource::kCalibrated, "calibrated"}, {servo::JacobianSource::kModel, "model"}};
constexpr EnumName<servo::RateSolver> kSolverNames[] = {
    {servo::RateSolver::kBoundedLeastSquares, "bvls"},
    {servo::RateSolver::kClippedPseudoInverse, "pseudo_inverse"}};
constexpr EnumName<servo::SpinEstimatorKind> kSpinNames[] = {
    {servo::SpinEstimatorKind::kNone, "none"},
    {servo::SpinEstimatorKind::kEq50, "eq50"},
    {servo::SpinEstimatorKind::kModelAided, "model_aided"},
    {servo::SpinEstimatorKind::kBendChecked, "bend_checked"}};

template <typename E, std::size_t N>
void readEnum(StrictYamlMap& map, const std::string& key, const EnumName<E> (&names)[N], E& value) {
  if (!map.has(key)) return;
  const std::string text = map.string(key);
  std::string allowed;
  for (const EnumName<E>& entry : names) {
    if (text == entry.name) {
      value = entry.value;
      return;
    }
    allowed += std::string(allowed.empty() ? "" : ", ") + entry.name;
  }
  map.fail(map.node()[key], map.qualified(key) + ": '" + text + "' is not one of " + allowed);
}

template <typename E, std::size_t N>
const char* enumName(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& entry : names) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

void readDegrees(StrictYamlMap& map, const std::string& key, double& value_rad) {
  if (map.has(key)) value_rad = map.number(key) * kDegToRad;
}

// A rate limit in kPa/s, or "none" (no limit).
void readRateLimit(StrictYamlMap& map, const std::string& key, double& value) {
  if (!map.has(key)) return;
  const YAML::Node node = map.node()[key];
  if (node.IsScalar() && node.Scalar() == "none") {
    map.child(key);
    value = std::numeric_limits<double>::infinity();
  } else {
    value = map.number(key);
  }
}

template <typename ReadGroup>
void readGroup(StrictYamlMap& top, const std::string& key, ReadGroup read) {
  if (!top.has(key)) return;
  StrictYamlMap group = top.map(key);
  read(group);
  group.rejectUnknownKeys();
}

servo::ServoOptions readOptions(YamlDocument& document) {
  servo::ServoOptions o;
  StrictYamlMap top = StrictYamlMap::root(document);
  readGroup(top, "law", [&](StrictYamlMap& m) {
    readEnum(m, "jacobian", kJacobianNames, o.law.jacobian);
    readEnum(m, "solver", kSolverNames, o.law.solver);
    m.read("control_period_s", o.law.control_period_s);
    m.read("max_step_interval_s", o.law.max_step_interval_s);
    readRateLimit(m, "rate_limit_kpa_per_s", o.law.rate_limit_kpa_per_s);
    m.read("target_inverse_depth_per_m", o.law.target_inverse_depth_per_m);
  });
  readGroup(top, "gains", [&](StrictYamlMap& m) {
    m.read("kp_tuned_per_s", o.gains.kp_tuned_per_s);
    m.read("kd_tuned", o.gains.kd_tuned);
    m.read("conservative_factor", o.gains.conservative_factor);
    m.read("length_aware", o.gains.length_aware);
    m.read("max_length_scale", o.gains.max_length_scale);
    m.read("loop_delay_s", o.gains.loop_delay_s);
  });
  readGroup(top, "rate", [&](StrictYamlMap& m) {
    m.read("filter_time_constant_s", o.rate.filter_time_constant_s);
    m.read("max_gap_s", o.rate.max_gap_s);
  });
  readGroup(top, "calibration", [&](StrictYamlMap& m) {
    servo::CalibrationOptions& c = o.calibration;
    m.read("delta_kpa", c.delta_kpa);
    m.read("strokes_per_spam", c.strokes_per_spam);
    m.read("min_response_to_noise", c.min_response_to_noise);
    m.read("min_response", c.min_response);
    m.read("max_bend_deg", c.max_bend_deg);
    m.read("max_stroke_growth", c.max_stroke_growth);
    m.read("min_preload_response", c.min_preload_response);
    m.read("max_repeat_disagreement", c.max_repeat_disagreement);
    m.read("max_up_return_disagreement", c.max_up_return_disagreement);
    m.read("min_settle_wait_s", c.min_settle_wait_s);
    m.read("settle_speed_per_s", c.settle_speed_per_s);
    m.read("window_samples", c.window_samples);
    m.read("settle_timeout_s", c.settle_timeout_s);
    m.read("target_lost_timeout_s", c.target_lost_timeout_s);
    m.read("min_column_ratio", c.min_column_ratio);
    m.read("min_singular_value_ratio", c.min_singular_value_ratio);
    m.read("require_positive_span", c.require_positive_span);
    m.read("hold_growth", c.hold_growth);
    m.read("retry_after_growth_alpha", c.retry_after_growth_alpha);
  });
  readGroup(top, "online_jacobian", [&](StrictYamlMap& m) {
    servo::OnlineJacobianOptions& j = o.online_jacobian;
    m.read("enabled", j.enabled);
    m.read("forgetting", j.forgetting);
    m.read("min_excitation_kpa", j.min_excitation_kpa);
    m.read("max_anchor_age_s", j.max_anchor_age_s);
    m.read("max_step_fraction", j.max_step_fraction);
    m.read("min_singular_value_ratio", j.min_singular_value_ratio);
    m.read("initial_covariance_per_kpa2", j.initial_covariance_per_kpa2);
    m.read("max_covariance_per_kpa2", j.max_covariance_per_kpa2);
    m.read("alpha_scale", j.alpha_scale);
  });
  readGroup(top, "spin", [&](StrictYamlMap& m) {
    readEnum(m, "estimator", kSpinNames, o.spin.estimator);
    readDegrees(m, "unobservable_cone_deg", o.spin.unobservable_cone_rad);
    m.read("imu_timeout_s", o.spin.imu_timeout_s);
    m.read("bend_scale_forgetting", o.spin.bend_scale_forgetting);
    m.read("max_bend_scale", o.spin.max_bend_scale);
    m.read("bend_scale_prior_weight", o.spin.bend_scale_prior_weight);
  });
  readGroup(top, "waypoints", [&](StrictYamlMap& m) {
    readDegrees(m, "aligned_threshold_deg", o.waypoints.aligned_threshold_rad);
    m.read("aligned_dwell_s", o.waypoints.aligned_dwell_s);
    m.read("advance_when_aligned", o.waypoints.advance_when_aligned);
  });
  readGroup(top, "search", [&](StrictYamlMap& m) {
    m.read("enabled", o.search.enabled);
    m.read("return_rate_kpa_per_s", o.search.return_rate_kpa_per_s);
    m.read("steady_rate_per_s", o.search.steady_rate_per_s);
    m.read("steady_time_s", o.search.steady_time_s);
  });
  top.read("target_lost_timeout_s", o.target_lost_timeout_s);
  top.read("manual_timeout_s", o.manual_timeout_s);
  top.read("stop_growth_on_loss", o.stop_growth_on_loss);
  if (top.has("desired_feature_px")) {
    const YAML::Node node = top.node()["desired_feature_px"];
    if (node.IsScalar() && node.Scalar() == "principal_point") {
      top.child("desired_feature_px");
    } else {
      const std::vector<double> uv = top.numbers("desired_feature_px", 2);
      o.desired_feature_px = Eigen::Vector2d(uv[0], uv[1]);
    }
  }
  top.rejectUnknownKeys();
  return o;
}

// "key: value\n" at an indent, numbers with round-trip precision.
void line(std::string& out, const char* key, double value) {
  out += "  ";
  out += key;
  out += ": ";
  if (std::isinf(value)) {
    out += "none";
  } else {
    appendNumber(out, value);
  }
  out += '\n';
}
void line(std::string& out, const char* key, const char* value) {
  out += std::string("  ") + key + ": " + value + '\n';
}
void line(std::string& out, const char* key, bool value) {
  line(out, key, value ? "true" : "false");
}
void line(std::string& out, const char* key, int value) {
  out += std::string("  ") + key + ": " + std::to_string(value) + '\n';
}

}  // namespace

servo::ServoOptions parseServoYaml(const std::string& text, const std::string& source_name,
                                   const RobotParameters& robot) {
  YamlDocument document = YamlDocument::parse(text, source_name);
  const servo::ServoOptions options = readOptions(document);
  try {
    options.validate(robot);
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return options;
}

servo::ServoOptions loadServoYaml(const std::string& path, const RobotParameters& robot) {
  return parseServoYaml(readTextFile(path), path, robot);
}

std::string servoYamlText(const servo::ServoOptions& o) {
  constexpr double kRadToDeg = 1.0 / kDegToRad;
  std::string out = "law:\n";
  line(out, "jacobian", enumName(kJacobianNames, o.law.jacobian));
  line(out, "solver", enumName(kSolverNames, o.law.solver));
  line(out, "control_period_s", o.law.control_period_s);
  line(out, "max_step_interval_s", o.law.max_step_interval_s);
  line(out, "rate_limit_kpa_per_s", o.law.rate_limit_kpa_per_s);
  line(out, "target_inverse_depth_per_m", o.law.target_inverse_depth_per_m);
  out += "gains:\n";
  line(out, "kp_tuned_per_s", o.gains.kp_tuned_per_s);
  line(out, "kd_tuned", o.gains.kd_tuned);
  line(out, "conservative_factor", o.gains.conservative_factor);
  line(out, "length_aware", o.gains.length_aware);
  line(out, "max_length_scale", o.gains.max_length_scale);
  line(out, "loop_delay_s", o.gains.loop_delay_s);
  out += "rate:\n";
  line(out, "filter_time_constant_s", o.rate.filter_time_constant_s);
  line(out, "max_gap_s", o.rate.max_gap_s);
  const servo::CalibrationOptions& c = o.calibration;
  out += "calibration:\n";
  line(out, "delta_kpa", c.delta_kpa);
  line(out, "strokes_per_spam", c.strokes_per_spam);
  line(out, "min_response_to_noise", c.min_response_to_noise);
  line(out, "min_response", c.min_response);
  line(out, "max_bend_deg", c.max_bend_deg);
  line(out, "max_stroke_growth", c.max_stroke_growth);
  line(out, "min_preload_response", c.min_preload_response);
  line(out, "max_repeat_disagreement", c.max_repeat_disagreement);
  line(out, "max_up_return_disagreement", c.max_up_return_disagreement);
  line(out, "min_settle_wait_s", c.min_settle_wait_s);
  line(out, "settle_speed_per_s", c.settle_speed_per_s);
  line(out, "window_samples", c.window_samples);
  line(out, "settle_timeout_s", c.settle_timeout_s);
  line(out, "target_lost_timeout_s", c.target_lost_timeout_s);
  line(out, "min_column_ratio", c.min_column_ratio);
  line(out, "min_singular_value_ratio", c.min_singular_value_ratio);
  line(out, "require_positive_span", c.require_positive_span);
  line(out, "hold_growth", c.hold_growth);
  line(out, "retry_after_growth_alpha", c.retry_after_growth_alpha);
  const servo::OnlineJacobianOptions& j = o.online_jacobian;
  out += "online_jacobian:\n";
  line(out, "enabled", j.enabled);
  line(out, "forgetting", j.forgetting);
  line(out, "min_excitation_kpa", j.min_excitation_kpa);
  line(out, "max_anchor_age_s", j.max_anchor_age_s);
  line(out, "max_step_fraction", j.max_step_fraction);
  line(out, "min_singular_value_ratio", j.min_singular_value_ratio);
  line(out, "initial_covariance_per_kpa2", j.initial_covariance_per_kpa2);
  line(out, "max_covariance_per_kpa2", j.max_covariance_per_kpa2);
  line(out, "alpha_scale", j.alpha_scale);
  out += "spin:\n";
  line(out, "estimator", enumName(kSpinNames, o.spin.estimator));
  line(out, "unobservable_cone_deg", o.spin.unobservable_cone_rad * kRadToDeg);
  line(out, "imu_timeout_s", o.spin.imu_timeout_s);
  line(out, "bend_scale_forgetting", o.spin.bend_scale_forgetting);
  line(out, "max_bend_scale", o.spin.max_bend_scale);
  line(out, "bend_scale_prior_weight", o.spin.bend_scale_prior_weight);
  out += "waypoints:\n";
  line(out, "aligned_threshold_deg", o.waypoints.aligned_threshold_rad * kRadToDeg);
  line(out, "aligned_dwell_s", o.waypoints.aligned_dwell_s);
  line(out, "advance_when_aligned", o.waypoints.advance_when_aligned);
  out += "search:\n";
  line(out, "enabled", o.search.enabled);
  line(out, "return_rate_kpa_per_s", o.search.return_rate_kpa_per_s);
  line(out, "steady_rate_per_s", o.search.steady_rate_per_s);
  line(out, "steady_time_s", o.search.steady_time_s);
  out += "target_lost_timeout_s: ";
  appendNumber(out, o.target_lost_timeout_s);
  out += "\nmanual_timeout_s: ";
  appendNumber(out, o.manual_timeout_s);
  out += o.stop_growth_on_loss ? "\nstop_growth_on_loss: true" : "\nstop_growth_on_loss: false";
  out += "\ndesired_feature_px: ";
  if (o.desired_feature_px) {
    out += "[";
    appendNumber(out, o.desired_feature_px->x());
    out += ", ";
    appendNumber(out, o.desired_feature_px->y());
    out += "]\n";
  } else {
    out += "principal_point\n";
  }
  return out;
}

}  // namespace vine::io
