#include "vine/servo/jacobian_calibration.hpp"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

#include "vine/config_error.hpp"
#include "vine/servo/bounded_least_squares.hpp"

namespace vine::servo {
namespace {

constexpr double kMinNullComponentRatio = 0.1;  // positive span with some margin
constexpr double kRadToDeg = 57.29577951308232;
// The first stroke aims at this many times the needed response (the model's far-target
// prediction ignores parallax and the play; the measurement then corrects it).
constexpr double kFirstStrokeMargin = 2.0;
// A too small stroke grows to this many times what would just pass.
constexpr double kStrokeGrowthMargin = 1.5;
// A bend bound inside the play doubles at most this many times (16 x the model's level).
constexpr int kMaxBendBoundDoublings = 4;
constexpr int kBendBisections = 40;

void requirePositive(double value, const char* key) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw ConfigError(key, "must be finite and > 0");
  }
}

void requireFinite(double value, const std::string& key) {
  if (!std::isfinite(value)) throw ConfigError(key, "must be finite");
}

// sigma_2 / sigma_1 of a 2x3 matrix from the eigenvalues of A A^T.
double singularValueRatio(const ImageJacobian& J) {
  const Eigen::Matrix2d G = J * J.transpose();
  const double half_trace = 0.5 * G.trace();
  const double det = G.determinant();
  const double root = std::sqrt(std::max(half_trace * half_trace - det, 0.0));
  const double largest = half_trace + root, smallest = std::max(half_trace - root, 0.0);
  return largest > 0.0 ? std::sqrt(smallest / largest) : 0.0;
}

// s(t) = mean + slope (t - t_mean) by least squares per coordinate, with the scatter about it.
struct LineFit {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d slope_per_s = Eigen::Vector2d::Zero();
  double residual_sum_squares = 0.0;
  bool valid = false;  // false if all frames share one timestamp
};

LineFit fitLine(const std::int64_t* utime_us, const Eigen::Vector2d* s, int n) {
  auto seconds = [&](int k) { return 1e-6 * static_cast<double>(utime_us[k] - utime_us[0]); };
  LineFit fit;
  double t_mean = 0.0;
  for (int k = 0; k < n; ++k) {
    t_mean += seconds(k);
    fit.mean += s[k];
  }
  t_mean /= n;
  fit.mean /= n;
  double stt = 0.0;
  Eigen::Vector2d sts = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    stt += (seconds(k) - t_mean) * (seconds(k) - t_mean);
    sts += (seconds(k) - t_mean) * (s[k] - fit.mean);
  }
  fit.valid = stt > 0.0;
  if (!fit.valid) return fit;
  fit.slope_per_s = sts / stt;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d residual = s[k] - fit.mean - fit.slope_per_s * (seconds(k) - t_mean);
    fit.residual_sum_squares += residual.squaredNorm();
  }
  return fit;
}

bool positivelySpans(const ImageJacobian& J) {
  if (numericalRank(J) < 2) return false;
  Eigen::Vector3d n = nullDirection(J);
  if (n.sum() < 0.0) n = -n;
  return n.minCoeff() >= kMinNullComponentRatio * n.maxCoeff();
}

// The model's total bend theta [rad] with sPAM `spam` alone at `pressure_kpa`.
double bendRad(const KinematicsModel& model, double alpha, int spam, double pressure_kpa) {
  Pressures p = Pressures::Zero();
  p[spam] = pressure_kpa;
  const double cos_theta = model.tipPose(alpha, p).R_BaseTip(2, 2);
  return std::acos(std::clamp(cos_theta, -1.0, 1.0));
}

}  // namespace

