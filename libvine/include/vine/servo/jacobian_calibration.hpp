#pragma once
// The empirical image Jacobian at start-up (Sec. IV-D, Eqs. 45-47).
//
// From the straight configuration p_base = 0 (where no pressure can go lower, so every
// stroke is an up-stroke +delta and its return), the state machine commands the levels
//
//     L_0 = p_base,  then per repetition r and sPAM i:  p_base + delta e_i,  p_base
//
// (the sPAMs interleaved within each repetition, so slow drift averages out). At every level
// it waits `min_settle_wait_s`, then fits a line s(t) = s_level + s_dot (t - t_mean) to the
// last `window_samples` frames (their own timestamps); the level has settled when
// |s_dot| < settle_speed_per_s (speed threshold), and fails after settle_timeout_s
// (timeout). The level is the window mean; the residual scatter about the line estimates
// the per-frame feature noise. Each pair of consecutive levels is one stroke k of sPAM i:
// delta_s_k = L_k - L_(k-1), delta_q_k = +-delta (Eq. 47: delta_s = s - s_0), and column i
// is the least-squares fit over all of that sPAM's strokes (Eq. 46 generalised to several):
//
//     J_hat^(i) = sum_k delta_q_k delta_s_k / sum_k delta_q_k^2,   J_hat = [J^(1) J^(2) J^(3)]
//                                                                   (Eq. 45)
// Refusals (clear status, no Jacobian): the target lost for longer than
// target_lost_timeout_s; a level that does not settle; a column whose response |J^(i)| delta
// is below min_response_to_noise x the feature noise (or below min_response: a dead plant);
// a column below min_column_ratio x the largest one (a dead or disconnected sPAM, whose
// "response" is only what the others' strokes left unsettled); near-degenerate columns
// (sigma_2 / sigma_1 of J_hat below min_singular_value_ratio); and,
// if required, columns that do not positively span the image plane (J_hat's null vector,
// the co-contraction, must have all components of one sign: otherwise some directions
// cannot be reached from the straight robot with pressures >= 0).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "vine/kinematics.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::servo {

struct CalibrationOptions {
  double delta_kpa = 0.5;             // stroke size delta q_i
  int strokes_per_spam = 2;           // up-strokes per sPAM, each with its return stroke
  double min_settle_wait_s = 0.6;     // after each new level, before settle detection
  double settle_speed_per_s = 0.01;   // |fitted s_dot| threshold [1/s] (~0.6 deg/s)
  int window_samples = 15;            // frames per settle window (<= kMaxWindowSamples)
  double settle_timeout_s = 8.0;      // per level
  double target_lost_timeout_s = 0.5;
  double min_response_to_noise = 8.0;
  double min_response = 1e-3;         // normalised units (~0.06 deg)
  double min_column_ratio = 0.25;     // each |J^(i)| >= this x the largest
  double min_singular_value_ratio = 0.2;
  bool require_positive_span = true;

  static constexpr int kMaxWindowSamples = 64;

  /// Throws vine::InvalidInput naming the field ("calibration.delta_kpa").
  void validate(double max_pressure_kpa) const;
};

/// A calibrated Jacobian and the conditions it holds for.
struct CalibratedJacobian {
  ImageJacobian D_p_s = ImageJacobian::Zero();  // J_hat at beta = 0 [1/kPa]
  double alpha = 1.0;                           // growth at calibration
  Pressures pressures_kpa = Pressures::Zero();  // the base set-point (straight)
  std::int64_t utime_us = 0;                    // when it finished
  Eigen::Vector2d s0 = Eigen::Vector2d::Zero(); // the feature at the base level
  double feature_noise = 0.0;                   // per-frame feature noise (normalised)
  double delta_kpa = 0.0;
  int strokes_per_spam = 0;
  std::optional<Eigen::Vector3d> gravity_Cam;   // IMU gravity at the end (beta = 0 reference)
};

