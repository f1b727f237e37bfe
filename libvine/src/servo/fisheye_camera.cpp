#include "vine/servo/fisheye_camera.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/demand.hpp"

namespace vine::servo {
namespace {

constexpr double kPi = 3.14159265358979323846;

// r_d(theta) = theta (1 + k1 theta^2 + ... + k4 theta^8) and its derivative.
double distortedRadius(const std::array<double, 4>& k, double theta, double* derivative) {
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
  if (derivative) {
    *derivative = 1.0 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
  }
  return theta * poly;
}

}  // namespace

void KannalaBrandtIntrinsics::validate() const {
  auto positive = [](double value, const char* key) {
    if (!std::isfinite(value) || value <= 0.0) {
      throw InvalidInput(std::string(key) + ": must be finite and > 0");
    }
  };
  positive(px, "camera.px");
  positive(py, "camera.py");
  if (!std::isfinite(u0)) throw InvalidInput("camera.u0: must be finite");
  if (!std::isfinite(v0)) throw InvalidInput("camera.v0: must be finite");
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(k[i])) {
      throw InvalidInput("camera.k[" + std::to_string(i) + "]: must be finite");
    }
  }
}

Eigen::Vector2d pixelFromNormalized(const KannalaBrandtIntrinsics& camera,
                                    const Eigen::Vector2d& s) {
  const double r = s.norm();
  const double scale =
      r < 1e-300 ? 1.0 : distortedRadius(camera.k, std::atan(r), nullptr) / r;
  return {camera.u0 + camera.px * s.x() * scale, camera.v0 + camera.py * s.y() * scale};
}

Eigen::Vector2d normalizedFromPixel(const KannalaBrandtIntrinsics& camera,
                                    const Eigen::Vector2d& uv_px) {
  const Eigen::Vector2d d((uv_px.x() - camera.u0) / camera.px,
                          (uv_px.y() - camera.v0) / camera.py);
  const double r_d = d.norm();
  if (r_d < 1e-12) return d;  // tan(theta) / r_d -> 1
  // Newton on r_d(theta) = r_d from theta = r_d, as ViSP does (at most 20 steps).
  double theta = std::min(r_d, 0.5 * kPi - 1e-6);
  for (int iteration = 0; iteration < 20; ++iteration) {
    double slope = 0.0;
    const double correction = (distortedRadius(camera.k, theta, &slope) - r_d) / slope;
    theta -= correction;
    if (std::fabs(correction) < 1e-15) break;
  }
  return d * (std::tan(theta) / r_d);
}

}  // namespace vine::servo