void CalibrationOptions::validate(double max_pressure_kpa) const {
  requirePositive(delta_kpa, "calibration.delta_kpa");
  if (2.0 * delta_kpa > max_pressure_kpa) {
    throw ConfigError("calibration.delta_kpa", "the stroke top 2 x delta_kpa must be <= the robot's limits.max_pressure_kpa");
  }
  if (strokes_per_spam < 1 || strokes_per_spam > kMaxStrokesPerSpam) {
    throw ConfigError("calibration.strokes_per_spam", "must be in [1, 16]");
  }
  requirePositive(min_response_to_noise, "calibration.min_response_to_noise");
  requirePositive(min_response, "calibration.min_response");
  if (!std::isfinite(max_bend_deg) || max_bend_deg <= 0.0 || max_bend_deg > 90.0) {
    throw ConfigError("calibration.max_bend_deg", "must be in (0, 90]");
  }
  if (!std::isfinite(max_stroke_growth) || max_stroke_growth <= 1.0) {
    throw ConfigError("calibration.max_stroke_growth", "must be finite and > 1");
  }
  if (!std::isfinite(min_preload_response) || min_preload_response < 0.0 || min_preload_response >= 1.0) {
    throw ConfigError("calibration.min_preload_response", "must be in [0, 1)");
  }
  requirePositive(max_repeat_disagreement, "calibration.max_repeat_disagreement");
  requirePositive(max_up_return_disagreement, "calibration.max_up_return_disagreement");
  if (!std::isfinite(min_settle_wait_s) || min_settle_wait_s < 0.0) {
    throw ConfigError("calibration.min_settle_wait_s", "must be finite and >= 0");
  }
  requirePositive(settle_speed_per_s, "calibration.settle_speed_per_s");
  if (window_samples < 3 || window_samples > kMaxWindowSamples) {
    throw ConfigError("calibration.window_samples", "must be in [3, 64]");
  }
  requirePositive(settle_timeout_s, "calibration.settle_timeout_s");
  requirePositive(target_lost_timeout_s, "calibration.target_lost_timeout_s");
  requirePositive(reacquire_timeout_s, "calibration.reacquire_timeout_s");
  if (max_target_losses < 0 || max_target_losses > 100) {
    throw ConfigError("calibration.max_target_losses", "must be in [0, 100]");
  }
  if (!std::isfinite(min_column_ratio) || min_column_ratio < 0.0 || min_column_ratio > 1.0) {
    throw ConfigError("calibration.min_column_ratio", "must be in [0, 1]");
  }
  if (!std::isfinite(min_singular_value_ratio) || min_singular_value_ratio <= 0.0 ||
      min_singular_value_ratio > 1.0) {
    throw ConfigError("calibration.min_singular_value_ratio", "must be in (0, 1]");
  }
  if (retries_at_once < 0 || retries_at_once > 10) {
    throw ConfigError("calibration.retries_at_once", "must be in [0, 10]");
  }
  if (!std::isfinite(retry_after_growth_alpha) || retry_after_growth_alpha < 0.0) {
    throw ConfigError("calibration.retry_after_growth_alpha", "must be finite and >= 0 (0: no retry)");
  }
}

StrokePlan pressureLimitedPlan(double max_pressure_kpa) {
  StrokePlan plan;
  plan.max_level_kpa.fill(max_pressure_kpa);
  return plan;
}

StrokePlan planStrokes(const KinematicsModel& model, double alpha, const CalibrationOptions& options,
                       double max_pressure_kpa) {
  StrokePlan plan = pressureLimitedPlan(max_pressure_kpa);
  ImageJacobianPoint straight;
  straight.alpha = alpha;
  const ImageJacobian J_model = modelImageJacobian(model, straight);
  const double max_bend_rad = options.max_bend_deg / kRadToDeg;
  for (int i = 0; i < kNumSpams; ++i) {
    plan.response_per_kpa[i] = J_model.col(i).norm();
    if (bendRad(model, alpha, i, max_pressure_kpa) <= max_bend_rad) continue;
    double low = 0.0, high = max_pressure_kpa;  // bend(low) <= limit < bend(high)
    for (int k = 0; k < kBendBisections; ++k) {
      const double middle = 0.5 * (low + high);
      (bendRad(model, alpha, i, middle) <= max_bend_rad ? low : high) = middle;
    }
    plan.max_level_kpa[i] = low;
    plan.bend_limited[i] = true;
  }
  return plan;
}

const char* calibrationFailureText(CalibrationFailure failure) {
  switch (failure) {
    case CalibrationFailure::kNone: return "ok";
    case CalibrationFailure::kTargetLost: return "the target was lost during calibration";
    case CalibrationFailure::kDidNotSettle:
      return "the feature did not settle within calibration.settle_timeout_s";
    case CalibrationFailure::kResponseBelowNoise:
      return "an sPAM's response is below the feature noise (dead actuator or plant?)";
    case CalibrationFailure::kWeakActuator:
      return "an sPAM's response is far below the others' (dead or disconnected sPAM?)";
    case CalibrationFailure::kDegenerateColumns:
      return "the Jacobian columns are near-degenerate (cannot steer in two directions)";
    case CalibrationFailure::kNotPositivelySpanning:
      return "the Jacobian columns do not positively span the image plane";
    case CalibrationFailure::kPreloadInsidePlay:
      return "an sPAM's pre-load stays inside its hysteresis (play) even at the largest stroke";
    case CalibrationFailure::kRepeatsDisagree:
      return "an sPAM's repeated strokes disagree (the robot or the target moved?)";
    case CalibrationFailure::kUpReturnDisagree:
      return "an sPAM's up and return strokes disagree (hysteresis or drift)";
  }
  return "unknown";
}

