#pragma once
// Eq. 34 with ViSP's own tools: vpFeaturePoint's interaction matrix (Eq. 38) and
// vpVelocityTwistMatrix for cV_f (Eq. 36) and fV_n (Eq. 35). The reference that libvine's
// Eigen implementation (vine/servo/image_jacobian.hpp) is checked against.
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>

#include <Eigen/Core>

#include "vine/kinematics.hpp"
#include "vine/servo/image_jacobian.hpp"

namespace vine::visp {

/// ViSP needs a finite depth: a far target (Eq. 39) is taken at this depth.
inline constexpr double kFarTargetDepth_m = 1e12;

/// vpFeaturePoint::buildFrom(x, y, Z).interaction(): 2x6.
vpMatrix interactionMatrix(const Eigen::Vector2d& s, double depth_m);

/// cV_f: vpVelocityTwistMatrix of R_CamTip = Rz(beta)^T (no translation).
vpVelocityTwistMatrix cameraTwistFromTip(double beta_rad);

/// fV_n: vpVelocityTwistMatrix of R_TipBase = R_BaseTip^T (no translation).
vpVelocityTwistMatrix tipTwistFromBase(const Eigen::Matrix3d& R_BaseTip);

/// L cV_f fV_n J, pressure columns (Eq. 34), all in ViSP matrices.
servo::ImageJacobian imageJacobian(const KinematicsModel& model, double alpha,
                                   const Pressures& pressures_kpa, const Eigen::Vector2d& s,
                                   double depth_m, double beta_rad);

}  // namespace vine::visp
