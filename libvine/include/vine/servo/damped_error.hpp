#pragma once
// The damped feature error of Eq. 43 and the feature-rate estimate it needs.
//
//     e = Kp (s* - s) - Kd s_dot                                             (Eq. 43)
//
// Kp in 1/s and Kd >= 0 dimensionless, so e is a feature rate [1/s] that Eq. 44 asks J_s
// q_dot to produce. The damping term opposes the feature's motion (the paper prints "+ Kd
// s_dot"; with the error written s* - s only "-" damps: DESIGN.md section 3, and the
// second-order-plant test shows that this sign reduces overshoot). In the linearised loop
// s_dot = e the error obeys (1 + Kd) s_dot = Kp (s* - s); with first-order pressure dynamics
// of time constant tau it becomes tau s'' + (1 + Kd) s' + Kp s = Kp s*.
//
// s_dot comes from the frames' timestamps, never from frame counts:
//     s_dot_raw = (s_k - s_j) / (t_k - t_j)    (j the previous accepted frame)
// then a first-order low-pass with time constant T (a = 1 - exp(-(t_k - t_j) / T); T = 0
// is no filtering). A repeated frame (same timestamp, or older) changes nothing; a dropped
// frame just makes t_k - t_j longer. A gap longer than max_gap, a target switch or a
// re-acquisition resets the estimate (s_dot = 0 until two frames of the new track).
#include <Eigen/Core>
#include <cstdint>

namespace vine::servo {

struct FeatureRateOptions {
  double filter_time_constant_s = 0.05;  // T above; 0 = the raw difference
  double max_gap_s = 0.25;               // longer gaps restart the estimate

  /// Throws vine::InvalidInput naming the field ("rate.filter_time_constant_s").
  void validate() const;
};

class FeatureRateEstimator {
 public:
  explicit FeatureRateEstimator(const FeatureRateOptions& options = {});

  /// Feeds one frame (its capture time). Returns false (and changes nothing) if the frame is
  /// not newer than the last one accepted.
  bool update(std::int64_t frame_utime_us, const Eigen::Vector2d& s);

  /// Forgets the track: the next frame starts a new one (target switch, re-acquisition).
  void reset();

  /// The filtered s_dot [1/s]; zero until a track has two frames.
  const Eigen::Vector2d& rate() const { return rate_; }
  bool hasRate() const { return has_rate_; }
  bool hasSample() const { return has_sample_; }

 private:
  FeatureRateOptions options_;
  bool has_sample_ = false;
  bool has_rate_ = false;
  std::int64_t last_utime_us_ = 0;
  Eigen::Vector2d last_s_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d rate_ = Eigen::Vector2d::Zero();
};

struct Gains {
  double kp_per_s = 0.0;
  double kd = 0.0;
};

/// Eq. 43 with the damping sign above.
Eigen::Vector2d dampedError(const Eigen::Vector2d& s_desired, const Eigen::Vector2d& s,
                            const Eigen::Vector2d& s_dot, const Gains& gains);

}  // namespace vine::servo