JacobianCalibrationRecord toRecord(const CalibratedJacobian& c) {
  JacobianCalibrationRecord r;
  for (int i = 0; i < 3; ++i) {
    r.image_jacobian_x_per_kpa[i] = c.D_p_s(0, i);
    r.image_jacobian_y_per_kpa[i] = c.D_p_s(1, i);
  }
  r.alpha = c.alpha;
  for (int i = 0; i < 3; ++i) r.pressures_kpa[i] = c.pressures_kpa[i];
  r.utime_us = c.utime_us;
  r.s0 = {c.s0.x(), c.s0.y()};
  r.feature_noise = c.feature_noise;
  r.delta_kpa = c.delta_kpa;
  r.strokes_per_spam = c.strokes_per_spam;
  r.has_gravity = c.gravity_Cam.has_value();
  if (c.gravity_Cam) {
    r.gravity_camera = {c.gravity_Cam->x(), c.gravity_Cam->y(), c.gravity_Cam->z()};
  }
  return r;
}

CalibratedJacobian fromRecord(const JacobianCalibrationRecord& r) {
  CalibratedJacobian c;
  for (int i = 0; i < 3; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    requireFinite(r.image_jacobian_x_per_kpa[i], "image_jacobian_per_kpa.x" + index);
    requireFinite(r.image_jacobian_y_per_kpa[i], "image_jacobian_per_kpa.y" + index);
    c.D_p_s(0, i) = r.image_jacobian_x_per_kpa[i];
    c.D_p_s(1, i) = r.image_jacobian_y_per_kpa[i];
  }
  if (numericalRank(c.D_p_s) < 2) {
    throw ConfigError("image_jacobian_per_kpa", "rank below 2 (degenerate columns)");
  }
  requirePositive(r.alpha, "alpha");
  c.alpha = r.alpha;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(r.pressures_kpa[i]) || r.pressures_kpa[i] < 0.0) {
      throw ConfigError("pressures_kpa[" + std::to_string(i) + "]", "must be finite and >= 0");
    }
    c.pressures_kpa[i] = r.pressures_kpa[i];
  }
  c.utime_us = r.utime_us;
  requireFinite(r.s0[0], "s0[0]");
  requireFinite(r.s0[1], "s0[1]");
  c.s0 = Eigen::Vector2d(r.s0[0], r.s0[1]);
  if (!std::isfinite(r.feature_noise) || r.feature_noise < 0.0) {
    throw ConfigError("feature_noise", "must be finite and >= 0");
  }
  c.feature_noise = r.feature_noise;
  requireFinite(r.delta_kpa, "delta_kpa");
  c.delta_kpa = r.delta_kpa;
  if (r.strokes_per_spam < 0) throw ConfigError("strokes_per_spam", "must be >= 0");
  c.strokes_per_spam = r.strokes_per_spam;
  if (r.has_gravity) {
    const Eigen::Vector3d g(r.gravity_camera[0], r.gravity_camera[1], r.gravity_camera[2]);
    if (!g.allFinite() || !(g.norm() > 0.0)) {
      throw ConfigError("gravity_camera", "must be finite and non-zero");
    }
    c.gravity_Cam = g;
  }
  return c;
}

JacobianCalibrator::JacobianCalibrator(const CalibrationOptions& options, double max_pressure_kpa)
    : options_(options), max_pressure_kpa_(max_pressure_kpa) {
  options_.validate(max_pressure_kpa_);
  std::snprintf(sentence_.data(), sentence_.size(), "not started");
}

