#pragma once
// The image Jacobian refined while servoing: recursive least squares with
// forgetting on the feature's motion between frames, started from the calibrated J_hat
// (Eqs. 45-47) and reset by every recalibration.
//
// Frame: the calibration's, beta = 0 (Eq. 51 turns it into the camera's). Each frame k
// gives the feature in that frame, s_k^0 = R2(beta_k) s_k (the inverse of Eq. 51's
// rotation, so that a camera spin between frames is not read as a response to pressure),
// the measured pressures p_k and alpha_k. Between an anchor frame a and the frame k:
//
//     ds = s_k^0 - s_a^0 ~= J_hat dp + j_alpha dalpha,      dp = p_k - p_a, dalpha = alpha_k - alpha_a
//
// The growth column j_alpha (Secs. IV-B: bending grows with length at fixed pressure;
// parallax) is estimated with the pressure columns but never used by the law: it only keeps
// growth out of J_hat. Regressor phi = (dp [kPa], dalpha / alpha_scale), theta = [J_hat,
// j_alpha alpha_scale] (2x4), one covariance P (4x4) shared by both rows (same regressor):
//
//     K = P phi / (lambda + phi^T P phi),   theta += (ds - theta phi) K^T,
//     P = (P - K phi^T P) / lambda           (lambda: forgetting, per update)
//
// Only with enough excitation: an update is made when |dp| since the anchor reaches
// min_excitation_kpa (a longer baseline than one frame, so the feature noise is small
// against the response), then the anchor moves to k. The anchor restarts (no update) when
// the track is interrupted (target switch, loss, re-acquisition) or the anchor is older than
// max_anchor_age_s (the target and the scene drift). Bounded per step: the change of J_hat
// is scaled down to at most max_step_fraction |J_hat| (Frobenius), and a J_hat whose
// sigma_2 / sigma_1 would fall below min_singular_value_ratio is refused (the law needs
// rank 2). P is scaled down when a variance exceeds max_covariance (no wind-up when the
// excitation is poor in some direction).
#include <Eigen/Core>
#include <cstdint>

#include "vine/kinematics.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::servo {

struct OnlineJacobianOptions {
  bool enabled = false;               // false: the calibrated J_hat stays fixed
  double forgetting = 0.9;            // lambda per update, in (0, 1]
  double min_excitation_kpa = 0.15;   // |dp| since the anchor that triggers an update
  double max_anchor_age_s = 1.5;      // an older anchor restarts without an update
  double max_step_fraction = 0.1;     // |change of J_hat| <= this x |J_hat| per update
  double min_singular_value_ratio = 0.1;  // of an updated J_hat, else the update is refused
  double initial_covariance_per_kpa2 = 20.0;  // P's pressure block at a reset [1/kPa^2]
  double max_covariance_per_kpa2 = 100.0;    // cap on P's diagonal
  double alpha_scale = 0.05;          // dalpha in units of this (the growth regressor's scale)

  /// Throws vine::InvalidInput naming the field ("online_jacobian.forgetting: ...").
  void validate() const;
};

/// One frame of what the estimator sees.
struct OnlineJacobianSample {
  std::int64_t utime_us = 0;
  Eigen::Vector2d s = Eigen::Vector2d::Zero();  // normalised, camera frame
  double beta_rad = 0.0;                        // the spin estimate at that frame
  Pressures pressures_kpa = Pressures::Zero();  // measured
  double alpha = 1.0;
};

class OnlineJacobian {
 public:
  explicit OnlineJacobian(const OnlineJacobianOptions& options = {});

  /// Starts from a (re)calibrated J_hat at alpha_ref: the covariance and the anchor reset.
  void reset(const ImageJacobian& calibrated, double alpha_ref);

  /// The track was interrupted: the next sample is a new anchor (no update from it).
  void restartAnchor() { has_anchor_ = false; }

  /// Feeds one frame; returns true if J_hat was updated.
  bool update(const OnlineJacobianSample& sample);

  /// The current J_hat (beta = 0 frame) [1/kPa], and the alpha at its last update (the
  /// length-aware gain schedule's reference: J_hat describes the plant there).
  const ImageJacobian& jacobian() const { return jacobian_; }
  double alphaRef() const { return alpha_ref_; }
  int updates() const { return updates_; }
  int refusals() const { return refusals_; }

 private:
  OnlineJacobianOptions options_;
  ImageJacobian jacobian_ = ImageJacobian::Zero();
  Eigen::Vector2d growth_column_ = Eigen::Vector2d::Zero();  // j_alpha alpha_scale
  Eigen::Matrix4d covariance_ = Eigen::Matrix4d::Identity();
  double alpha_ref_ = 1.0;
  bool has_anchor_ = false;
  OnlineJacobianSample anchor_;
  Eigen::Vector2d anchor_s0_ = Eigen::Vector2d::Zero();
  int updates_ = 0;
  int refusals_ = 0;
};

/// s in the calibration's frame (beta = 0): R2(beta) s, the inverse of Eq. 51's R2(beta)^T.
Eigen::Vector2d featureInCalibrationFrame(const Eigen::Vector2d& s, double beta_rad);

}  // namespace vine::servo
