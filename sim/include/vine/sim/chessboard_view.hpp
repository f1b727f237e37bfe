#pragma once
// A chessboard calibration target seen by the tip camera: a flat printed board (black and
// white squares inside a white margin) in front of a plain grey background, rendered
// through the fisheye model with supersampling, so that `vine camera calibrate` can be
// tested on images whose true intrinsics are known.
//
// Anti-aliasing: the rays through the pixel corners (u +- 1/2, v +- 1/2) are unprojected once
// per camera (FisheyeCamera::unproject, ViSP's Kannala-Brandt model). A pixel whose four
// corner rays hit the same square is one colour; any other pixel is the mean of
// `samples` x `samples` rays, interpolated bilinearly between its corner rays and
// intersected exactly with the board plane (the interpolation error across one pixel is
// below 1e-3 px at the edge of the 170 degree field). Rays outside the field are black.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vine/visp/fisheye_camera.hpp"

namespace vine::sim {

/// Inner corners as OpenCV counts them (a 9x6 board has 10 x 7 squares). Board frame: origin
/// at inner corner (0, 0), x along a row of corners, y down the columns, z out of the back
/// of the board (the printed side faces -z); corner (c, r) is at (c, r, 0) * square_m.
struct Chessboard {
  int inner_cols = 9;
  int inner_rows = 6;
  double square_m = 0.03;
  double margin_m = 0.02;  // white border outside the outer squares
  double white = 0.9, black = 0.08, background = 0.45;  // reflectance, 1 -> 255 DN

  void validate() const;  // throws vine::InvalidInput naming the field
  Eigen::Vector3d corner_Board(int col, int row) const;
  /// The board's four outer corners (margin included), in the board frame.
  std::vector<Eigen::Vector3d> outline_Board() const;
  /// Reflectance at (x, y) in the board frame: a square, the margin or the background.
  double reflectance(double x_m, double y_m) const;
};

class ChessboardRenderer {
 public:
  /// `samples` per pixel side for pixels that straddle an edge (>= 1).
  ChessboardRenderer(const visp::FisheyeCamera& camera, int samples);

  /// Grey 8-bit image (width * height, row-major) of `board` at pose (R_CameraBoard,
  /// p_CameraBoard_Camera); `grey` is resized once and reused.
  void render(const Chessboard& board, const Eigen::Matrix3d& R_CameraBoard,
              const Eigen::Vector3d& p_CameraBoard_Camera, std::vector<std::uint8_t>& grey) const;

  const visp::FisheyeCamera& camera() const { return camera_; }

 private:
  visp::FisheyeCamera camera_;
  int samples_;
  std::vector<Eigen::Vector3d> corner_rays_;  // (width + 1) x (height + 1), row-major
  std::vector<std::uint8_t> corner_valid_;
};

}  // namespace vine::sim