void JacobianCalibrator::start(std::int64_t now_us, double alpha, const StrokePlan& plan) {
  VINE_DEMAND(alpha > 0.0);
  for (int i = 0; i < kNumSpams; ++i) {
    VINE_DEMAND(plan.max_level_kpa[i] > 0.0 && plan.max_level_kpa[i] <= max_pressure_kpa_);
    VINE_DEMAND(std::isfinite(plan.response_per_kpa[i]) && plan.response_per_kpa[i] >= 0.0);
  }
  alpha_ = alpha;
  plan_ = plan;
  phase_ = CalibrationPhase::kRunning;
  failure_ = CalibrationFailure::kNone;
  failed_spam_ = -1;
  std::snprintf(sentence_.data(), sentence_.size(), "calibrating");
  residual_sum_squares_ = 0.0;
  residual_dof_ = 0;
  diagnostics_ = CalibrationDiagnostics{};
  for (int i = 0; i < kNumSpams; ++i) stroke_kpa_[i] = std::min(options_.delta_kpa, 0.5 * plan_.max_level_kpa[i]);
  last_seen_us_ = now_us;
  waiting_for_target_ = false;
  levels_done_ = 0;
  beginLevel(now_us, Level{LevelKind::kRest, 0, 0});
}

Pressures JacobianCalibrator::levelSetpoint(const Level& level) const {
  Pressures p = Pressures::Zero();  // rest and dips: the straight configuration
  if (level.kind == LevelKind::kPreload) p[level.spam] = stroke_kpa_[level.spam];
  if (level.kind == LevelKind::kStrokeTop) p[level.spam] = 2.0 * stroke_kpa_[level.spam];
  return p;
}

void JacobianCalibrator::beginLevel(std::int64_t now_us, const Level& level) {
  level_ = level;
  level_start_us_ = now_us;
  window_count_ = 0;
  window_next_ = 0;
  setpoint_ = levelSetpoint(level);
}

const Pressures& JacobianCalibrator::step(std::int64_t now_us, const TimedFeature* feature) {
  if (phase_ != CalibrationPhase::kRunning) return setpoint_;
  if (feature) last_seen_us_ = now_us;
  if (waiting_for_target_) {
    waitForTarget(now_us, feature);
    return setpoint_;
  }
  if (1e-6 * static_cast<double>(now_us - last_seen_us_) > options_.target_lost_timeout_s) {
    loseTarget(now_us);
    return setpoint_;
  }
  const double in_level_s = 1e-6 * static_cast<double>(now_us - level_start_us_);
  Eigen::Vector2d settled;
  if (feature && in_level_s >= options_.min_settle_wait_s && addSample(*feature, settled)) {
    finishLevel(now_us, settled);
  } else if (in_level_s > options_.settle_timeout_s) {
    refuse(CalibrationFailure::kDidNotSettle, level_.kind == LevelKind::kRest ? -1 : level_.spam,
           "the feature did not settle within %.1f s (calibration.settle_timeout_s) with the set-points at "
           "(%.2f, %.2f, %.2f) kPa: is the robot, the camera or the target moving?",
           options_.settle_timeout_s, setpoint_[0], setpoint_[1], setpoint_[2]);
  }
  return setpoint_;
}

// Not seen for target_lost_timeout_s: back to straight and wait, the sPAM whose stroke it was
// lost at bounded to half that level (the class comment).
void JacobianCalibrator::loseTarget(std::int64_t now_us) {
  if (diagnostics_.target_losses >= options_.max_target_losses) {
    refuse(CalibrationFailure::kTargetLost, -1,
           "the target was lost %d times during calibration (calibration.max_target_losses %d): is it "
           "hidden, or at the edge of the view?",
           diagnostics_.target_losses + 1, options_.max_target_losses);
    return;
  }
  ++diagnostics_.target_losses;
  if (level_.kind == LevelKind::kPreload || level_.kind == LevelKind::kStrokeTop) {
    const int i = level_.spam;
    plan_.max_level_kpa[i] = std::min(plan_.max_level_kpa[i], 0.5 * setpoint_[i]);
    plan_.view_limited[i] = true;
    diagnostics_.view_limited[i] = true;
  }
  waiting_for_target_ = true;
  lost_at_us_ = now_us;
  setpoint_ = Pressures::Zero();
}

// Straight until the target is seen again, then everything from the rest level once more.
void JacobianCalibrator::waitForTarget(std::int64_t now_us, const TimedFeature* feature) {
  if (feature) {
    waiting_for_target_ = false;
    beginLevel(now_us, Level{LevelKind::kRest, 0, 0});
    return;
  }
  if (1e-6 * static_cast<double>(now_us - lost_at_us_) > options_.reacquire_timeout_s) {
    refuse(CalibrationFailure::kTargetLost, -1,
           "the target was lost during calibration and not seen again within %.1f s at the straight "
           "configuration (calibration.reacquire_timeout_s)",
           options_.reacquire_timeout_s);
  }
}

