#include "vine/visp/camera.hpp"

#include <visp3/core/vpImagePoint.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/visual_features/vpFeatureBuilder.h>
#include <visp3/visual_features/vpFeaturePoint.h>

#include <vector>

namespace vine::visp {

vpCameraParameters kannalaBrandtParameters(const KannalaBrandtCamera& c) {
  vpCameraParameters camera;
  camera.initProjWithKannalaBrandtDistortion(
      c.px, c.py, c.u0, c.v0, std::vector<double>(c.kb_coefficients.begin(), c.kb_coefficients.end()));
  return camera;
}

vpCameraParameters toVispCamera(const KannalaBrandtCamera& camera) {
  camera.validate();
  return kannalaBrandtParameters(camera);
}

Eigen::Vector2d normalisedFromPixel(const vpCameraParameters& camera,
                                    const Eigen::Vector2d& uv_px) {
  vpFeaturePoint feature;
  vpFeatureBuilder::create(feature, camera, vpImagePoint(uv_px.y(), uv_px.x()));  // (i, j)
  return {feature.get_x(), feature.get_y()};
}

Eigen::Vector2d pixelFromNormalized(const vpCameraParameters& camera, const Eigen::Vector2d& s) {
  double u = 0.0, v = 0.0;
  vpMeterPixelConversion::convertPoint(camera, s.x(), s.y(), u, v);
  return {u, v};
}

servo::FeatureInput featureInputFromPixel(const vpCameraParameters& camera,
                                          const Eigen::Vector2d& uv_px, int target_id,
                                          std::int64_t sequence, std::int64_t frame_utime_us) {
  servo::FeatureInput feature;
  feature.received = true;
  feature.sequence = sequence;
  feature.frame_utime_us = frame_utime_us;
  feature.target_id = target_id;
  feature.valid = true;
  feature.uv_px = uv_px;
  feature.s = normalisedFromPixel(camera, uv_px);
  return feature;
}

}  // namespace vine::visp