/// The plain, file-ready form (vine::io reads and writes it: io/jacobian_calibration_file.hpp).
/// Field names as in the file, so that messages name the file's keys.
struct JacobianCalibrationRecord {
  std::array<double, 3> image_jacobian_x_per_kpa{};  // row x of J_hat, sPAMs 1..3
  std::array<double, 3> image_jacobian_y_per_kpa{};  // row y
  double alpha = 1.0;
  std::array<double, 3> pressures_kpa{};
  std::int64_t utime_us = 0;
  std::array<double, 2> s0{};
  double feature_noise = 0.0;
  double delta_kpa = 0.0;
  int strokes_per_spam = 0;
  bool has_gravity = false;
  std::array<double, 3> gravity_camera{};
};

JacobianCalibrationRecord toRecord(const CalibratedJacobian& calibration);

/// Throws vine::InvalidInput naming the field ("image_jacobian_per_kpa.y[2]", "alpha") if a
/// value is not finite, alpha <= 0, a pressure is negative, or the columns have rank < 2.
CalibratedJacobian fromRecord(const JacobianCalibrationRecord& record);

enum class CalibrationPhase : std::uint8_t { kIdle, kRunning, kDone, kFailed };

enum class CalibrationFailure : std::uint8_t {
  kNone,
  kTargetLost,
  kDidNotSettle,
  kResponseBelowNoise,
  kWeakActuator,
  kDegenerateColumns,
  kNotPositivelySpanning,
};

/// A sentence for people ("sPAM 2's response is below the feature noise", ...).
const char* calibrationFailureText(CalibrationFailure failure);

/// One frame of the designated target: its capture time and normalised position.
struct TimedFeature {
  std::int64_t frame_utime_us = 0;
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
};

class JacobianCalibrator {
 public:
  JacobianCalibrator(const CalibrationOptions& options, double max_pressure_kpa);

  /// Begins from the straight configuration at growth `alpha`.
  void start(std::int64_t now_us, double alpha);

  /// One step: `feature` is this step's new frame of the target, or nullptr (no new frame,
  /// or the target is not visible). Returns the set-points to command.
  const Pressures& step(std::int64_t now_us, const TimedFeature* feature);

  CalibrationPhase phase() const { return phase_; }
  CalibrationFailure failure() const { return failure_; }
  int failedSpam() const { return failed_spam_; }  // 0-based, -1 if not column-specific
  int levelIndex() const { return level_; }
  int levelCount() const { return 1 + 2 * kNumSpams * options_.strokes_per_spam; }
  const Pressures& setpoint() const { return setpoint_; }

  /// Valid when phase() == kDone.
  const CalibratedJacobian& result() const { return result_; }

 private:
  Pressures levelSetpoint(int level) const;
  void beginLevel(std::int64_t now_us, int level);
  bool addSample(const TimedFeature& feature);
  void finishLevel(std::int64_t now_us);
  void finish(std::int64_t now_us);
  bool checkColumns(const ImageJacobian& J, double noise);
  void fail(CalibrationFailure failure, int spam = -1);

  CalibrationOptions options_;
  double max_pressure_kpa_;
  CalibrationPhase phase_ = CalibrationPhase::kIdle;
  CalibrationFailure failure_ = CalibrationFailure::kNone;
  int failed_spam_ = -1;
  double alpha_ = 1.0;
  Pressures setpoint_ = Pressures::Zero();
  int level_ = 0;
  std::int64_t level_start_us_ = 0;
  std::int64_t last_seen_us_ = 0;
  // The settle window (ring buffer of the newest frames of the current level).
  std::array<std::int64_t, CalibrationOptions::kMaxWindowSamples> window_utime_{};
  std::array<Eigen::Vector2d, CalibrationOptions::kMaxWindowSamples> window_s_{};
  int window_count_ = 0;
  int window_next_ = 0;
  // Per level: the settled value and its residual sum of squares (noise).
  static constexpr int kMaxLevels = 1 + 2 * kNumSpams * 16;
  std::array<Eigen::Vector2d, kMaxLevels> levels_{};
  double residual_sum_squares_ = 0.0;
  int residual_dof_ = 0;
  CalibratedJacobian result_;
};

}  // namespace vine::servo
