// OpenCV's fisheye model and ViSP's Kannala-Brandt model are the same map with the same
// coefficient order (fisheye_calibration.hpp); the simulator's chessboard views put corners
// where ViSP projects them, to a few hundredths of a pixel thanks to the supersampling.
#include <gtest/gtest.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <random>

#include "vine/camera_calibration/fisheye_calibration.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/sim/chessboard_view.hpp"

namespace vine::camcal {
namespace {

KannalaBrandtCamera strongFisheye() {
  KannalaBrandtCamera c;
  c.px = 210.0;
  c.py = 214.0;
  c.u0 = 322.25;
  c.v0 = 236.75;
  c.kb_coefficients = {0.03, -0.01, 0.002, -0.0003, 0.0};
  return c;
}

TEST(FisheyeMapping, OpenCvAndVispProjectEveryPointAlike) {
  const KannalaBrandtCamera camera = strongFisheye();
  const OpenCvFisheye cv_camera = toOpenCv(camera);
  const vpCameraParameters visp = vine::visp::kannalaBrandtParameters(camera);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(0.0, 84.0 * M_PI / 180.0), azimuth(-M_PI, M_PI), depth(0.05, 3.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) {
    const double t = angle(rng), a = azimuth(rng), z = depth(rng);
    points.emplace_back(z * std::tan(t) * std::cos(a), z * std::tan(t) * std::sin(a), z);
  }
  // Largest distance between OpenCV's projection with `opencv` and ViSP's with `visp`.
  const auto largestDifferencePx = [&](const OpenCvFisheye& opencv) {
    std::vector<cv::Point2d> projected;
    cv::fisheye::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), opencv.K, opencv.D);
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      double u = 0, v = 0;
      vpMeterPixelConversion::convertPoint(visp, points[i].x / points[i].z, points[i].y / points[i].z, u, v);
      worst = std::max(worst, std::hypot(u - projected[i].x, v - projected[i].y));
    }
    return worst;
  };
  EXPECT_LT(largestDifferencePx(cv_camera), 1e-9);
  // And a swapped order would not pass: k1 <-> k2 moves points by pixels.
  OpenCvFisheye swapped = cv_camera;
  std::swap(swapped.D[0], swapped.D[1]);
  EXPECT_GT(largestDifferencePx(swapped), 1.0);

  const KannalaBrandtCamera back = fromOpenCv(cv_camera, camera);
  EXPECT_EQ(back.px, camera.px);
  EXPECT_EQ(back.v0, camera.v0);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(back.kb_coefficients[k], camera.kb_coefficients[k]);
}

/// Corners found in a rendered view against ViSP's projection of the true corners.
double worstCornerErrorPx(int samples) {
  const visp::FisheyeCamera camera(visp::loadCameraYaml(std::string(VINE_SOURCE_DIR) + "/config/cameras/tip_fisheye_170.yaml"));
  const sim::ChessboardRenderer renderer(camera, samples);
  sim::Chessboard board;
  board.margin_m = 0.018;
  const Eigen::Matrix3d R_CameraBoard =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  const Eigen::Vector3d p_CameraBoard_Camera(0.05, -0.08, 0.16);
  std::vector<std::uint8_t> grey;
  renderer.render(board, R_CameraBoard, p_CameraBoard_Camera, grey);
  const cv::Mat image(480, 640, CV_8UC1, grey.data());
  const std::vector<cv::Point2f> corners = findChessboard(image, {board.inner_cols, board.inner_rows});
  EXPECT_EQ(corners.size(), 54u);
  if (corners.size() != 54u) return 1e9;
  // OpenCV may number the grid from either end: take the nearer of the two orders.
  double worst[2] = {0.0, 0.0};
  for (int r = 0; r < board.inner_rows; ++r) {
    for (int c = 0; c < board.inner_cols; ++c) {
      Eigen::Vector2d uv;
      EXPECT_TRUE(camera.project(R_CameraBoard * board.corner_Board(c, r) + p_CameraBoard_Camera, uv));
      const int i = r * board.inner_cols + c;
      const cv::Point2f forward = corners[i], backward = corners[53 - i];
      worst[0] = std::max(worst[0], std::hypot(forward.x - uv.x(), forward.y - uv.y()));
      worst[1] = std::max(worst[1], std::hypot(backward.x - uv.x(), backward.y - uv.y()));
    }
  }
  return std::min(worst[0], worst[1]);
}

TEST(ChessboardView, CornersLandWhereVispProjectsThemWithSupersampling) {
  const double supersampled = worstCornerErrorPx(8);
  const double aliased = worstCornerErrorPx(1);
  std::printf("worst corner error: %.3f px supersampled (8x8), %.3f px with one ray per pixel\n", supersampled, aliased);
  EXPECT_LT(supersampled, 0.1);
  EXPECT_GT(aliased, supersampled);
}

TEST(ChessboardView, SquaresMarginAndBackground) {
  const sim::Chessboard board;  // 9x6, 30 mm squares, 20 mm margin
  EXPECT_EQ(board.reflectance(-0.015, -0.015), board.black);  // square (-1, -1)
  EXPECT_EQ(board.reflectance(0.015, -0.015), board.white);
  EXPECT_EQ(board.reflectance(0.015, 0.015), board.black);
  EXPECT_EQ(board.reflectance(-0.04, 0.1), board.white);  // margin
  EXPECT_EQ(board.reflectance(-0.06, 0.1), board.background);
  sim::Chessboard bad;
  bad.margin_m = 0.05;
  EXPECT_THROW(bad.validate(), InvalidInput);
  EXPECT_THROW(sim::ChessboardRenderer(visp::FisheyeCamera(KannalaBrandtCamera{}), 0), InvalidInput);
}

TEST(CameraYaml, FormattedCameraReadsBackExactly) {
  KannalaBrandtCamera c = strongFisheye();
  c.name = "calibrated_tip";
  c.fov_deg = 160.0;
  c.rate_hz = 25.0;
  const std::string text = visp::cameraYamlText(c, "line one\nline two");
  EXPECT_EQ(text.rfind("# line one\n# line two\n", 0), 0u) << text;
  const KannalaBrandtCamera back = visp::parseCameraYaml(text, "calibrated.yaml", ".");
  EXPECT_EQ(back.name, c.name);
  EXPECT_EQ(back.width, c.width);
  EXPECT_EQ(back.height, c.height);
  EXPECT_EQ(back.px, c.px);
  EXPECT_EQ(back.py, c.py);
  EXPECT_EQ(back.u0, c.u0);
  EXPECT_EQ(back.v0, c.v0);
  EXPECT_EQ(back.kb_coefficients, c.kb_coefficients);
  EXPECT_EQ(back.fov_deg, c.fov_deg);
  EXPECT_EQ(back.rate_hz, c.rate_hz);
}

TEST(BoardSize, ParsesInnerCornerCounts) {
  const BoardSize b = parseBoardSize("9x6", "--board");
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 6);
  EXPECT_THROW(parseBoardSize("9", "--board"), InvalidInput);
  EXPECT_THROW(parseBoardSize("2x6", "--board"), InvalidInput);
}

}  // namespace
}  // namespace vine::camcal
