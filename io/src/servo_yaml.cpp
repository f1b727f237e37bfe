#include "vine/io/servo_yaml.hpp"

#include "vine/io/csv.hpp"
#include "vine/io/yaml_archive.hpp"

namespace vine::servo {

// Enumerations by name, both ways.
constexpr io::EnumName<JacobianSource> kJacobianNames[] = {{JacobianSource::kCalibrated, "calibrated"},
                                                           {JacobianSource::kModel, "model"}};
constexpr io::EnumName<RateSolver> kSolverNames[] = {{RateSolver::kBoundedLeastSquares, "bvls"},
                                                     {RateSolver::kClippedPseudoInverse, "pseudo_inverse"}};
constexpr io::EnumName<SpinEstimatorKind> kSpinNames[] = {{SpinEstimatorKind::kNone, "none"},
                                                          {SpinEstimatorKind::kEq50, "eq50"},
                                                          {SpinEstimatorKind::kModelAided, "model_aided"},
                                                          {SpinEstimatorKind::kBendChecked, "bend_checked"}};

// The servo file's description (config/servo.yaml): every key optional, angles in degrees.
template <typename Archive>
void describe(Archive& a, LawOptions& x) {
  a.field("jacobian", io::named(x.jacobian, kJacobianNames));
  a.field("solver", io::named(x.solver, kSolverNames));
  a.field("control_period_s", x.control_period_s);
  a.field("max_step_interval_s", x.max_step_interval_s);
  a.field("rate_limit_kpa_per_s", io::NoneIsInfinity{x.rate_limit_kpa_per_s});
  a.field("target_inverse_depth_per_m", x.target_inverse_depth_per_m);
}

template <typename Archive>
void describe(Archive& a, GainOptions& x) {
  a.field("kp_tuned_per_s", x.kp_tuned_per_s);
  a.field("kd_tuned", x.kd_tuned);
  a.field("conservative_factor", x.conservative_factor);
  a.field("length_aware", x.length_aware);
  a.field("max_length_scale", x.max_length_scale);
  a.field("loop_delay_s", x.loop_delay_s);
}

template <typename Archive>
void describe(Archive& a, FeatureRateOptions& x) {
  a.field("filter_time_constant_s", x.filter_time_constant_s);
  a.field("max_gap_s", x.max_gap_s);
}

template <typename Archive>
void describe(Archive& a, CalibrationOptions& x) {
  a.field("delta_kpa", x.delta_kpa);
  a.field("strokes_per_spam", x.strokes_per_spam);
  a.field("min_response_to_noise", x.min_response_to_noise);
  a.field("min_response", x.min_response);
  a.field("max_bend_deg", x.max_bend_deg);
  a.field("max_stroke_growth", x.max_stroke_growth);
  a.field("min_preload_response", x.min_preload_response);
  a.field("max_repeat_disagreement", x.max_repeat_disagreement);
  a.field("max_up_return_disagreement", x.max_up_return_disagreement);
  a.field("min_settle_wait_s", x.min_settle_wait_s);
  a.field("settle_speed_per_s", x.settle_speed_per_s);
  a.field("window_samples", x.window_samples);
  a.field("settle_timeout_s", x.settle_timeout_s);
  a.field("target_lost_timeout_s", x.target_lost_timeout_s);
  a.field("reacquire_timeout_s", x.reacquire_timeout_s);
  a.field("max_target_losses", x.max_target_losses);
  a.field("min_column_ratio", x.min_column_ratio);
  a.field("min_singular_value_ratio", x.min_singular_value_ratio);
  a.field("require_positive_span", x.require_positive_span);
  a.field("hold_growth", x.hold_growth);
  a.field("retries_at_once", x.retries_at_once);
  a.field("retry_after_growth_alpha", x.retry_after_growth_alpha);
}

template <typename Archive>
void describe(Archive& a, OnlineJacobianOptions& x) {
  a.field("enabled", x.enabled);
  a.field("forgetting", x.forgetting);
  a.field("min_excitation_kpa", x.min_excitation_kpa);
  a.field("max_anchor_age_s", x.max_anchor_age_s);
  a.field("max_step_fraction", x.max_step_fraction);
  a.field("min_singular_value_ratio", x.min_singular_value_ratio);
  a.field("initial_covariance_per_kpa2", x.initial_covariance_per_kpa2);
  a.field("max_covariance_per_kpa2", x.max_covariance_per_kpa2);
  a.field("alpha_scale", x.alpha_scale);
}

template <typename Archive>
void describe(Archive& a, SpinOptions& x) {
  a.field("estimator", io::named(x.estimator, kSpinNames));
  a.field("unobservable_cone_deg", io::Degrees{x.unobservable_cone_rad});
  a.field("imu_timeout_s", x.imu_timeout_s);
  a.field("bend_scale_forgetting", x.bend_scale_forgetting);
  a.field("max_bend_scale", x.max_bend_scale);
  a.field("bend_scale_prior_weight", x.bend_scale_prior_weight);
  a.field("bend_check_droop", x.bend_check_droop);
  a.field("max_droop_deg", io::Degrees{x.max_droop_rad});
  a.field("droop_prior_weight", x.droop_prior_weight);
}

template <typename Archive>
void describe(Archive& a, WaypointOptions& x) {
  a.field("aligned_threshold_deg", io::Degrees{x.aligned_threshold_rad});
  a.field("aligned_dwell_s", x.aligned_dwell_s);
  a.field("advance_when_aligned", x.advance_when_aligned);
}

template <typename Archive>
void describe(Archive& a, SearchOptions& x) {
  a.field("enabled", x.enabled);
  a.field("return_rate_kpa_per_s", x.return_rate_kpa_per_s);
  a.field("steady_rate_per_s", x.steady_rate_per_s);
  a.field("steady_time_s", x.steady_time_s);
}

template <typename Archive>
void describe(Archive& a, ServoOptions& o) {
  a.field("law", o.law);
  a.field("gains", o.gains);
  a.field("rate", o.rate);
  a.field("calibration", o.calibration);
  a.field("online_jacobian", o.online_jacobian);
  a.field("spin", o.spin);
  a.field("waypoints", o.waypoints);
  a.field("search", o.search);
  a.field("target_lost_timeout_s", o.target_lost_timeout_s);
  a.field("manual_timeout_s", o.manual_timeout_s);
  a.field("stop_growth_on_loss", o.stop_growth_on_loss);
  a.field("desired_feature_px", io::orWord(o.desired_feature_px, "principal_point"));
}

}  // namespace vine::servo

namespace vine::io {

servo::ServoOptions parseServoYaml(const std::string& text, const std::string& source_name,
                                   const RobotParameters& robot) {
  YamlDocument document = YamlDocument::parse(text, source_name);
  const auto options = readYaml<servo::ServoOptions>(document, Presence::kOptional);
  document.validateWithLines([&] { options.validate(robot); });
  return options;
}

servo::ServoOptions loadServoYaml(const std::string& path, const RobotParameters& robot) {
  return parseServoYaml(readTextFile(path), path, robot);
}

std::string servoYamlText(const servo::ServoOptions& options) { return yamlText(options); }

std::vector<std::string> servoYamlKeys() { return yamlKeys<servo::ServoOptions>(); }

}  // namespace vine::io
