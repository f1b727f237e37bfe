#pragma once
// The tip camera (vine::KannalaBrandtCamera) through ViSP: a Kannala-Brandt fisheye exactly as ViSP's vpCameraParameters
// (ProjWithKannalaBrandtDistortion) models it, so that the simulator, the tracker and the
// servo agree to the last bit on where a point appears. Projection goes through
// vpMeterPixelConversion and unprojection through vpPixelMeterConversion; the renderer
// precomputes one ray per pixel with unproject().
#include <Eigen/Core>
#include <visp3/core/vpCameraParameters.h>

#include "vine/kannala_brandt_camera.hpp"

namespace vine::visp {

class FisheyeCamera {
 public:
  /// Validates `intrinsics` (throws vine::InvalidInput naming the key); ViSP's parameters
  /// from vine::visp::toVispCamera.
  explicit FisheyeCamera(const KannalaBrandtCamera& intrinsics);

  const KannalaBrandtCamera& intrinsics() const { return intrinsics_; }
  const vpCameraParameters& visp() const { return visp_; }
  double halfFovRad() const { return half_fov_rad_; }

  /// Pixel (u, v) of a point in the camera frame: vpMeterPixelConversion of (X/Z, Y/Z).
  /// False when Z <= 0 or the point lies beyond half the field of view.
  bool project(const Eigen::Vector3d& p_Camera, Eigen::Vector2d& pixel_uv) const;

  /// Unit ray in the camera frame through pixel (u, v) (vpPixelMeterConversion). False
  /// outside the field of view (the black corners of a fisheye image), or where the
  /// projection of the ray does not return to (u, v) within 1e-6 px.
  bool unproject(double u, double v, Eigen::Vector3d& ray_Camera) const;

 private:
  KannalaBrandtCamera intrinsics_;
  vpCameraParameters visp_;
  double half_fov_rad_;
  double cos_half_fov_;
};

}  // namespace vine::visp
