#include "vine/servo/jacobian_calibration.hpp"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "vine/demand.hpp"
#include "vine/servo/bounded_least_squares.hpp"

namespace vine::servo {
namespace {

constexpr int kLevelsPerRepetition = 2 * kNumSpams;
constexpr double kMinNullComponentRatio = 0.1;  // positive span with some margin

void requirePositive(double value, const char* key) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw InvalidInput(std::string(key) + ": must be finite and > 0");
  }
}

void requireFinite(double value, const std::string& key) {
  if (!std::isfinite(value)) throw InvalidInput(key + ": must be finite");
}

// Level k >= 1 belongs to stroke k: sPAM (k-1) % 6 / 2, an up level if (k-1) is even.
int strokeSpam(int level) { return ((level - 1) % kLevelsPerRepetition) / 2; }
bool isUpLevel(int level) { return level > 0 && (level - 1) % 2 == 0; }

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

}  // namespace

void CalibrationOptions::validate(double max_pressure_kpa) const {
  requirePositive(delta_kpa, "calibration.delta_kpa");
  if (delta_kpa > max_pressure_kpa) {
    throw InvalidInput("calibration.delta_kpa: must be <= the robot's limits.max_pressure_kpa");
  }
  if (strokes_per_spam < 1 || strokes_per_spam > 16) {
    throw InvalidInput("calibration.strokes_per_spam: must be in [1, 16]");
  }
  if (!std::isfinite(min_settle_wait_s) || min_settle_wait_s < 0.0) {
    throw InvalidInput("calibration.min_settle_wait_s: must be finite and >= 0");
  }
  requirePositive(settle_speed_per_s, "calibration.settle_speed_per_s");
  if (window_samples < 3 || window_samples > kMaxWindowSamples) {
    throw InvalidInput("calibration.window_samples: must be in [3, 64]");
  }
  requirePositive(settle_timeout_s, "calibration.settle_timeout_s");
  requirePositive(target_lost_timeout_s, "calibration.target_lost_timeout_s");
  requirePositive(min_response_to_noise, "calibration.min_response_to_noise");
  requirePositive(min_response, "calibration.min_response");
  if (!std::isfinite(min_column_ratio) || min_column_ratio < 0.0 || min_column_ratio > 1.0) {
    throw InvalidInput("calibration.min_column_ratio: must be in [0, 1]");
  }
  if (!std::isfinite(min_singular_value_ratio) || min_singular_value_ratio <= 0.0 ||
      min_singular_value_ratio > 1.0) {
    throw InvalidInput("calibration.min_singular_value_ratio: must be in (0, 1]");
  }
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
    throw InvalidInput("image_jacobian_per_kpa: rank below 2 (degenerate columns)");
  }
  requirePositive(r.alpha, "alpha");
  c.alpha = r.alpha;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(r.pressures_kpa[i]) || r.pressures_kpa[i] < 0.0) {
      throw InvalidInput("pressures_kpa[" + std::to_string(i) + "]: must be finite and >= 0");
    }
    c.pressures_kpa[i] = r.pressures_kpa[i];
  }
  c.utime_us = r.utime_us;
  requireFinite(r.s0[0], "s0[0]");
  requireFinite(r.s0[1], "s0[1]");
  c.s0 = Eigen::Vector2d(r.s0[0], r.s0[1]);
  if (!std::isfinite(r.feature_noise) || r.feature_noise < 0.0) {
    throw InvalidInput("feature_noise: must be finite and >= 0");
  }
  c.feature_noise = r.feature_noise;
  requireFinite(r.delta_kpa, "delta_kpa");
  c.delta_kpa = r.delta_kpa;
  if (r.strokes_per_spam < 0) throw InvalidInput("strokes_per_spam: must be >= 0");
  c.strokes_per_spam = r.strokes_per_spam;
  if (r.has_gravity) {
    const Eigen::Vector3d g(r.gravity_camera[0], r.gravity_camera[1], r.gravity_camera[2]);
    if (!g.allFinite() || !(g.norm() > 0.0)) {
      throw InvalidInput("gravity_camera: must be finite and non-zero");
    }
    c.gravity_Cam = g;
  }
  return c;
}

JacobianCalibrator::JacobianCalibrator(const CalibrationOptions& options, double max_pressure_kpa)
    : options_(options), max_pressure_kpa_(max_pressure_kpa) {
  options_.validate(max_pressure_kpa_);
}

