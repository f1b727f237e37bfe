#pragma once
// Fisheye intrinsic calibration from chessboard views (`vine camera calibrate`), with
// OpenCV's cv::fisheye model, which is ViSP's Kannala-Brandt model term for term:
//
//   OpenCV:  theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//            u = fx x theta_d / r + cx  (skew fixed at 0),  theta = atan r, r = |(X/Z, Y/Z)|
//   ViSP:    r_d = theta + k1 theta^3 + k2 theta^5 + k3 theta^7 + k4 theta^9,
//            u = u0 + px x r_d / r   (vpCameraParameters::ProjWithKannalaBrandtDistortion)
//
// so fx = px, fy = py, cx = u0, cy = v0 and D = (k1, k2, k3, k4) in the same order (ViSP's
// fifth coefficient is unused and written as 0). Both put pixel centres at integer (u, v).
// tests/camera/fisheye_mapping_test.cpp projects points with both and compares.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vine/kannala_brandt_camera.hpp"

namespace vine::camcal {

/// Inner corners, as OpenCV counts them ("9x6": 9 per row, 6 per column).
struct BoardSize {
  int cols = 9, rows = 6;
  cv::Size cv() const { return {cols, rows}; }
};
/// "COLSxROWS"; throws vine::InvalidInput naming `option`.
BoardSize parseBoardSize(const std::string& text, const std::string& option);

struct OpenCvFisheye {
  cv::Matx33d K;  // [fx 0 cx; 0 fy cy; 0 0 1]
  cv::Vec4d D;    // k1..k4
};
OpenCvFisheye toOpenCv(const KannalaBrandtCamera& camera);
/// `like`'s name, size, field of view, rate and exposure with the intrinsics of `fisheye`.
KannalaBrandtCamera fromOpenCv(const OpenCvFisheye& fisheye, const KannalaBrandtCamera& like);

/// The board's inner corners in its own frame (z = 0), row by row, as OpenCV orders them.
std::vector<cv::Point3d> boardPoints(const BoardSize& board, double square_m);

/// Inner corners of `board` in an 8-bit grey image, refined to sub-pixel (cornerSubPix with a
/// window sized to the smallest square seen); empty when the board is not found.
std::vector<cv::Point2f> findChessboard(const cv::Mat& grey, const BoardSize& board);

struct View {
  std::string name;  // the image file (or "video.mp4#frame")
  std::vector<cv::Point2f> corners;
};

struct CalibrationOptions {
  int min_views = 6;              // fewer usable views: vine::InvalidInput
  double reject_factor = 3.0;     // a view is dropped when its error exceeds factor x median...
  double reject_floor_px = 0.25;  // ...and this
  int max_rounds = 5;             // calibrate, drop, recalibrate at most this often
};

struct ViewResult {
  std::string name;
  double rms_px = 0.0;    // with the final intrinsics and this view's own pose
  bool used = true;
  int rejected_in_round = 0;  // 1-based round that dropped it (0: used)
};

struct CalibrationResult {
  KannalaBrandtCamera camera;
  double rms_px = 0.0;  // over every corner of the used views
  std::vector<ViewResult> views;  // in the order given
  int rounds = 0;
  int viewsUsed() const;
  int viewsRejected() const;
};

/// cv::fisheye::calibrate (skew fixed, extrinsics recomputed) on every view, then drops the
/// views whose error is far above the median and recalibrates, until none is or too few
/// would remain. `like` gives name, size, field of view. Throws vine::InvalidInput when
/// fewer than options.min_views views are given, std::runtime_error if OpenCV fails.
CalibrationResult calibrateFisheye(const std::vector<View>& views, const BoardSize& board, double square_m,
                                   const KannalaBrandtCamera& like, const CalibrationOptions& options);

/// Where corners were seen: the image area, circles at 30, 60 and 80 degrees off axis
/// (through the calibrated model) and the field's edge, corners of used views in green and
/// of rejected ones in red; BGR.
cv::Mat coveragePicture(const CalibrationResult& result, const std::vector<View>& views);

/// Largest angle off the optical axis of a used view's corner (through the calibrated model).
double maxCornerAngleDeg(const CalibrationResult& result, const std::vector<View>& views);

/// A perspective (pinhole) view of a fisheye image through the calibrated model, `hfov_deg`
/// across the width, same size: straight edges must come out straight.
cv::Mat undistortView(const cv::Mat& image, const KannalaBrandtCamera& camera, double hfov_deg);
/// The pinhole matrix undistortView uses.
cv::Matx33d undistortedPinhole(const KannalaBrandtCamera& camera, double hfov_deg);

/// RMS distance (px) of a view's corners, undistorted into undistortView's pinhole image, from
/// the best homography of the board: near 0 when the model removes the distortion.
double straightnessRmsPx(const View& view, const BoardSize& board, double square_m,
                         const KannalaBrandtCamera& camera, double hfov_deg);

}  // namespace vine::camcal