// Adds a frame to the window; true when the window is full and its fitted speed is below
// the threshold, with the level (window mean) in `settled` and its scatter counted as noise.
bool JacobianCalibrator::addSample(const TimedFeature& feature, Eigen::Vector2d& settled) {
  const int capacity = options_.window_samples;
  window_utime_[window_next_] = feature.frame_utime_us;
  window_s_[window_next_] = feature.s;
  window_next_ = (window_next_ + 1) % capacity;
  window_count_ = std::min(window_count_ + 1, capacity);
  if (window_count_ < capacity) return false;
  const LineFit fit = fitLine(window_utime_.data(), window_s_.data(), capacity);
  if (!fit.valid || fit.slope_per_s.norm() >= options_.settle_speed_per_s) return false;
  residual_sum_squares_ += fit.residual_sum_squares;
  residual_dof_ += 2 * (capacity - 2);
  last_window_noise_ = std::sqrt(fit.residual_sum_squares / (2 * (capacity - 2)));
  settled = fit.mean;
  return true;
}

void JacobianCalibrator::finishLevel(std::int64_t now_us, const Eigen::Vector2d& value) {
  ++levels_done_;
  const int i = level_.spam, r = level_.repetition, R = options_.strokes_per_spam;
  switch (level_.kind) {
    case LevelKind::kRest:
      rest_ = zero_ = value;
      diagnostics_.noise_at_rest = last_window_noise_;
      chooseFirstStrokes();
      beginLevel(now_us, Level{LevelKind::kPreload, 0, 0});
      return;
    case LevelKind::kDip:  // back to straight before a larger first pair
      zero_ = value;
      beginLevel(now_us, Level{LevelKind::kPreload, i, 0});
      return;
    case LevelKind::kPreload:
      preload_[i][r] = value;
      if (r < R) {
        beginLevel(now_us, Level{LevelKind::kStrokeTop, i, r});
      } else if (i + 1 < kNumSpams) {
        beginLevel(now_us, Level{LevelKind::kPreload, i + 1, R});  // the last returns' ends
      } else {
        finish(now_us);
      }
      return;
    case LevelKind::kStrokeTop:
      top_[i][r] = value;
      if (r == 0 && !firstPairIsGood(i)) {
        if (phase_ == CalibrationPhase::kRunning) beginLevel(now_us, Level{LevelKind::kDip, i, 0});
        return;
      }
      beginLevel(now_us, nextAfterStrokeTop(i, r));
      return;
  }
}

JacobianCalibrator::Level JacobianCalibrator::nextAfterStrokeTop(int spam, int repetition) const {
  if (spam + 1 < kNumSpams) return Level{LevelKind::kPreload, spam + 1, repetition};
  const int next = std::min(repetition + 1, options_.strokes_per_spam);  // R: the last returns
  return Level{LevelKind::kPreload, 0, next};
}

double JacobianCalibrator::neededResponse() const {
  return std::max(options_.min_response, options_.min_response_to_noise * diagnostics_.noise_at_rest);
}

// The first strokes from the noise at rest and the model's response at this length: twice
// what would just pass, at least delta_kpa, and the stroke top within the plan's largest.
void JacobianCalibrator::chooseFirstStrokes() {
  for (int i = 0; i < kNumSpams; ++i) {
    double stroke_kpa = options_.delta_kpa;
    if (plan_.response_per_kpa[i] > 0.0) {
      stroke_kpa = std::max(stroke_kpa, kFirstStrokeMargin * neededResponse() / plan_.response_per_kpa[i]);
    }
    stroke_kpa_[i] = std::min(stroke_kpa, 0.5 * plan_.max_level_kpa[i]);
  }
  diagnostics_.stroke_kpa = stroke_kpa_;
}