void JacobianCalibrator::start(std::int64_t now_us, double alpha) {
  VINE_DEMAND(alpha > 0.0);
  alpha_ = alpha;
  phase_ = CalibrationPhase::kRunning;
  failure_ = CalibrationFailure::kNone;
  failed_spam_ = -1;
  residual_sum_squares_ = 0.0;
  residual_dof_ = 0;
  last_seen_us_ = now_us;
  beginLevel(now_us, 0);
}

Pressures JacobianCalibrator::levelSetpoint(int level) const {
  Pressures p = Pressures::Zero();  // the straight configuration
  if (isUpLevel(level)) p[strokeSpam(level)] = options_.delta_kpa;
  return p;
}

void JacobianCalibrator::beginLevel(std::int64_t now_us, int level) {
  level_ = level;
  level_start_us_ = now_us;
  window_count_ = 0;
  window_next_ = 0;
  setpoint_ = levelSetpoint(level);
}

const Pressures& JacobianCalibrator::step(std::int64_t now_us, const TimedFeature* feature) {
  if (phase_ != CalibrationPhase::kRunning) return setpoint_;
  if (feature) last_seen_us_ = now_us;
  if (1e-6 * static_cast<double>(now_us - last_seen_us_) > options_.target_lost_timeout_s) {
    fail(CalibrationFailure::kTargetLost);
    return setpoint_;
  }
  const double in_level_s = 1e-6 * static_cast<double>(now_us - level_start_us_);
  if (feature && in_level_s >= options_.min_settle_wait_s && addSample(*feature)) {
    finishLevel(now_us);
  } else if (in_level_s > options_.settle_timeout_s) {
    fail(CalibrationFailure::kDidNotSettle);
  }
  return setpoint_;
}

// Adds a frame to the window; true when the window is full and its fitted speed is below
// the threshold. On settling, records the level (window mean) and its residual scatter.
bool JacobianCalibrator::addSample(const TimedFeature& feature) {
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
  levels_[level_] = fit.mean;
  return true;
}

void JacobianCalibrator::finishLevel(std::int64_t now_us) {
  if (level_ + 1 < levelCount()) {
    beginLevel(now_us, level_ + 1);
  } else {
    finish(now_us);
  }
}

// The response checks per column: above the noise, and not far below the strongest.
bool JacobianCalibrator::checkColumns(const ImageJacobian& J, double noise) {
  const double needed = std::max(options_.min_response, options_.min_response_to_noise * noise);
  const double strongest = J.colwise().norm().maxCoeff();
  for (int i = 0; i < kNumSpams; ++i) {
    const double response = J.col(i).norm();
    if (response * options_.delta_kpa < needed) {
      fail(CalibrationFailure::kResponseBelowNoise, i);
      return false;
    }
    if (response < options_.min_column_ratio * strongest) {
      fail(CalibrationFailure::kWeakActuator, i);
      return false;
    }
  }
  return true;
}

// Eqs. 45-47 over all strokes, then the refusal checks.
void JacobianCalibrator::finish(std::int64_t now_us) {
  ImageJacobian J = ImageJacobian::Zero();
  const double strokes = 2.0 * options_.strokes_per_spam;  // up and return per repetition
  for (int level = 1; level < levelCount(); ++level) {
    const double delta_q = isUpLevel(level) ? options_.delta_kpa : -options_.delta_kpa;
    J.col(strokeSpam(level)) += delta_q * (levels_[level] - levels_[level - 1]);
  }
  J /= strokes * options_.delta_kpa * options_.delta_kpa;  // sum_k delta_q_k^2
  const double noise = residual_dof_ > 0 ? std::sqrt(residual_sum_squares_ / residual_dof_) : 0.0;
  if (!checkColumns(J, noise)) return;
  if (singularValueRatio(J) < options_.min_singular_value_ratio) {
    fail(CalibrationFailure::kDegenerateColumns);
    return;
  }
  if (options_.require_positive_span && !positivelySpans(J)) {
    fail(CalibrationFailure::kNotPositivelySpanning);
    return;
  }
  result_ = CalibratedJacobian{};
  result_.D_p_s = J;
  result_.alpha = alpha_;
  result_.pressures_kpa = levelSetpoint(0);
  result_.utime_us = now_us;
  result_.s0 = levels_[0];
  result_.feature_noise = noise;
  result_.delta_kpa = options_.delta_kpa;
  result_.strokes_per_spam = options_.strokes_per_spam;
  phase_ = CalibrationPhase::kDone;
}

void JacobianCalibrator::fail(CalibrationFailure failure, int spam) {
  phase_ = CalibrationPhase::kFailed;
  failure_ = failure;
  failed_spam_ = spam;
  setpoint_ = levelSetpoint(0);  // back to straight
}

}  // namespace vine::servo
