#pragma once
// The empirical image Jacobian at start-up (Sec. IV-D, Eqs. 45-47), with strokes sized from
// what is measured and checked against hysteresis.
//
// From the straight configuration (p = 0: no pressure can go lower, so every stroke starts
// with an up-stroke) the state machine settles at these levels, sPAM i at a time, the sPAMs
// interleaved within each repetition r = 0..R-1 so that slow drift averages out:
//
//     rest:  p = 0                         the feature s0 and the noise at rest sigma
//     A_ir:  p = d_i e_i     (pre-load)    always approached from below (from p_i = 0)
//     B_ir:  p = 2 d_i e_i   (stroke top)  approached from below (from A_ir)
//     A_iR:  p = d_i e_i     once more, after the last repetition (the last return's end)
//
// Hysteresis. An sPAM's stiffness pressure follows its chamber pressure through a play (a
// band of width w; none at zero gauge, where a vented sPAM is slack). Every measured level is
// approached from the same side, from below, with the pre-load d_i past the play, so that
// the stiffness pressure is p - w/2 at every level and a stroke A -> B moves it by exactly
// d_i: the play cancels. The return strokes B_ir -> A_i(r+1) come back to the pre-load from
// below too (through p_i = 0 while the other sPAMs stroke). Strokes that started at 0 (the
// paper's, and this file's before) lose w/2 of every up-stroke: with 0.5 kPa strokes against
// 0.4 kPa of play the Jacobian read about 40 % of the truth.
//
// Stroke size. d_i starts where the model (at this length, far target, Eq. 39) predicts a
// response of 2 x min_response_to_noise x sigma, at least delta_kpa; after sPAM i's first
// pair, d_i grows (by at most max_stroke_growth per try, through a dip back to 0) while the
// measured up-stroke |s(B) - s(A)| is below min_response_to_noise x sigma (or min_response),
// or while the pre-load moved the feature by less than min_preload_response of a stroke
// (the pre-load is inside the play). Once every column is measured, a column below
// min_column_ratio x the strongest whose stroke can still grow grows likewise, and all the
// strokes are measured again (a body resting on a table sticks for small strokes and answers
// larger ones: Sec. VI's contact). No level exceeds the largest the pressure limit and
// max_bend_deg (the model's bend at this length) allow (StrokePlan); at that limit it refuses.
//
// Each level waits min_settle_wait_s, then fits s(t) = s_level + s_dot (t - t_mean) to the
// last window_samples frames (their own timestamps); settled when |s_dot| <
// settle_speed_per_s, refused after settle_timeout_s. The level is the window mean; the
// residual scatter about the line estimates the per-frame feature noise. Column i is the
// least-squares fit over sPAM i's up-strokes U_ir = s(B_ir) - s(A_ir) (dq = +d_i) and returns
// R_ir = s(A_i(r+1)) - s(B_ir) (dq = -d_i) (Eqs. 46-47 generalised to several strokes):
//
//     J_hat^(i) = sum_r (U_ir - R_ir) / (2 R d_i),     J_hat = [J^(1) J^(2) J^(3)]   (Eq. 45)
//
// The target lost. A stroke can carry a near target out of the tracker's view (the bend turns
// the camera away from it), and a target can be hidden for a moment. Not seen for
// target_lost_timeout_s, the calibrator goes back to straight (where the target was seen at
// rest) and waits for it up to reacquire_timeout_s. If the loss came at one of sPAM i's stroke
// levels, that sPAM's largest level becomes half the level it was lost at (view_limited: the
// stroke can no longer grow to where the target left the view). Then it measures everything
// again from the rest level. Lost more than max_target_losses times: refused.
//
// Refusals (no Jacobian; a code, failedSpam() and a sentence, failureSentence()), in this
// order: the target lost for good (not seen again within reacquire_timeout_s, or lost more
// than max_target_losses times); a level that does not settle;
// a response below the noise at the largest stroke; a column below min_column_ratio x the
// largest (a dead or disconnected sPAM); a pre-load still inside the play at the largest
// stroke; repeats that disagree (max_r,r' |U_ir - U_ir'| or the same of the returns above
// max_repeat_disagreement x |J^(i)| d_i + 3 sigma_diff) or up and return strokes that do
// (|mean U_i + mean R_i| above max_up_return_disagreement x |J^(i)| d_i + 3 sigma_diff), with
// sigma_diff = 2 sigma / sqrt(window_samples) the noise of a difference of two strokes;
// near-degenerate columns (sigma_2 / sigma_1 below min_singular_value_ratio); and, if
// required, columns that do not positively span the image plane (J_hat's null vector, the
// co-contraction, must have all components of one sign: otherwise some directions cannot be
// reached from the straight robot with pressures >= 0).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "vine/kinematics.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::servo {

