#include "vine/servo/online_jacobian.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "vine/config_error.hpp"

namespace vine::servo {
namespace {

void requireIn(double value, double low, double high, bool low_open, const char* key, const char* problem) {
  const bool above = low_open ? value > low : value >= low;
  if (!std::isfinite(value) || !above || value > high) throw ConfigError(key, problem);
}

// sigma_2 / sigma_1 of a 2x3 matrix (0 for the zero matrix).
double singularValueRatio(const ImageJacobian& J) {
  const Eigen::Vector2d sigma = Eigen::JacobiSVD<ImageJacobian>(J).singularValues();
  return sigma[0] > 0.0 ? sigma[1] / sigma[0] : 0.0;
}

}  // namespace

void OnlineJacobianOptions::validate() const {
  requireIn(forgetting, 0.0, 1.0, true, "online_jacobian.forgetting", "must be in (0, 1]");
  requireIn(min_excitation_kpa, 0.0, HUGE_VAL, true,
            "online_jacobian.min_excitation_kpa", "must be finite and > 0");
  requireIn(max_anchor_age_s, 0.0, HUGE_VAL, true,
            "online_jacobian.max_anchor_age_s", "must be finite and > 0");
  requireIn(max_step_fraction, 0.0, 1.0, true,
            "online_jacobian.max_step_fraction", "must be in (0, 1]");
  requireIn(min_singular_value_ratio, 0.0, 1.0, false,
            "online_jacobian.min_singular_value_ratio", "must be in [0, 1]");
  requireIn(initial_covariance_per_kpa2, 0.0, HUGE_VAL, true,
            "online_jacobian.initial_covariance_per_kpa2", "must be finite and > 0");
  requireIn(max_covariance_per_kpa2, initial_covariance_per_kpa2, HUGE_VAL, false,
            "online_jacobian.max_covariance_per_kpa2", "must be finite and >= "
            "initial_covariance_per_kpa2");
  requireIn(alpha_scale, 0.0, HUGE_VAL, true,
            "online_jacobian.alpha_scale", "must be finite and > 0");
}

Eigen::Vector2d featureInCalibrationFrame(const Eigen::Vector2d& s, double beta_rad) {
  return imagePlaneRotation(beta_rad) * s;
}

OnlineJacobian::OnlineJacobian(const OnlineJacobianOptions& options) : options_(options) {
  options_.validate();
}

void OnlineJacobian::reset(const ImageJacobian& calibrated, double alpha_ref) {
  VINE_DEMAND(calibrated.allFinite() && std::isfinite(alpha_ref) && alpha_ref > 0.0);
  jacobian_ = calibrated;
  growth_column_.setZero();
  covariance_ = options_.initial_covariance_per_kpa2 * Eigen::Matrix4d::Identity();
  alpha_ref_ = alpha_ref;
  has_anchor_ = false;
  updates_ = refusals_ = 0;
}

bool OnlineJacobian::update(const OnlineJacobianSample& sample) {
  const bool finite = sample.s.allFinite() && std::isfinite(sample.beta_rad) &&
                      sample.pressures_kpa.allFinite() && std::isfinite(sample.alpha);
  if (!finite) {
    has_anchor_ = false;
    return false;
  }
  const Eigen::Vector2d s0 = featureInCalibrationFrame(sample.s, sample.beta_rad);
  const double age_s = 1e-6 * static_cast<double>(sample.utime_us - anchor_.utime_us);
  if (!has_anchor_ || age_s > options_.max_anchor_age_s || age_s <= 0.0) {
    anchor_ = sample;
    anchor_s0_ = s0;
    has_anchor_ = true;
    return false;
  }
  const Eigen::Vector3d dp = sample.pressures_kpa - anchor_.pressures_kpa;
  if (dp.norm() < options_.min_excitation_kpa) return false;  // not enough excitation yet

  Eigen::Vector4d phi;
  phi << dp, (sample.alpha - anchor_.alpha) / options_.alpha_scale;
  const Eigen::Vector2d ds = s0 - anchor_s0_;
  anchor_ = sample;
  anchor_s0_ = s0;

  Eigen::Matrix<double, 2, 4> theta;
  theta << jacobian_, growth_column_;
  const Eigen::Vector4d P_phi = covariance_ * phi;
  const double lambda = options_.forgetting;
  const Eigen::Vector4d gain = P_phi / (lambda + phi.dot(P_phi));
  Eigen::Matrix<double, 2, 4> change = (ds - theta * phi) * gain.transpose();
  // Bounded per step (the pressure block; the growth column follows the same scale).
  const double limit = options_.max_step_fraction * jacobian_.norm();
  const double size = change.leftCols<3>().norm();
  if (size > limit) change *= limit / size;
  const ImageJacobian candidate = jacobian_ + change.leftCols<3>();
  if (!candidate.allFinite() || singularValueRatio(candidate) < options_.min_singular_value_ratio) {
    ++refusals_;
    return false;
  }
  jacobian_ = candidate;
  growth_column_ += change.col(3);
  covariance_ = (covariance_ - gain * P_phi.transpose()) / lambda;
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  // No wind-up: scale P (keeping it positive semi-definite) so that no variance exceeds the cap.
  const double largest = covariance_.diagonal().maxCoeff();
  if (largest > options_.max_covariance_per_kpa2) {
    covariance_ *= options_.max_covariance_per_kpa2 / largest;
  }
  alpha_ref_ = sample.alpha;
  ++updates_;
  return true;
}

}  // namespace vine::servo
