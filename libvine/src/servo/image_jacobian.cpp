#include "vine/servo/image_jacobian.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::servo {

InteractionMatrix pointInteractionMatrix(const Eigen::Vector2d& s, double inverse_depth_per_m) {
  VINE_DEMAND(inverse_depth_per_m >= 0.0);
  const double x = s.x(), y = s.y(), iz = inverse_depth_per_m;
  InteractionMatrix L;
  L << -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,  //
      0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x;
  return L;
}

Eigen::Matrix3d rotationTipCam(double beta_rad) {
  const double c = std::cos(beta_rad), s = std::sin(beta_rad);
  Eigen::Matrix3d R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

Eigen::Matrix2d imagePlaneRotation(double beta_rad) {
  return rotationTipCam(beta_rad).topLeftCorner<2, 2>();
}

namespace {
TwistTransform blockRotation(const Eigen::Matrix3d& R) {
  TwistTransform V = TwistTransform::Zero();
  V.topLeftCorner<3, 3>() = R;
  V.bottomRightCorner<3, 3>() = R;
  return V;
}
}  // namespace

TwistTransform cameraTwistFromTip(double beta_rad) {
  return blockRotation(rotationTipCam(beta_rad).transpose());
}

TwistTransform tipTwistFromBase(const Eigen::Matrix3d& R_BaseTip) {
  return blockRotation(R_BaseTip.transpose());
}

FullImageJacobian fullImageJacobian(const InteractionMatrix& L, double beta_rad,
                                    const Eigen::Matrix3d& R_BaseTip, const PhysicalJacobian& J) {
  return L * cameraTwistFromTip(beta_rad) * tipTwistFromBase(R_BaseTip) * J;
}

ImageJacobian modelImageJacobian(const KinematicsModel& model, const ImageJacobianPoint& at) {
  const TipPose pose = model.tipPose(at.alpha, at.pressures_kpa);
  const PhysicalJacobian J = model.physicalJacobian(at.alpha, at.pressures_kpa);
  const InteractionMatrix L = pointInteractionMatrix(at.s, at.inverse_depth_per_m);
  return fullImageJacobian(L, at.beta_rad, pose.R_BaseTip, J).rightCols<3>();
}

ImageJacobian compensateSpin(const ImageJacobian& J_hat, double beta_rad) {
  return imagePlaneRotation(beta_rad).transpose() * J_hat;
}

Eigen::Vector3d bearingOf(const Eigen::Vector2d& s) {
  return Eigen::Vector3d(s.x(), s.y(), 1.0).normalized();
}

double bearingAngleRad(const Eigen::Vector2d& s_a, const Eigen::Vector2d& s_b) {
  // atan2(|a x b|, a . b): accurate for small and large angles alike.
  const Eigen::Vector3d a = bearingOf(s_a), b = bearingOf(s_b);
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Projection projectDirection(const Eigen::Matrix3d& R_BaseCam, const Eigen::Vector3d& d_Base) {
  const Eigen::Vector3d d_Cam = R_BaseCam.transpose() * d_Base;
  Projection out;
  out.visible = d_Cam.z() > 1e-9 * d_Cam.norm();
  if (out.visible) out.s = d_Cam.head<2>() / d_Cam.z();
  return out;
}

}  // namespace vine::servo
