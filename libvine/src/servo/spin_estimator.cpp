#include "vine/servo/spin_estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/config_error.hpp"

namespace vine::servo {
namespace {

constexpr double kDifferenceStep = 0.02;  // central differences in k and in c [rad]

double wrapAngle(double angle_rad) {
  const double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  return wrapped <= -kPi ? wrapped + 2.0 * kPi : wrapped;
}

double imagePlaneAngle(const Eigen::Vector3d& g) { return std::atan2(g.y(), g.x()); }

}  // namespace

void SpinOptions::validate() const {
  if (!std::isfinite(unobservable_cone_rad) || unobservable_cone_rad < 0.0 ||
      unobservable_cone_rad >= 0.5 * kPi) {
    throw ConfigError("spin.unobservable_cone_deg", "must be in [0, 90)");
  }
  if (!std::isfinite(imu_timeout_s) || imu_timeout_s <= 0.0) {
    throw ConfigError("spin.imu_timeout_s", "must be finite and > 0");
  }
  if (!std::isfinite(bend_scale_forgetting) || bend_scale_forgetting <= 0.0 ||
      bend_scale_forgetting > 1.0) {
    throw ConfigError("spin.bend_scale_forgetting", "must be in (0, 1]");
  }
  if (!std::isfinite(max_bend_scale) || max_bend_scale < 1.0) {
    throw ConfigError("spin.max_bend_scale", "must be finite and >= 1");
  }
  if (!std::isfinite(bend_scale_prior_weight) || bend_scale_prior_weight <= 0.0) {
    throw ConfigError("spin.bend_scale_prior_weight", "must be finite and > 0");
  }
  if (!std::isfinite(max_droop_rad) || max_droop_rad < 0.0 || max_droop_rad >= 0.5 * kPi) {
    throw ConfigError("spin.max_droop_deg", "must be in [0, 90)");
  }
  if (!std::isfinite(droop_prior_weight) || droop_prior_weight <= 0.0) {
    throw ConfigError("spin.droop_prior_weight", "must be finite and > 0");
  }
}

GravityReference gravityReferenceAt(const Eigen::Matrix3d& R_BaseTip_calibration,
                                    const Eigen::Vector3d& gravity_Cam) {
  VINE_DEMAND(gravity_Cam.norm() > 0.0);
  GravityReference reference;
  reference.g_Cam0 = gravity_Cam.normalized();
  reference.g_Base = R_BaseTip_calibration * reference.g_Cam0;  // R_TipCam = I at beta = 0
  return reference;
}

double betaFromPredictedGravity(const Eigen::Vector3d& predicted_Tip,
                                const Eigen::Vector3d& gravity_Cam) {
  return wrapAngle(imagePlaneAngle(predicted_Tip) - imagePlaneAngle(gravity_Cam));
}

Eigen::Vector3d predictedGravityTip(const Eigen::Vector3d& g_Base,
                                    const Eigen::Matrix3d& R_BaseTip) {
  return R_BaseTip.transpose() * g_Base;
}

double eq50BetaRad(const Eigen::Vector3d& g_Cam0, const Eigen::Vector3d& gravity_Cam) {
  return betaFromPredictedGravity(g_Cam0, gravity_Cam);  // Eq. 50: g_Tip taken as g_Cam0
}

double modelAidedBetaRad(const Eigen::Vector3d& g_Base, const Eigen::Matrix3d& R_BaseTip,
                         const Eigen::Vector3d& gravity_Cam) {
  return betaFromPredictedGravity(predictedGravityTip(g_Base, R_BaseTip), gravity_Cam);
}

Eigen::Matrix3d scaledBend(const Eigen::Matrix3d& R_BaseTip, double k) {
  const Eigen::AngleAxisd bend(R_BaseTip);
  return Eigen::AngleAxisd(k * bend.angle(), bend.axis()).toRotationMatrix();
}

Eigen::Vector3d predictedGravityBentAndDrooped(const Eigen::Vector3d& g_Base,
                                               const Eigen::Matrix3d& R_BaseTip, double k,
                                               double droop_coefficient_rad, double alpha) {
  const Eigen::Matrix3d R_bent = scaledBend(R_BaseTip, k);
  const Eigen::Vector3d across = R_bent.col(2).cross(g_Base);  // h, |h| = cos(elevation)
  const double droop_rad = droop_coefficient_rad * alpha * alpha * alpha * across.norm();
  if (droop_rad == 0.0) return predictedGravityTip(g_Base, R_bent);
  // Turning z about z x g moves it toward g: a positive droop pitches the optical axis down.
  return predictedGravityTip(g_Base, Eigen::AngleAxisd(droop_rad, across.normalized()) * R_bent);
}

double opticalAxisElevationRad(const Eigen::Vector3d& g) {
  VINE_DEMAND(g.norm() > 0.0);
  return std::asin(std::clamp(-g.z() / g.norm(), -1.0, 1.0));
}

bool gravityObservable(const Eigen::Vector3d& g, double cone_rad) {
  // Off-axis angle > cone  <=>  |g_xy| > sin(cone) |g|.
  return g.head<2>().norm() > std::sin(cone_rad) * g.norm();
}

SpinEstimator::SpinEstimator(const SpinOptions& options) : options_(options) {
  options_.validate();
  estimate_.estimator = options_.estimator;
}

void SpinEstimator::setReference(const GravityReference& reference) {
  reference_ = reference;
  has_reference_ = true;
  bend_information_.setZero();
  estimate_ = SpinEstimate{};
  estimate_.estimator = options_.estimator;
  estimate_.held = false;
}

// The bend scale k alone (see the header): one Newton step on g_Tip(k)_z = g_Cam,z from the
// current k, weighed by (dg_z/dk)^2 in a recursive mean with forgetting and a weak prior at
// k = 1 (the model, where the elevation says nothing).
void SpinEstimator::updateBendScale(const Eigen::Vector3d& gravity_Cam,
                                    const Eigen::Matrix3d& R_BaseTip, double alpha) {
  estimate_.elevation_residual_rad =
      opticalAxisElevationRad(gravity_Cam) -
      opticalAxisElevationRad(predictedGravityTip(reference_.g_Base, R_BaseTip));
  if (options_.bend_check_droop) {
    updateBendScaleAndDroop(gravity_Cam, R_BaseTip, alpha);
    return;
  }
  const auto predicted_z = [&](double k) {
    return (scaledBend(R_BaseTip, k).transpose() * reference_.g_Base).z();
  };
  const double measured_z = gravity_Cam.normalized().z();
  const double k = estimate_.bend_scale;
  const double slope = (predicted_z(k + kDifferenceStep) - predicted_z(k - kDifferenceStep)) / (2.0 * kDifferenceStep);
  const double weight = slope * slope;
  const double k_sample =
      weight > 1e-12 ? std::clamp(k + (measured_z - predicted_z(k)) / slope, 0.0,
                                  options_.max_bend_scale)
                     : k;
  const double prior = options_.bend_scale_prior_weight;
  const double remembered = options_.bend_scale_forgetting * bend_information_(0, 0);
  estimate_.bend_scale = (remembered * k + weight * k_sample + prior * 1.0) /
                         (remembered + weight + prior);
  bend_information_(0, 0) = remembered + weight;
}

// With the droop coefficient c (spin.bend_check_droop): one Gauss-Newton step on
// g_Tip(k, c)_z = g_Cam,z from the current (k, c), as a recursive least squares with
// forgetting and weak priors at k = 1, c = 0:
//   (lambda A + J^T J + P) x_new = (lambda A + J^T J) x + J^T r + P x_prior,  A <- lambda A + J^T J,
// J = (dg_z/dk, dg_z/dc) by central differences, r the measured minus predicted g_z.
void SpinEstimator::updateBendScaleAndDroop(const Eigen::Vector3d& gravity_Cam,
                                            const Eigen::Matrix3d& R_BaseTip, double alpha) {
  const auto predicted_z = [&](double k, double c) {
    return predictedGravityBentAndDrooped(reference_.g_Base, R_BaseTip, k, c, alpha).z();
  };
  const Eigen::Vector2d x(estimate_.bend_scale, estimate_.droop_coefficient_rad);
  constexpr double h = kDifferenceStep;
  const Eigen::Vector2d J((predicted_z(x[0] + h, x[1]) - predicted_z(x[0] - h, x[1])) / (2.0 * h),
                          (predicted_z(x[0], x[1] + h) - predicted_z(x[0], x[1] - h)) / (2.0 * h));
  const double residual = gravity_Cam.normalized().z() - predicted_z(x[0], x[1]);
  const Eigen::Matrix2d prior = Eigen::Vector2d(options_.bend_scale_prior_weight, options_.droop_prior_weight).asDiagonal();
  const Eigen::Matrix2d information = options_.bend_scale_forgetting * bend_information_ + J * J.transpose();
  const Eigen::Vector2d x_new =
      (information + prior).ldlt().solve(information * x + J * residual + prior * Eigen::Vector2d(1.0, 0.0));
  estimate_.bend_scale = std::clamp(x_new[0], 0.0, options_.max_bend_scale);
  estimate_.droop_coefficient_rad = std::clamp(x_new[1], -options_.max_droop_rad, options_.max_droop_rad);
  bend_information_ = information;
}

Eigen::Vector3d SpinEstimator::predictedGravity(const Eigen::Vector3d& gravity_Cam,
                                                const Eigen::Matrix3d& R_BaseTip, double alpha) {
  switch (options_.estimator) {
    case SpinEstimatorKind::kModelAided: return predictedGravityTip(reference_.g_Base, R_BaseTip);
    case SpinEstimatorKind::kBendChecked:
      updateBendScale(gravity_Cam, R_BaseTip, alpha);
      return predictedGravityBentAndDrooped(reference_.g_Base, R_BaseTip, estimate_.bend_scale,
                                            estimate_.droop_coefficient_rad, alpha);
    case SpinEstimatorKind::kEq50:
    case SpinEstimatorKind::kNone: break;
  }
  return reference_.g_Cam0;
}

const SpinEstimate& SpinEstimator::update(const Eigen::Vector3d& gravity_Cam,
                                          const Eigen::Matrix3d& R_BaseTip, double alpha) {
  if (options_.estimator == SpinEstimatorKind::kNone || !has_reference_ ||
      !gravity_Cam.allFinite() || !(gravity_Cam.norm() > 0.0)) {
    hold();
    return estimate_;
  }
  const Eigen::Vector3d predicted_Tip = predictedGravity(gravity_Cam, R_BaseTip, alpha);
  estimate_.observable = gravityObservable(gravity_Cam, options_.unobservable_cone_rad) &&
                         gravityObservable(predicted_Tip, options_.unobservable_cone_rad);
  estimate_.held = !estimate_.observable;
  if (estimate_.observable) {
    estimate_.beta_rad = betaFromPredictedGravity(predicted_Tip, gravity_Cam);
  }
  return estimate_;
}

void SpinEstimator::hold() {
  estimate_.observable = false;
  estimate_.held = true;
}

namespace {

SpinOptions withEstimator(SpinOptions options, SpinEstimatorKind kind) {
  options.estimator = kind;
  return options;
}

}  // namespace

SpinEstimators::SpinEstimators(const SpinOptions& options)
    : in_use_(options.estimator),
      estimators_{SpinEstimator(withEstimator(options, SpinEstimatorKind::kEq50)),
                  SpinEstimator(withEstimator(options, SpinEstimatorKind::kModelAided)),
                  SpinEstimator(withEstimator(options, SpinEstimatorKind::kBendChecked))} {}

int SpinEstimators::kindIndex(SpinEstimatorKind kind) {
  VINE_DEMAND(kind != SpinEstimatorKind::kNone);
  return static_cast<int>(kind) - static_cast<int>(SpinEstimatorKind::kEq50);
}

std::array<SpinEstimate, SpinEstimators::kCount> SpinEstimators::all() const {
  std::array<SpinEstimate, kCount> estimates;
  for (int k = 0; k < kCount; ++k) estimates[k] = estimators_[k].estimate();
  return estimates;
}

void SpinEstimators::setReference(const GravityReference& reference) {
  for (SpinEstimator& e : estimators_) e.setReference(reference);
}

void SpinEstimators::update(const Eigen::Vector3d& gravity_Cam, const Eigen::Matrix3d& R_BaseTip, double alpha) {
  for (SpinEstimator& e : estimators_) e.update(gravity_Cam, R_BaseTip, alpha);
}

void SpinEstimators::hold() {
  for (SpinEstimator& e : estimators_) e.hold();
}

const SpinEstimate& SpinEstimators::inUse() const {
  return in_use_ == SpinEstimatorKind::kNone ? none_ : estimators_[kindIndex(in_use_)].estimate();
}

}  // namespace vine::servo
