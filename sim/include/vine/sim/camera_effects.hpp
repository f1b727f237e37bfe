#pragma once
// What a real camera does to the ideal rendered image: the scenario's `camera_effects:`
// block. Every effect is off by default, and all off is bit for bit the ideal camera.
//
// Timing of a frame delivered at t_f (CameraFrame::utime, the end of its readout), with
// readout T_r = rolling_shutter_readout_s, exposure T_e = exposure_s and H image rows:
//   row r's exposure ends at   t_r = t_f - T_r + (r / H) T_r      (T_r = 0: a global shutter)
//   and begins at              t_r - T_e;
//   the camera pose during it is sampled at N = motion_blur_samples sub-exposure times
//   t_r - T_e + (s + 1/2) T_e / N, s = 0..N-1, and the N renders are averaged (a streak of
//   length v T_e for a point moving at v px/s; one sample shows the pose at mid-exposure).
// Exposure time here sets only the blur: brightness is the camera file's `exposure` scale
// times the auto-exposure gain.
//
// Vignetting (a cos^4 law through the image corners): pixel (u, v) at radius
// r = |(u, v) - (u0, v0)| from the principal point, rho = r / r_c with r_c the radius of the
// farthest image corner (pixel centres), receives
//   V(rho) = (1 + a rho^2)^-2,   a = (1 - vignetting)^(-1/2) - 1,
// so V(0) = 1 and V(1) = 1 - vignetting: the cos^4 falloff of a pinhole whose focal length
// is r_c / sqrt(a). It scales the radiance before noise, as the lens does.
//
// Auto-exposure: a gain g on the camera file's exposure (g = 1 at the first frame) that
// drives the mean DN of the pixels inside the image circle toward auto_exposure_target_dn
// with a first-order lag of time constant tau. Before frame k (time t_k), from the mean m of
// frame k - 1, which g_{k-1} exposed:
//   g* = g_{k-1} target / m,   g_k = g* + (g_{k-1} - g*) exp(-(t_k - t_{k-1}) / tau),
// which is the exact discretisation of tau dg/dt = g* - g: after a step of the scene's
// brightness the mean DN approaches the target as 1 - exp(-t / tau) (63 % at t = tau),
// counted from the first frame after the step. g stays within [1/64, 64], the sensor's range
// of exposure times and gains.
//
// JPEG (MJPG): the 8-bit frame is encoded at jpeg_quality with 4:2:2 chroma subsampling
// (what UVC MJPG cameras send) and decoded again, by libjpeg-turbo's TurboJPEG.
#include <string>

namespace vine::sim {

struct CameraEffects {
  double exposure_s = 0.0;               // shutter time (0: instantaneous)
  int motion_blur_samples = 1;           // sub-exposure poses averaged (1: none)
  double vignetting = 0.0;               // relative brightness loss at the image corner, [0, 1)
  bool auto_exposure = false;
  double auto_exposure_time_constant_s = 0.5;  // tau of the first-order lag
  double auto_exposure_target_dn = 110.0;      // mean grey level it drives to
  int jpeg_quality = 0;                  // 0: no compression; 1..100 as libjpeg's quality
  double rolling_shutter_readout_s = 0.0;  // first to last row (0: global shutter)

  static constexpr int kMaxMotionBlurSamples = 64;

  bool motionBlur() const { return motion_blur_samples > 1; }
  bool rollingShutter() const { return rolling_shutter_readout_s > 0.0; }
  /// How far back of the frame's time its earliest exposure begins [s].
  double frameSpanS() const { return exposure_s + rolling_shutter_readout_s; }

  /// Throws vine::ConfigError naming the key ("camera_effects.vignetting: must be in [0, 1)").
  /// `frame_period_s` (1 / the camera's rate) bounds the exposure and the readout.
  void validate(double frame_period_s) const;
};

}  // namespace vine::sim
