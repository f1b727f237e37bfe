#pragma once
// The tip camera: a Kannala-Brandt fisheye (a 170 degree lens), the one camera model of the
// simulator, the tracker, the servo and the camera calibration. The equations are ViSP's
// vpCameraParameters::ProjWithKannalaBrandtDistortion (vine::visp::toVispCamera converts;
// tests/servo cross-checks the two implementations):
//
//   normalised -> pixel:  r = |(x, y)|, theta = atan(r),
//                         r_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//                         (u, v) = (u0 + px x r_d / r, v0 + py y r_d / r)
//   pixel -> normalised:  r_d = |((u - u0)/px, (v - v0)/py)|, theta from r_d by Newton,
//                         (x, y) = (x_d, y_d) tan(theta) / r_d
//
// ViSP stores five coefficients k1..k5; its projection uses k1..k4 (the fifth is kept so a
// ViSP file round-trips). Pixel centres are at integer (u, v), as in ViSP. Eigen only: the
// ViSP conversion and the camera files (YAML, ViSP XML) are in vine::visp.
#include <Eigen/Core>
#include <array>
#include <string>

namespace vine {

struct KannalaBrandtCamera {
  std::string name = "tip_fisheye";
  unsigned width = 640;   // [pixel]
  unsigned height = 480;  // [pixel]
  double px = 213.07, py = 213.07;  // [pixel]: 85 deg at 320 px from the centre
  double u0 = 319.5, v0 = 239.5;    // principal point; pixel centres are at integer (u, v)
  std::array<double, 5> kb_coefficients{0.01, -0.002, 0.0, 0.0, 0.0};  // k1..k5
  double fov_deg = 170.0;  // full field of view: rays beyond half of it are not imaged
  double rate_hz = 30.0;   // frame rate
  double exposure = 1.0;   // the simulator's rendering: radiance 1 -> 255 DN at exposure 1

  /// Throws vine::InvalidInput naming the camera file's key ("px: must be finite and > 0";
  /// the servo and the scenario prefix "camera."): image size in 16..4096, px, py, rate_hz
  /// and exposure finite and > 0, u0, v0 and the coefficients finite, fov_deg in (0, 180),
  /// and r_d(theta) increasing up to fov_deg / 2 (else unprojection is ambiguous).
  void validate() const;
};

/// r_d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8); its derivative
/// d r_d / d theta in `derivative` when not null.
double distortedRadius(const KannalaBrandtCamera& camera, double theta, double* derivative);

/// Fisheye pixel of a normalised point (r -> infinity, i.e. 90 deg off axis, stays finite).
Eigen::Vector2d pixelFromNormalized(const KannalaBrandtCamera& camera, const Eigen::Vector2d& s);

/// Normalised point of a fisheye pixel (the field of view is limited below 90 deg off axis).
Eigen::Vector2d normalisedFromPixel(const KannalaBrandtCamera& camera,
                                    const Eigen::Vector2d& uv_px);

}  // namespace vine
