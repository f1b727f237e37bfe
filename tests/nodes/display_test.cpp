// The ViSP display (vpDisplayX) under Xvfb (ctest runs this through xvfb-run): a frame opens
// the window and the overlay is drawn where the feature and s* are; reading keys and clicks
// never blocks; vine-tracker --display runs a file source to its end with the window open.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "support/run_command.hpp"
#include "synthetic_frames.hpp"
#include "vine/visp/camera_display.hpp"

namespace vine::visp {
namespace {

TEST(CameraDisplay, OpensAndDrawsTheFeatureAndTheTarget) {
  ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "run under xvfb-run";
  const vine::testing::SyntheticFrames& frames = vine::testing::frames();
  vpImage<unsigned char> image;
  frames.render({300.0, 240.0}, image);
  CameraDisplay display("vine display test");
  DisplayOverlay overlay;
  overlay.feature_uv_px = Eigen::Vector2d(300.0, 240.0);
  overlay.feature_valid = true;
  overlay.target_uv_px = Eigen::Vector2d(420.0, 120.0);
  overlay.lines = {"state: servoing", "error: 1.00 deg"};
  display.show(image, overlay);
  ASSERT_TRUE(display.opened());
  vpImage<vpRGBa> shown;
  display.capture(shown);
  ASSERT_EQ(shown.getWidth(), 640u);
  ASSERT_EQ(shown.getHeight(), 480u);
  // Arms of the crosses: green at the feature, blue at s*; the image elsewhere stays grey.
  const vpRGBa feature = shown[240][305], target = shown[120][428], plain = shown[400][100];
  EXPECT_GT(feature.G, 200);
  EXPECT_LT(feature.R, 80);
  EXPECT_GT(target.B, 200);
  EXPECT_LT(target.G, 80);
  EXPECT_EQ(plain.R, plain.G);
  EXPECT_EQ(plain.G, plain.B);
  EXPECT_EQ(display.key(), OperatorKey::kNone);  // nothing pressed: returns at once
  EXPECT_FALSE(display.click());
  frames.render({310.0, 240.0}, image);  // a second frame of the same size reuses the window
  display.show(image, overlay);
  EXPECT_TRUE(display.opened());
}

TEST(CameraDisplay, WithoutAnXServerSaysSo) {
  const std::string saved = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  CameraDisplay display("no X");
  vpImage<unsigned char> image(48, 64, 0);
  try {
    display.show(image, DisplayOverlay{});
    ADD_FAILURE() << "opened without $DISPLAY";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--display: no X display"), std::string::npos);
  }
  if (!saved.empty()) setenv("DISPLAY", saved.c_str(), 1);
}

TEST(TrackerProcess, ShowsItsDisplayOnAFileSource) {
  const vine::testing::SyntheticFrames& frames = vine::testing::frames();
  const std::string dir = vine::testing::makeTemporaryDirectory("vine_display_process");
  vpImage<unsigned char> image;
  for (int k = 0; k < 5; ++k) {
    frames.render({300.0 + k, 240.0}, image);
    char name[32];
    std::snprintf(name, sizeof name, "/f_%d.png", k);
    cv::imwrite(dir + name, cv::Mat(480, 640, CV_8UC1, image.bitmap));
  }
  const vine::testing::CommandResult r = vine::testing::runCommand(
      "cd " + std::string(VINE_SOURCE_DIR) + " && " + std::string(VINE_BIN_DIR) + "/vine-tracker --source 'images:" + dir +
      "/f_%d.png' --tracker template --designate 300,240 --box 40 --display --fps 30 --lcm-url memq://");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find("5 features, 1 acquisitions, display opened"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vine::visp
