#pragma once
// The tip camera in ViSP: vpCameraParameters with the Kannala-Brandt model (a 170 degree
// fisheye), and tracked pixels turned into the servo's feature in undistorted normalised
// coordinates through vpFeatureBuilder / vpPixelMeterConversion (Eq. 38 holds there, not in
// fisheye pixels). libvine's vine::normalisedFromPixel implements the same model for the
// servo's own use; tests/servo cross-checks the two. This is the one conversion from Vine's
// camera model (vine::KannalaBrandtCamera) to ViSP's.
#include <visp3/core/vpCameraParameters.h>

#include <Eigen/Core>
#include <cstdint>

#include "vine/kannala_brandt_camera.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::visp {

/// Validates (vine::InvalidInput naming the field) and converts (all five coefficients).
vpCameraParameters toVispCamera(const KannalaBrandtCamera& camera);
/// The same conversion without validation (for writing a file of any camera).
vpCameraParameters kannalaBrandtParameters(const KannalaBrandtCamera& camera);

/// vpFeatureBuilder::create(vpFeaturePoint, cam, vpImagePoint): pixel -> (x, y).
Eigen::Vector2d normalisedFromPixel(const vpCameraParameters& camera,
                                    const Eigen::Vector2d& uv_px);

/// vpMeterPixelConversion: (x, y) -> pixel.
Eigen::Vector2d pixelFromNormalized(const vpCameraParameters& camera, const Eigen::Vector2d& s);

/// A tracker's pixel measurement of target `target_id` as the servo's feature input.
servo::FeatureInput featureInputFromPixel(const vpCameraParameters& camera,
                                          const Eigen::Vector2d& uv_px, int target_id,
                                          std::int64_t sequence, std::int64_t frame_utime_us);

}  // namespace vine::visp