struct CalibrationOptions {
  // Strokes, sized from what is measured.
  double delta_kpa = 0.5;             // the first and smallest stroke (and pre-load) d_i
  int strokes_per_spam = 2;           // up-strokes per sPAM, each with its return stroke
  double min_response_to_noise = 10.0;  // each up-stroke |J^(i)| d_i >= this x the noise at rest
  double min_response = 1e-3;         // ... and >= this (normalised units, ~0.06 deg)
  double max_bend_deg = 15.0;         // no level bends the model further (at this length)
  double max_stroke_growth = 4.0;     // a too small stroke grows at most this factor per try
  // Hysteresis checks.
  double min_preload_response = 0.3;  // the pre-load from 0 moves >= this x an up-stroke
  double max_repeat_disagreement = 0.2;     // of |J^(i)| d_i, between repeats
  double max_up_return_disagreement = 0.2;  // of |J^(i)| d_i, mean up vs mean return
  // Settling.
  double min_settle_wait_s = 0.6;     // after each new level, before settle detection
  double settle_speed_per_s = 0.01;   // |fitted s_dot| threshold [1/s] (~0.6 deg/s)
  int window_samples = 15;            // frames per settle window (<= kMaxWindowSamples)
  double settle_timeout_s = 8.0;      // per level
  double target_lost_timeout_s = 0.5;  // not seen this long: a loss (back to straight, wait)
  double reacquire_timeout_s = 5.0;   // after a loss, not seen again within this: refused
  int max_target_losses = 3;          // lost more often than this: refused
  // The columns.
  double min_column_ratio = 0.25;     // each |J^(i)| >= this x the largest
  double min_singular_value_ratio = 0.2;
  bool require_positive_span = true;
  // Around the strokes (the servo controller and node).
  bool hold_growth = true;            // the servo holds growth (VINE_GROWTH_CMD) while it strokes
  int retries_at_once = 1;            // after a refusal, calibrate again at once this many times
  double retry_after_growth_alpha = 0.1;  // then, calibrate again once alpha grew
                                          // by this much (0: only on the operator's recalibrate)

  static constexpr int kMaxWindowSamples = 64;
  static constexpr int kMaxStrokesPerSpam = 16;

  /// Throws vine::InvalidInput naming the field ("calibration.delta_kpa").
  void validate(double max_pressure_kpa) const;
};

/// What the kinematic model predicts for the strokes at the calibration's length, per sPAM:
/// the image response per kPa (|column i| of the far-target J_s at the straight robot,
/// Eq. 39; 0 if unknown: start from delta_kpa) and the largest level that the pressure limit
/// and max_bend_deg allow (bend_limited: the bend set it).
struct StrokePlan {
  std::array<double, kNumSpams> response_per_kpa{};
  std::array<double, kNumSpams> max_level_kpa{};
  std::array<bool, kNumSpams> bend_limited{};
  std::array<bool, kNumSpams> view_limited{};  // halved after the target left the view there
};

/// The plan from the model at growth alpha (the bend of one sPAM's level, by bisection).
StrokePlan planStrokes(const KinematicsModel& model, double alpha, const CalibrationOptions& options,
                       double max_pressure_kpa);

/// Without a model: no predicted response, every level up to the pressure limit.
StrokePlan pressureLimitedPlan(double max_pressure_kpa);

/// A calibrated Jacobian and the conditions it holds for.
struct CalibratedJacobian {
  ImageJacobian D_p_s = ImageJacobian::Zero();  // J_hat at beta = 0 [1/kPa]
  double alpha = 1.0;                           // growth at calibration
  Pressures pressures_kpa = Pressures::Zero();  // the base set-point (straight)
  std::int64_t utime_us = 0;                    // when it finished
  Eigen::Vector2d s0 = Eigen::Vector2d::Zero(); // the feature at the base level
  double feature_noise = 0.0;                   // per-frame feature noise (normalised)
  double delta_kpa = 0.0;                       // the largest stroke of the three
  int strokes_per_spam = 0;
  std::optional<Eigen::Vector3d> gravity_Cam;   // IMU gravity at the end (beta = 0 reference)
};

/// What the strokes measured (for status, reports and refusals), per sPAM.
struct CalibrationDiagnostics {
  double noise_at_rest = 0.0;            // sigma from the rest level's window (normalised)
  Pressures stroke_kpa = Pressures::Zero();  // d_i used (the pre-load; the stroke top is 2 d_i)
  std::array<int, kNumSpams> tries{};    // first pairs measured (1 + stroke growths)
  Pressures up_response = Pressures::Zero();       // |mean U_i|
  Pressures preload_response = Pressures::Zero();  // (s(A) - s0) . U / |U|^2, first pair
  Pressures repeat_disagreement = Pressures::Zero();     // of |J^(i)| d_i
  Pressures up_return_disagreement = Pressures::Zero();  // of |J^(i)| d_i
  int target_losses = 0;                 // times the target was lost and the strokes restarted
  std::array<bool, kNumSpams> view_limited{};  // a loss at its strokes bounds the sPAM's levels
  std::array<int, kNumSpams> bend_bound_doublings{};  // it bent less than the model there (a wider bound)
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
  kPreloadInsidePlay,
  kRepeatsDisagree,
  kUpReturnDisagree,
};

/// A short sentence for people per code ("an sPAM's response is below the feature noise",
/// ...); JacobianCalibrator::failureSentence() says which sPAM and by how much.
const char* calibrationFailureText(CalibrationFailure failure);

