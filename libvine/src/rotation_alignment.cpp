#include "vine/rotation_alignment.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "vine/demand.hpp"

namespace vine {

RotationAlignment alignDirections(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  if (a.size() != b.size() || a.size() < 2) throw InvalidInput("poses: need at least 2 pairs of directions");
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  // attitude profile matrix sum a_k b_k^T
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].norm() < 1e-9 || b[k].norm() < 1e-9) throw InvalidInput("poses: row " + std::to_string(k + 1) + " has a zero vector");
    B += a[k].normalized() * b[k].normalized().transpose();
  }
  B /= static_cast<double>(a.size());
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  RotationAlignment result;
  result.smallest_singular = svd.singularValues()[1];  // second: two independent directions needed
  if (result.smallest_singular < 0.02) {
    throw InvalidInput("poses: the directions do not span two dimensions (all poses alike): "
                       "tilt the robot differently between poses");
  }
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1.0 : -1.0;  // a proper rotation
  result.R_AB = svd.matrixU() * M * svd.matrixV().transpose();
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double c = std::clamp(a[k].normalized().dot(result.R_AB * b[k].normalized()), -1.0, 1.0);
    sum_sq += std::acos(c) * std::acos(c);
  }
  result.rms_angle_rad = std::sqrt(sum_sq / a.size());
  return result;
}

}  // namespace vine
