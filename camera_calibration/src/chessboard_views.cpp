#include "vine/camera_calibration/chessboard_views.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/demand.hpp"

namespace vine::camcal {

bool boardInImage(const visp::FisheyeCamera& camera, const sim::Chessboard& board, const BoardPose& pose) {
  const std::vector<Eigen::Vector3d> outline = board.outline_Board();
  for (std::size_t c = 0; c < outline.size(); ++c) {
    for (int s = 0; s < 16; ++s) {
      const Eigen::Vector3d p_Board = outline[c] + (outline[(c + 1) % 4] - outline[c]) * (s / 16.0);
      Eigen::Vector2d uv;
      if (!camera.project(pose.R_CameraBoard * p_Board + pose.p_CameraBoard_Camera, uv)) return false;
      if (uv.x() < 4 || uv.y() < 4 || uv.x() > camera.intrinsics().width - 5.0 || uv.y() > camera.intrinsics().height - 5.0) return false;
    }
  }
  return true;
}

BoardPose chessboardViewPose(int i, int n, double max_angle_deg, const visp::FisheyeCamera& camera,
                             const sim::Chessboard& board, sim::RandomStream& rng) {
  const double width_m = (board.inner_cols + 1) * board.square_m;
  double off_axis = max_angle_deg * kRadPerDeg * std::sqrt((i + 0.5) / n);
  const double azimuth = i * 2.399963229728653;  // the golden angle
  const Eigen::Vector3d centre_Board((board.inner_cols - 1) * 0.5 * board.square_m, (board.inner_rows - 1) * 0.5 * board.square_m, 0);
  for (int attempt = 0; attempt < 200; ++attempt, off_axis *= 0.97) {
    const Eigen::Vector3d d(std::sin(off_axis) * std::cos(azimuth), std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
    const Eigen::Vector3d tilt_axis = d.unitOrthogonal();
    const double tilt_rad = (rng.uniform() - 0.5) * 80.0 * kRadPerDeg;
    const double tilt_azimuth_rad = rng.uniform() * 2 * kPi;
    const Eigen::Matrix3d R_tilt(Eigen::AngleAxisd(tilt_rad, Eigen::AngleAxisd(tilt_azimuth_rad, d) * tilt_axis));
    // Board z along the line of sight (its printed side toward the camera), turned in plane.
    const Eigen::Matrix3d R_facing = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    const double turn_rad = (rng.uniform() - 0.5) * 60.0 * kRadPerDeg;
    const Eigen::Matrix3d R_CameraBoard = R_tilt * R_facing * Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double distance_m = width_m * (0.6 + 0.5 * rng.uniform());
    const BoardPose pose{R_CameraBoard, distance_m * d - R_CameraBoard * centre_Board};
    if (boardInImage(camera, board, pose)) return pose;
  }
  throw InvalidInput("--board/--square-m: no pose keeps the whole board in the image");
}

void addPixelNoise(std::vector<std::uint8_t>& grey, double noise_dn, sim::RandomStream& rng) {
  for (std::uint8_t& p : grey) {
    p = static_cast<std::uint8_t>(std::clamp(std::lround(p + noise_dn * rng.normal()), 0L, 255L));
  }
}

}  // namespace vine::camcal
