#pragma once
// The work of `vine camera calibrate`, `synthesize` and `capture` (docs/camera_calibration.md):
// chessboard views read from a folder or a video, the fisheye calibration and its files (the
// camera YAML, the ViSP XML file, the coverage picture, optional undistorted check views),
// synthetic views rendered through a known camera, and the live capture of views. apps/vine/camera_command.cpp holds
// their options. Bad input throws vine::InvalidInput naming the file or the option.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vine/camera_calibration/fisheye_calibration.hpp"

namespace vine::camcal {

struct Frame {
  std::string name;  // the image file, or "video.mp4#frame"
  cv::Mat grey;
};

/// Every image of a folder (sorted by name) or every `every`-th frame of a video, grey; all
/// of one size.
std::vector<Frame> readFrames(const std::string& source, int every);

struct CameraCalibrateOptions {
  std::string images, board = "9x6", output, xml, coverage, name, check_dir;
  double square_m = 0.0, fov_deg = 170.0, rate_hz = 30.0, max_rms_px = 1.0, check_hfov_deg = 140.0;
  int every = 15, check_views = 4;
  CalibrationOptions calibration;
};

/// Where the corners stop this far inside the field's edge, the model is extrapolated there.
inline constexpr double kCoverageSlackDeg = 15.0;

struct CameraCalibrateRun {
  nlohmann::json report;  // what the command prints (with "written" and "check" if written)
  bool passed = false;    // rms_px <= max_rms_px: the files were written
  double max_corner_angle_deg = 0.0;
  bool corners_miss_outer_field = false;  // max_corner_angle_deg < fov/2 - kCoverageSlackDeg
};

/// Detects the board in every frame, calibrates, and (when the rms error is within the
/// limit) writes the ViSP XML file, the coverage picture, the camera YAML (last) and the
/// check views; above the limit nothing is written.
CameraCalibrateRun calibrateCamera(const CameraCalibrateOptions& options);

struct ChessboardSynthesisOptions {
  std::string camera = "config/cameras/tip_fisheye_170.yaml", board = "9x6", out;
  double square_m = 0.03, noise_dn = 1.0, max_angle_deg = 88.0;
  int views = 24, samples = 8;
  unsigned seed = 1;
};

/// Renders view_NNN.png into options.out; returns what the command prints.
nlohmann::json synthesizeChessboardViews(const ChessboardSynthesisOptions& options);

struct ChessboardCaptureOptions {
  std::string device = "/dev/video0", board = "9x6", images;
};

/// `vine camera capture`: a live V4L2 camera in an X window with the detected corners; space
/// (or k) keeps the view as images/view_NNN.png when a board is found, q or Esc ends. Returns
/// what the command prints. Throws vine::InvalidInput when the device cannot be opened or
/// there is no X display.
nlohmann::json captureChessboardViews(const ChessboardCaptureOptions& options);

/// Writes `image` as a PNG (replacing `path` whole).
void writePng(const std::string& path, const cv::Mat& image);

}  // namespace vine::camcal
