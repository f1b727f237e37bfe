#pragma once
// Wahba's problem: the rotation R_AB that best maps unit directions measured in frame B onto
// the same directions measured in frame A (min sum w_k |a_k - R b_k|^2), by the SVD
// (Markley 1988). Used by `vine imu align` (gravity seen by the IMU against gravity in the
// camera frame over several static poses).
#include <Eigen/Core>
#include <vector>

namespace vine {

struct RotationAlignment {
  Eigen::Matrix3d R_AB = Eigen::Matrix3d::Identity();
  double rms_angle_rad = 0.0;      // residual angle between a_k and R b_k
  double smallest_singular = 0.0;  // of the attitude profile matrix, after normalisation
};

/// Throws vine::InvalidInput if fewer than 2 pairs, a zero vector, or the directions do not
/// span two dimensions (rotation about their common axis unobservable).
RotationAlignment alignDirections(const std::vector<Eigen::Vector3d>& a_in_A,
                                  const std::vector<Eigen::Vector3d>& b_in_B);

}  // namespace vine
