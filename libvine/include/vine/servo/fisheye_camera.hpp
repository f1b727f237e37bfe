#pragma once
// The Kannala-Brandt fisheye model (a 170 degree tip camera) between fisheye pixels and
// undistorted normalised coordinates, the same equations as ViSP's
// vpCameraParameters::ProjWithKannalaBrandtDistortion (vine::visp cross-checks them):
//
//   normalised -> pixel:  r = |(x, y)|, theta = atan(r),
//                         r_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//                         (u, v) = (u0 + px x r_d / r, v0 + py y r_d / r)
//   pixel -> normalised:  r_d = |((u - u0)/px, (v - v0)/py)|, theta from r_d by Newton,
//                         (x, y) = (x_d, y_d) tan(theta) / r_d
//
// libvine needs it only to place the desired feature s* (configured in pixels) and to
// report errors in pixels; trackers convert with ViSP (vpPixelMeterConversion).
#include <Eigen/Core>
#include <array>

namespace vine::servo {

struct KannalaBrandtIntrinsics {
  // A 640x480, 170 degree equidistant fisheye (r_d = theta: 85 deg at 320 px).
  double px = 215.7;
  double py = 215.7;
  double u0 = 320.0;
  double v0 = 240.0;
  std::array<double, 4> k{0.0, 0.0, 0.0, 0.0};  // k1..k4

  /// Throws vine::InvalidInput naming the field ("camera.px", "camera.k[2]") if a focal
  /// length is not finite and positive or any other value is not finite.
  void validate() const;
};

/// Fisheye pixel of a normalised point (r -> infinity, i.e. 90 deg off axis, stays finite).
Eigen::Vector2d pixelFromNormalized(const KannalaBrandtIntrinsics& camera,
                                    const Eigen::Vector2d& s);

/// Normalised point of a fisheye pixel (the field of view is limited below 90 deg off axis).
Eigen::Vector2d normalizedFromPixel(const KannalaBrandtIntrinsics& camera,
                                    const Eigen::Vector2d& uv_px);

}  // namespace vine::servo
