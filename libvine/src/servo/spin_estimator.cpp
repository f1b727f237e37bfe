#include "vine/servo/spin_estimator.hpp"

#include <cmath>

#include "vine/angles.hpp"
#include "vine/demand.hpp"

namespace vine::servo {
namespace {

double wrapAngle(double angle_rad) {
  const double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  return wrapped <= -kPi ? wrapped + 2.0 * kPi : wrapped;
}

double imagePlaneAngle(const Eigen::Vector3d& g) { return std::atan2(g.y(), g.x()); }

}  // namespace

void SpinOptions::validate() const {
  if (!std::isfinite(unobservable_cone_rad) || unobservable_cone_rad < 0.0 ||
      unobservable_cone_rad >= 0.5 * kPi) {
    throw InvalidInput("spin.unobservable_cone_deg: must be in [0, 90)");
  }
  if (!std::isfinite(imu_timeout_s) || imu_timeout_s <= 0.0) {
    throw InvalidInput("spin.imu_timeout_s: must be finite and > 0");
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
  estimate_ = SpinEstimate{};
  estimate_.estimator = options_.estimator;
  estimate_.held = false;
}

const SpinEstimate& SpinEstimator::update(const Eigen::Vector3d& gravity_Cam,
                                          const Eigen::Matrix3d& R_BaseTip) {
  if (options_.estimator == SpinEstimatorKind::kNone || !has_reference_ ||
      !gravity_Cam.allFinite()) {
    hold();
    return estimate_;
  }
  const Eigen::Vector3d predicted_Tip =
      options_.estimator == SpinEstimatorKind::kModelAided
          ? predictedGravityTip(reference_.g_Base, R_BaseTip)
          : reference_.g_Cam0;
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

}  // namespace vine::servo