// After sPAM i's first pair: true if its stroke is large enough (response above the noise,
// pre-load past the play). Otherwise grows the stroke (false, still running) or, at the
// largest stroke, refuses (false).
bool JacobianCalibrator::firstPairIsGood(int spam) {
  ++diagnostics_.tries[spam];
  const Eigen::Vector2d up = top_[spam][0] - preload_[spam][0];
  const Eigen::Vector2d from_zero = preload_[spam][0] - zero_;
  const double up_norm = up.norm();
  const double preload_ratio = up_norm > 0.0 ? from_zero.dot(up) / (up_norm * up_norm) : 0.0;
  diagnostics_.preload_response[spam] = preload_ratio;
  diagnostics_.up_response[spam] = up_norm;
  const double needed = neededResponse();
  const double stroke_kpa = stroke_kpa_[spam];
  double wanted_kpa = stroke_kpa;
  if (up_norm < needed) {
    const double factor = kStrokeGrowthMargin * needed / std::max(up_norm, 1e-12);
    wanted_kpa = stroke_kpa * std::min(options_.max_stroke_growth, factor);
  } else if (preload_ratio < options_.min_preload_response) {
    wanted_kpa = stroke_kpa * std::min(options_.max_stroke_growth, 2.0);
  } else {
    return true;
  }
  const double top_shift = (top_[spam][0] - zero_).norm();
  const bool weaker_than_model = top_shift < 0.5 * plan_.response_per_kpa[spam] * 2.0 * stroke_kpa;
  const bool preload_in_play = preload_ratio < options_.min_preload_response;
  if (growStroke(spam, wanted_kpa, weaker_than_model || preload_in_play)) return false;
  if (up_norm >= needed) return true;  // the pre-load is judged with the columns (finish)
  refuse(CalibrationFailure::kResponseBelowNoise, spam,
         "sPAM %d's largest stroke (%.2f to %.2f kPa, set by %s) moves the feature by %.4f, below "
         "%.0f x the feature noise at rest (%.4f) or calibration.min_response (%.4f): a dead sPAM, or a "
         "target where the bend and the tip's shift cancel in the image",
         spam + 1, stroke_kpa, 2.0 * stroke_kpa, strokeLimitName(spam), up_norm, options_.min_response_to_noise,
         diagnostics_.noise_at_rest, options_.min_response);
  return false;
}

// d_i toward wanted_kpa, at most the largest stroke the plan allows; false if already there.
// bends_less_than_model: the robot bent less at the stroke's top than the model predicts there
// (the bend bound may double, doubleBendBound).
bool JacobianCalibrator::growStroke(int spam, double wanted_kpa, bool bends_less_than_model) {
  const bool at_largest = stroke_kpa_[spam] >= 0.5 * plan_.max_level_kpa[spam] * (1.0 - 1e-9);
  if (at_largest && !(bends_less_than_model && doubleBendBound(spam))) return false;
  stroke_kpa_[spam] = std::min(wanted_kpa, 0.5 * plan_.max_level_kpa[spam]);
  diagnostics_.stroke_kpa = stroke_kpa_;
  return true;
}

// max_bend_deg bounds the bend the model predicts at a level. Where the robot bends less than
// the model there, the bound doubles (up to the pressure limit, at most kMaxBendBoundDoublings
// times; a loss of the target halves it again, loseTarget): where the stroke's top moved the
// feature from straight by less than half what the model predicts, the robot bends less than
// half as the model does, and about as the model at the bound once doubled; where the pre-load d
// moved nothing, it is inside the sPAM's play (w/2 >= d), and at the doubled top 4d the pressure
// that acts is at most 3d, 1.5 times the bound's. Compliant robots whose bound lies inside the
// play (0.1-0.4 kPa) are otherwise refused. The bound keeps the target in view and the strokes
// within the model's linear range; the pressure limits, not it, protect the hardware. A dead
// sPAM looks the same, and is refused at the pressure limit or the last doubling.
bool JacobianCalibrator::doubleBendBound(int spam) {
  int& doublings = diagnostics_.bend_bound_doublings[spam];
  if (!plan_.bend_limited[spam] || plan_.view_limited[spam] || doublings >= kMaxBendBoundDoublings) return false;
  if (plan_.max_level_kpa[spam] >= max_pressure_kpa_) return false;
  plan_.max_level_kpa[spam] = std::min(max_pressure_kpa_, 2.0 * plan_.max_level_kpa[spam]);
  ++doublings;
  return true;
}

const char* JacobianCalibrator::strokeLimitName(int spam) const {
  if (plan_.view_limited[spam]) return "the target leaving the view at twice that level";
  if (plan_.bend_limited[spam] && plan_.max_level_kpa[spam] < max_pressure_kpa_) return "calibration.max_bend_deg";
  return "limits.max_pressure_kpa";
}

