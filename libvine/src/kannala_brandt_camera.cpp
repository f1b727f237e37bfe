#include "vine/kannala_brandt_camera.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/angles.hpp"
#include "vine/config_error.hpp"

namespace vine {
namespace {

[[noreturn]] void fail(const std::string& key, const std::string& problem) {
  throw ConfigError(key, problem);
}

void requireFinite(double value, const std::string& key) {
  if (!std::isfinite(value)) fail(key, "must be finite");
}

void requirePositive(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0) fail(key, "must be finite and > 0");
}

}  // namespace

void KannalaBrandtCamera::validate() const {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) fail("image_width", "image size must be in 16..4096");
  requirePositive(px, "px");
  requirePositive(py, "py");
  requireFinite(u0, "u0");
  requireFinite(v0, "v0");
  for (double k : kb_coefficients) requireFinite(k, "kb_coefficients");
  if (!(fov_deg > 0.0 && fov_deg < 180.0)) fail("fov_deg", "must be in (0, 180): ViSP's model needs Z > 0");
  requirePositive(rate_hz, "rate_hz");
  requirePositive(exposure, "exposure");
  // r_d(theta) must increase over the field of view, or unprojection is ambiguous.
  const double half_fov = 0.5 * fov_deg * kPi / 180.0;
  for (int i = 1; i <= 100; ++i) {
    double slope = 0.0;
    distortedRadius(*this, half_fov * i / 100.0, &slope);
    if (slope <= 0.0) fail("kb_coefficients", "r_d(theta) must increase up to fov_deg / 2");
  }
}

double distortedRadius(const KannalaBrandtCamera& camera, double theta, double* derivative) {
  const std::array<double, 5>& k = camera.kb_coefficients;
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
  if (derivative) {
    *derivative = 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
  }
  return theta * poly;
}

Eigen::Vector2d pixelFromNormalized(const KannalaBrandtCamera& camera, const Eigen::Vector2d& s) {
  const double r = s.norm();
  const double scale = r < 1e-300 ? 1.0 : distortedRadius(camera, std::atan(r), nullptr) / r;
  return {camera.u0 + camera.px * s.x() * scale, camera.v0 + camera.py * s.y() * scale};
}

Eigen::Vector2d normalisedFromPixel(const KannalaBrandtCamera& camera,
                                    const Eigen::Vector2d& uv_px) {
  const Eigen::Vector2d d((uv_px.x() - camera.u0) / camera.px,
                          (uv_px.y() - camera.v0) / camera.py);
  const double r_d = d.norm();
  if (r_d < 1e-12) return d;  // tan(theta) / r_d -> 1
  // Newton on r_d(theta) = r_d from theta = r_d, as ViSP does (at most 20 steps).
  double theta = std::min(r_d, 0.5 * kPi - 1e-6);
  for (int iteration = 0; iteration < 20; ++iteration) {
    double slope = 0.0;
    const double correction = (distortedRadius(camera, theta, &slope) - r_d) / slope;
    theta -= correction;
    if (std::fabs(correction) < 1e-15) break;
  }
  return d * (std::tan(theta) / r_d);
}

}  // namespace vine
