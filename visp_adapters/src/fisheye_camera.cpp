#include "vine/visp/fisheye_camera.hpp"

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

#include <cmath>
#include <vector>

#include "vine/visp/camera.hpp"

namespace vine::visp {

FisheyeCamera::FisheyeCamera(const KannalaBrandtCamera& intrinsics)
    : intrinsics_(intrinsics),
      visp_(toVispCamera(intrinsics)),
      half_fov_rad_(0.5 * intrinsics.fov_deg * 3.14159265358979323846 / 180.0),
      cos_half_fov_(std::cos(half_fov_rad_)) {}

bool FisheyeCamera::project(const Eigen::Vector3d& p_Camera, Eigen::Vector2d& pixel_uv) const {
  if (!(p_Camera.z() > 0.0) || p_Camera.z() < cos_half_fov_ * p_Camera.norm()) return false;
  double u = 0.0, v = 0.0;
  vpMeterPixelConversion::convertPoint(visp_, p_Camera.x() / p_Camera.z(), p_Camera.y() / p_Camera.z(), u, v);
  pixel_uv = Eigen::Vector2d(u, v);
  return true;
}

bool FisheyeCamera::unproject(double u, double v, Eigen::Vector3d& ray_Camera) const {
  double x = 0.0, y = 0.0;
  vpPixelMeterConversion::convertPoint(visp_, u, v, x, y);
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  // Beyond theta = 90 deg ViSP's tan(theta) changes sign: the round trip below rejects it.
  const Eigen::Vector3d ray = Eigen::Vector3d(x, y, 1.0).normalized();
  Eigen::Vector2d back;
  if (!project(ray, back) || (back - Eigen::Vector2d(u, v)).norm() > 1e-6) return false;
  ray_Camera = ray;
  return true;
}

}  // namespace vine::visp
