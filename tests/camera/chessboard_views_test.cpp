// The synthetic chessboard views of `vine camera synthesize`: every board wholly in the image,
// spread out to the edge of the fisheye field, the same for a seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/camera_calibration/chessboard_views.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::camcal {
namespace {

sim::Chessboard board9x6() {
  sim::Chessboard board;
  board.inner_cols = 9;
  board.inner_rows = 6;
  board.square_m = 0.03;
  board.margin_m = 0.6 * board.square_m;
  return board;
}

std::vector<BoardPose> poses(const visp::FisheyeCamera& camera, std::uint64_t seed, int n) {
  sim::RandomStream rng(seed);
  std::vector<BoardPose> out;
  for (int i = 0; i < n; ++i) out.push_back(chessboardViewPose(i, n, 88.0, camera, board9x6(), rng));
  return out;
}

TEST(ChessboardViews, EveryBoardIsInTheImageAndTheViewsReachTheFieldsEdge) {
  const visp::FisheyeCamera camera(visp::loadCamera(std::string(VINE_SOURCE_DIR) + "/config/cameras/tip_fisheye_170.yaml"));
  const sim::Chessboard board = board9x6();
  const Eigen::Vector3d centre_Board(4 * board.square_m, 2.5 * board.square_m, 0);
  double widest_deg = 0.0;
  for (const BoardPose& pose : poses(camera, 3, 20)) {
    EXPECT_TRUE(boardInImage(camera, board, pose));
    EXPECT_NEAR((pose.R_CameraBoard.transpose() * pose.R_CameraBoard - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    const Eigen::Vector3d c_Camera = pose.R_CameraBoard * centre_Board + pose.p_CameraBoard_Camera;
    widest_deg = std::max(widest_deg, std::atan2(c_Camera.head<2>().norm(), c_Camera.z()) * kDegPerRad);
  }
  EXPECT_GT(widest_deg, 50.0);  // a calibration needs corners far off the axis
}

TEST(ChessboardViews, TheSameSeedGivesTheSamePosesAndAnotherSeedOthers) {
  const visp::FisheyeCamera camera(visp::loadCamera(std::string(VINE_SOURCE_DIR) + "/config/cameras/tip_fisheye_170.yaml"));
  const std::vector<BoardPose> a = poses(camera, 3, 6), b = poses(camera, 3, 6), c = poses(camera, 4, 6);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].R_CameraBoard, b[i].R_CameraBoard);
    EXPECT_EQ(a[i].p_CameraBoard_Camera, b[i].p_CameraBoard_Camera);
    EXPECT_GT((a[i].p_CameraBoard_Camera - c[i].p_CameraBoard_Camera).norm(), 1e-6);
  }
}

TEST(PixelNoise, HasTheGivenSpreadAndStaysInRange) {
  std::vector<std::uint8_t> grey(20000, 128), edge(2000, 254);
  sim::RandomStream rng(7);
  addPixelNoise(grey, 2.0, rng);
  addPixelNoise(edge, 5.0, rng);
  double sum = 0.0, sum2 = 0.0;
  for (std::uint8_t p : grey) sum += p, sum2 += (p - 128.0) * (p - 128.0);
  EXPECT_NEAR(sum / grey.size(), 128.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum2 / grey.size()), std::sqrt(4.0 + 1.0 / 12.0), 0.1);  // rounding adds 1/12
  EXPECT_TRUE(std::all_of(edge.begin(), edge.end(), [](std::uint8_t p) { return p >= 230; }));
}

}  // namespace
}  // namespace vine::camcal
