// The V4L2 source and `vine camera check`: against Linux's vivid virtual camera where the
// kernel offers it (skipped, saying so, where it does not: containers, kernels without
// CONFIG_VIDEO_VIVID), and the size check against video files otherwise.
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include <filesystem>
#include <regex>

#include "support/run_command.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/lcm_frame_source.hpp"

namespace vine {
namespace {

namespace fs = std::filesystem;

// The first video node of the vivid driver ("" if none): /sys/class/video4linux/*/name.
std::string vividDevice() {
  const fs::path sys("/sys/class/video4linux");
  if (!fs::exists(sys)) return "";
  for (const auto& entry : fs::directory_iterator(sys)) {
    if (testing::readFile((entry.path() / "name").string()).find("vivid") != std::string::npos) {
      return "/dev/" + entry.path().filename().string();
    }
  }
  return "";
}

std::string binDir() { return fs::path(VINE_CLI).parent_path().string(); }

std::string writeVideo(const std::string& name, int width, int height) {
  const std::string path = testing::makeTemporaryDirectory(name) + "/v.avi";
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, cv::Size(width, height), false);
  for (int k = 0; k < 5; ++k) writer.write(cv::Mat(height, width, CV_8UC1, cv::Scalar(40 * k)));
  return path;
}

TEST(CameraCheck, MeasuresTheVividCameraOrSaysWhyItIsSkipped) {
  const std::string device = vividDevice();
  if (device.empty()) {
    GTEST_SKIP() << "no vivid device (/sys/class/video4linux/*/name): `modprobe vivid` is not available on this "
                    "kernel or in this container; the V4L2 source is then tested only through its errors and the "
                    "size check on video files";
  }
  const testing::CommandResult r =
      testing::runCommand(std::string(VINE_CLI) + " camera check --device " + device + " --frames 30 --fps 30");
  EXPECT_EQ(r.exit_status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("format: YUYV 640x480"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("capture to dequeue: median ([-0-9.]+) ms"))) << r.out;
  const double delay_ms = std::stod(m[1]);
  EXPECT_GE(delay_ms, 0.0);   // stamped before it was dequeued, on the same clock
  EXPECT_LT(delay_ms, 100.0);
  // The tracker on it, asked for a frame rate the device does not give: refused, naming it.
  const std::string dir = testing::makeTemporaryDirectory("vivid_size");
  testing::writeFile(dir + "/cam.yaml", testing::readFile(std::string(VINE_SOURCE_DIR) + "/config/robot/camera.yaml") + "");
  const testing::CommandResult small = testing::runCommand(
      binDir() + "/vine-tracker --lcm-url memq:// --source v4l2:" + device + " --camera " + dir + "/cam.yaml --v4l2-fps 1000");
  EXPECT_EQ(small.exit_status, 2) << small.out << small.err;
  EXPECT_NE(small.err.find("frame rate"), std::string::npos) << small.err;
}

TEST(CameraCheck, ANonV4l2PathIsABadInput) {
  const testing::CommandResult r = testing::runCommand(std::string(VINE_CLI) + " camera check --device /dev/null");
  EXPECT_EQ(r.exit_status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("/dev/null: not a V4L2 device (VIDIOC_QUERYCAP"), std::string::npos) << r.err;
  const testing::CommandResult missing = testing::runCommand(std::string(VINE_CLI) + " camera check --device /dev/vine-nonexistent");
  EXPECT_EQ(missing.exit_status, 2);
  EXPECT_NE(missing.err.find("/dev/vine-nonexistent: cannot open"), std::string::npos) << missing.err;
  const testing::CommandResult format = testing::runCommand(std::string(VINE_CLI) + " camera check --format RGB3");
  EXPECT_EQ(format.exit_status, 2);
}

TEST(FrameSourceSize, AVideoOfAnotherSizeThanTheCameraFileIsRefused) {
  bus::InMemoryBus bus;
  visp::FrameSourceOptions o;
  o.expected_width = 640;
  o.expected_height = 480;
  EXPECT_NO_THROW(nodes::openFrameSource(visp::parseSourceSpec("video:" + writeVideo("size_ok", 640, 480)), bus, o));
  const std::string small = writeVideo("size_small", 320, 240);
  try {
    nodes::openFrameSource(visp::parseSourceSpec("video:" + small), bus, o);
    FAIL() << "a 320x240 video accepted for a 640x480 camera";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("frames are 320x240, not the camera file's 640x480"), std::string::npos) << e.what();
  }
  // As a user meets it: vine-tracker with the robot's camera file.
  const testing::CommandResult r = testing::runCommand("cd " + std::string(VINE_SOURCE_DIR) + " && " + binDir() +
                                                       "/vine-tracker --lcm-url memq:// --camera config/robot/camera.yaml "
                                                       "--source video:" + small);
  EXPECT_EQ(r.exit_status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("not the camera file's 640x480"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vine