// A pre-load still inside the play at the largest stroke (checked after the columns, so that
// a dead sPAM, whose "response" is only what the others left unsettled, is named as such).
bool JacobianCalibrator::checkPreloads() {
  for (int i = 0; i < kNumSpams; ++i) {
    const double ratio = diagnostics_.preload_response[i];
    if (ratio >= options_.min_preload_response) continue;
    refuse(CalibrationFailure::kPreloadInsidePlay, i,
           "sPAM %d's pre-load of %.2f kPa (the largest, set by %s) moves the feature by only %.0f %% of an "
           "up-stroke (calibration.min_preload_response %.0f %%): its hysteresis (play) is wider than the stroke",
           i + 1, stroke_kpa_[i], strokeLimitName(i), 100.0 * ratio, 100.0 * options_.min_preload_response);
    return false;
  }
  return true;
}

Eigen::Vector2d JacobianCalibrator::upStroke(int spam, int repetition) const {
  return top_[spam][repetition] - preload_[spam][repetition];  // U_ir: A_ir -> B_ir
}

Eigen::Vector2d JacobianCalibrator::returnStroke(int spam, int repetition) const {
  return preload_[spam][repetition + 1] - top_[spam][repetition];  // R_ir: B_ir -> A_i(r+1)
}

// Repeats against repeats and up-strokes against returns, with an allowance of 3 sigma of a
// difference of two strokes for the noise.
bool JacobianCalibrator::checkConsistency(int spam, const ImageJacobian& J, double noise) {
  const int R = options_.strokes_per_spam;
  const double response = J.col(spam).norm() * stroke_kpa_[spam];
  const double allowance = 3.0 * 2.0 * noise / std::sqrt(static_cast<double>(options_.window_samples));
  double repeat = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();  // sum_r (U_r + R_r) = A_R - A_0: drift and play
  for (int r = 0; r < R; ++r) {
    sum += upStroke(spam, r) + returnStroke(spam, r);
    for (int q = 0; q < r; ++q) {
      repeat = std::max({repeat, (upStroke(spam, r) - upStroke(spam, q)).norm(),
                         (returnStroke(spam, r) - returnStroke(spam, q)).norm()});
    }
  }
  const double up_return = sum.norm() / R;
  diagnostics_.repeat_disagreement[spam] = repeat / response;
  diagnostics_.up_return_disagreement[spam] = up_return / response;
  if (repeat > options_.max_repeat_disagreement * response + allowance) {
    refuse(CalibrationFailure::kRepeatsDisagree, spam,
           "sPAM %d's repeated strokes differ by %.0f %% of its response (calibration.max_repeat_disagreement "
           "%.0f %%, plus %.4f for the noise): the robot, the camera or the target moved, or the sPAM does "
           "not repeat",
           spam + 1, 100.0 * repeat / response, 100.0 * options_.max_repeat_disagreement, allowance);
    return false;
  }
  if (up_return > options_.max_up_return_disagreement * response + allowance) {
    refuse(CalibrationFailure::kUpReturnDisagree, spam,
           "sPAM %d's up and return strokes differ by %.0f %% of its response "
           "(calibration.max_up_return_disagreement %.0f %%, plus %.4f for the noise): hysteresis beyond the "
           "pre-load, or drift (is growth held?)",
           spam + 1, 100.0 * up_return / response, 100.0 * options_.max_up_return_disagreement, allowance);
    return false;
  }
  return true;
}

// The response checks per column: above the noise, and not far below the strongest.
bool JacobianCalibrator::checkColumns(const ImageJacobian& J) {
  const double needed = neededResponse();
  const double strongest = J.colwise().norm().maxCoeff();
  for (int i = 0; i < kNumSpams; ++i) {
    const double response = J.col(i).norm() * stroke_kpa_[i];
    if (response < needed) {
      refuse(CalibrationFailure::kResponseBelowNoise, i,
             "sPAM %d's strokes of %.2f kPa move the feature by %.4f on average, below %.0f x the feature noise "
             "at rest (%.4f) or calibration.min_response (%.4f)",
             i + 1, stroke_kpa_[i], response, options_.min_response_to_noise, diagnostics_.noise_at_rest,
             options_.min_response);
      return false;
    }
    if (J.col(i).norm() < options_.min_column_ratio * strongest) {
      refuse(CalibrationFailure::kWeakActuator, i,
             "sPAM %d's response per kPa is %.0f %% of the strongest sPAM's (calibration.min_column_ratio "
             "%.0f %%): a dead or disconnected sPAM?",
             i + 1, 100.0 * J.col(i).norm() / strongest, 100.0 * options_.min_column_ratio);
      return false;
    }
  }
  return true;
}

