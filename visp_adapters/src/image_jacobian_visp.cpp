#include "vine/visp/image_jacobian_visp.hpp"

#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/visual_features/vpFeaturePoint.h>

#include "vine/visp/eigen_conversions.hpp"

namespace vine::visp {

vpMatrix interactionMatrix(const Eigen::Vector2d& s, double depth_m) {
  vpFeaturePoint feature;
  feature.buildFrom(s.x(), s.y(), depth_m);
  return feature.interaction();
}

vpVelocityTwistMatrix cameraTwistFromTip(double beta_rad) {
  const vpRotationMatrix R_TipCam(vpThetaUVector(0.0, 0.0, beta_rad));
  return vpVelocityTwistMatrix(R_TipCam.inverse());
}

vpVelocityTwistMatrix tipTwistFromBase(const Eigen::Matrix3d& R_BaseTip) {
  vpRotationMatrix R_TipBase;
  for (unsigned int r = 0; r < 3; ++r) {
    for (unsigned int c = 0; c < 3; ++c) R_TipBase[r][c] = R_BaseTip(c, r);
  }
  return vpVelocityTwistMatrix(R_TipBase);
}

servo::ImageJacobian imageJacobian(const KinematicsModel& model, double alpha,
                                   const Pressures& pressures_kpa, const Eigen::Vector2d& s,
                                   double depth_m, double beta_rad) {
  const TipPose pose = model.tipPose(alpha, pressures_kpa);
  const vpMatrix J = toVisp(model.physicalJacobian(alpha, pressures_kpa));
  const vpMatrix J_s = interactionMatrix(s, depth_m) * cameraTwistFromTip(beta_rad) *
                       tipTwistFromBase(pose.R_BaseTip) * J;
  return toEigen(J_s).rightCols<3>();
}

}  // namespace vine::visp