/// One frame of the designated target: its capture time and normalised position.
struct TimedFeature {
  std::int64_t frame_utime_us = 0;
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
};

class JacobianCalibrator {
 public:
  JacobianCalibrator(const CalibrationOptions& options, double max_pressure_kpa);

  /// Begins from the straight configuration at growth `alpha`; `plan` bounds and seeds the
  /// strokes (planStrokes from the model; without one, pressureLimitedPlan).
  void start(std::int64_t now_us, double alpha, const StrokePlan& plan);
  void start(std::int64_t now_us, double alpha) { start(now_us, alpha, pressureLimitedPlan(max_pressure_kpa_)); }

  /// One step: `feature` is this step's new frame of the target, or nullptr (no new frame,
  /// or the target is not visible). Returns the set-points to command.
  const Pressures& step(std::int64_t now_us, const TimedFeature* feature);

  CalibrationPhase phase() const { return phase_; }
  CalibrationFailure failure() const { return failure_; }
  int failedSpam() const { return failed_spam_; }  // 0-based, -1 if not column-specific
  /// Why it refused, with the sPAM (1-based, as people count) and the numbers; "ok" or
  /// "calibrating" otherwise.
  const char* failureSentence() const { return sentence_.data(); }
  int levelIndex() const { return levels_done_; }
  const Pressures& setpoint() const { return setpoint_; }
  const CalibrationDiagnostics& diagnostics() const { return diagnostics_; }

  /// Valid when phase() == kDone.
  const CalibratedJacobian& result() const { return result_; }

 private:
  enum class LevelKind : std::uint8_t { kRest, kPreload, kStrokeTop, kDip };
  struct Level {
    LevelKind kind = LevelKind::kRest;
    int spam = 0;
    int repetition = 0;
  };

  Pressures levelSetpoint(const Level& level) const;
  void beginLevel(std::int64_t now_us, const Level& level);
  void loseTarget(std::int64_t now_us);
  void waitForTarget(std::int64_t now_us, const TimedFeature* feature);
  bool addSample(const TimedFeature& feature, Eigen::Vector2d& settled);
  void finishLevel(std::int64_t now_us, const Eigen::Vector2d& value);
  double neededResponse() const;
  void chooseFirstStrokes();
  bool firstPairIsGood(int spam);
  Level nextAfterStrokeTop(int spam, int repetition) const;
  void finish(std::int64_t now_us);
  Eigen::Vector2d upStroke(int spam, int repetition) const;
  Eigen::Vector2d returnStroke(int spam, int repetition) const;
  bool checkConsistency(int spam, const ImageJacobian& J, double noise);
  bool checkColumns(const ImageJacobian& J);
  bool restartWithWeakColumnsGrown(std::int64_t now_us, const ImageJacobian& J);
  bool growStroke(int spam, double wanted_kpa, bool bends_less_than_model);
  bool doubleBendBound(int spam);
  bool checkPreloads();
  const char* strokeLimitName(int spam) const;
  void fail(CalibrationFailure failure, int spam = -1);
  /// fail() with a printf-formatted sentence.
  void refuse(CalibrationFailure failure, int spam, const char* format, ...)
      __attribute__((format(printf, 4, 5)));

  CalibrationOptions options_;
  double max_pressure_kpa_;
  CalibrationPhase phase_ = CalibrationPhase::kIdle;
  CalibrationFailure failure_ = CalibrationFailure::kNone;
  int failed_spam_ = -1;
  std::array<char, 320> sentence_{};
  double alpha_ = 1.0;
  StrokePlan plan_;
  Pressures stroke_kpa_ = Pressures::Zero();
  Pressures setpoint_ = Pressures::Zero();
  Level level_;
  int levels_done_ = 0;
  std::int64_t level_start_us_ = 0;
  std::int64_t last_seen_us_ = 0;
  bool waiting_for_target_ = false;  // after a loss, straight until the target is seen again
  std::int64_t lost_at_us_ = 0;
  // The settle window (ring buffer of the newest frames of the current level).
  std::array<std::int64_t, CalibrationOptions::kMaxWindowSamples> window_utime_{};
  std::array<Eigen::Vector2d, CalibrationOptions::kMaxWindowSamples> window_s_{};
  int window_count_ = 0;
  int window_next_ = 0;
  double last_window_noise_ = 0.0;  // the scatter of the last settled window
  // The settled levels: rest (and the last dip), pre-loads A[i][r] (r = 0..R), tops B[i][r].
  Eigen::Vector2d rest_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d zero_ = Eigen::Vector2d::Zero();
  static constexpr int kMaxR = CalibrationOptions::kMaxStrokesPerSpam;
  std::array<std::array<Eigen::Vector2d, kMaxR + 1>, kNumSpams> preload_{};
  std::array<std::array<Eigen::Vector2d, kMaxR>, kNumSpams> top_{};
  double residual_sum_squares_ = 0.0;
  int residual_dof_ = 0;
  CalibrationDiagnostics diagnostics_;
  CalibratedJacobian result_;
};

}  // namespace vine::servo