// A column far weaker than the strongest, at a stroke that can still grow: a stuck body (static
// friction on what it rests on) or a play answer larger strokes. The weak sPAMs' strokes grow
// (by the shortfall, at most max_stroke_growth) and every stroke is measured again from a dip
// back to straight (true). A dead sPAM grows to its largest stroke and is refused there.
bool JacobianCalibrator::restartWithWeakColumnsGrown(std::int64_t now_us, const ImageJacobian& J) {
  const double strongest = J.colwise().norm().maxCoeff();
  bool grown = false;
  for (int i = 0; i < kNumSpams; ++i) {
    const double column = J.col(i).norm();
    if (column >= options_.min_column_ratio * strongest) continue;
    const double factor = kStrokeGrowthMargin * options_.min_column_ratio * strongest / std::max(column, 1e-12);
    if (!growStroke(i, stroke_kpa_[i] * std::min(options_.max_stroke_growth, factor), false)) continue;
    ++diagnostics_.tries[i];
    grown = true;
  }
  if (!grown) return false;
  beginLevel(now_us, Level{LevelKind::kDip, 0, 0});
  return true;
}

// Eqs. 45-47 over all strokes, then the refusal checks.
void JacobianCalibrator::finish(std::int64_t now_us) {
  const int R = options_.strokes_per_spam;
  ImageJacobian J = ImageJacobian::Zero();
  for (int i = 0; i < kNumSpams; ++i) {
    for (int r = 0; r < R; ++r) J.col(i) += upStroke(i, r) - returnStroke(i, r);  // dq = +d_i, -d_i
    J.col(i) /= 2.0 * R * stroke_kpa_[i];  // sum dq ds / sum dq^2
  }
  const double noise = residual_dof_ > 0 ? std::sqrt(residual_sum_squares_ / residual_dof_) : 0.0;
  if (restartWithWeakColumnsGrown(now_us, J)) return;
  if (!checkColumns(J) || !checkPreloads()) return;
  for (int i = 0; i < kNumSpams; ++i) {
    if (!checkConsistency(i, J, noise)) return;
  }
  const double sigma_ratio = singularValueRatio(J);
  if (sigma_ratio < options_.min_singular_value_ratio) {
    refuse(CalibrationFailure::kDegenerateColumns, -1,
           "the Jacobian columns are near-degenerate (sigma_2 / sigma_1 = %.2f, below "
           "calibration.min_singular_value_ratio %.2f): the sPAMs cannot steer the target in two directions",
           sigma_ratio, options_.min_singular_value_ratio);
    return;
  }
  if (options_.require_positive_span && !positivelySpans(J)) {
    refuse(CalibrationFailure::kNotPositivelySpanning, -1,
           "the Jacobian columns do not positively span the image plane: some directions cannot be reached "
           "from the straight robot with pressures >= 0 (calibration.require_positive_span)");
    return;
  }
  result_ = CalibratedJacobian{};
  result_.D_p_s = J;
  result_.alpha = alpha_;
  result_.pressures_kpa = Pressures::Zero();  // the straight configuration
  result_.utime_us = now_us;
  result_.s0 = rest_;
  result_.feature_noise = noise;
  result_.delta_kpa = stroke_kpa_.maxCoeff();
  result_.strokes_per_spam = R;
  phase_ = CalibrationPhase::kDone;
  std::snprintf(sentence_.data(), sentence_.size(), "ok");
  setpoint_ = Pressures::Zero();  // ends straight
}

void JacobianCalibrator::fail(CalibrationFailure failure, int spam) {
  phase_ = CalibrationPhase::kFailed;
  failure_ = failure;
  failed_spam_ = spam;
  setpoint_ = Pressures::Zero();  // back to straight
}

void JacobianCalibrator::refuse(CalibrationFailure failure, int spam, const char* format, ...) {
  std::va_list arguments;
  va_start(arguments, format);
  std::vsnprintf(sentence_.data(), sentence_.size(), format, arguments);
  va_end(arguments);
  fail(failure, spam);
}

}  // namespace vine::servo
