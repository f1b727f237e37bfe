// The serial tracker source (the paper's RS-232 tracker hardware): a fake device on a
// pseudo-terminal reports the target at 30 Hz; features come out as TrackerNode's would
// (undistorted normalised coordinates of the camera file), bad lines are dropped and
// counted, a lost target and a silent device give invalid features; vine-tracker runs it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <visp3/core/vpPixelMeterConversion.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "support/pseudo_terminal.hpp"
#include "support/run_command.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/nodes/serial_feature_node.hpp"
#include "vine/visp/camera.hpp"

namespace vine::nodes {
namespace {

vpCameraParameters robotCamera() {
  return visp::toVispCamera(visp::loadCameraYaml(std::string(VINE_SOURCE_DIR) + "/config/robot/camera.yaml"));
}

TEST(SerialTrackerLine, RoundTripsAndRejectsWhatIsNotAReport) {
  const SerialTrackerReport r{41, 400.25, 120.5, true, 0.9};
  const std::string line = serialTrackerLine(r);
  EXPECT_EQ(line.substr(0, 6), "$VTRK,");
  const std::string no_crlf = line.substr(0, line.size() - 2);
  const auto parsed = parseSerialTrackerLine(no_crlf, 640, 480);
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->sequence, 41);
  EXPECT_DOUBLE_EQ(parsed->u_px, 400.25);
  EXPECT_TRUE(parsed->valid);
  std::string corrupt = no_crlf;
  corrupt[8] = corrupt[8] == '1' ? '2' : '1';
  EXPECT_FALSE(parseSerialTrackerLine(corrupt, 640, 480));                                     // checksum
  EXPECT_FALSE(parseSerialTrackerLine("$VTRK,1,2,3,1*00", 640, 480));                           // fields
  const std::string outside = serialTrackerLine({1, 700.0, 10.0, true, 1.0});
  EXPECT_FALSE(parseSerialTrackerLine(outside.substr(0, outside.size() - 2), 640, 480));         // off the image
  const std::string lost = serialTrackerLine({2, 700.0, 10.0, false, 0.0});
  EXPECT_TRUE(parseSerialTrackerLine(lost.substr(0, lost.size() - 2), 640, 480));                // lost: u, v ignored
  const std::string nan_line = "$VTRK,3,nan,4,1,1.00*" + checksumHex("VTRK,3,nan,4,1,1.00");
  EXPECT_FALSE(parseSerialTrackerLine(nan_line, 640, 480));
  // Line noise: NUL bytes in a field are not the number 0, however the checksum came out
  // (found by fuzz/serial_tracker_fuzz.cpp); a sequence beyond 2^53 is not a whole number.
  const std::string noisy_body = std::string("VTRK,3,\0\0,4,\0,1.00", 18);
  EXPECT_FALSE(parseSerialTrackerLine("$" + noisy_body + "*" + checksumHex(noisy_body), 640, 480));
  EXPECT_FALSE(parseSerialTrackerLine("$VTRK,1e300,2,3,1,1.00*" + checksumHex("VTRK,1e300,2,3,1,1.00"), 640, 480));
}

TEST(SerialFeatureNode, PublishesTheDevicesReportsAsFeatures) {
  testing::PseudoTerminal device;
  bus::InMemoryBus bus;
  std::vector<vine_lcm::image_feature_t> features;
  bus::Subscription<vine_lcm::image_feature_t> sub(bus, bus::channels::kFeature,
                                                    [&](const vine_lcm::image_feature_t& f) { features.push_back(f); });
  SerialFeatureOptions o;
  o.device = device.devicePath();
  o.latency_ms = 5.0;
  const vpCameraParameters camera = robotCamera();
  SerialFeatureNode node(o, camera, bus);
  std::int64_t now = 1'000'000;
  for (int k = 0; k < 30; ++k) {  // one second at 30 Hz, a bad line every tenth frame
    if (k % 10 == 5) device.write("$VTRK,garbage*00\r\n");
    device.write(serialTrackerLine({k, 300.0 + k, 200.0, k != 20, 0.8}));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    now += 33'333;
    node.step(now);
    bus.dispatch(0);
  }
  ASSERT_EQ(features.size(), 30u);
  EXPECT_EQ(node.badLines(), 3);
  EXPECT_EQ(node.sequenceGaps(), 0);
  const vine_lcm::image_feature_t& f = features[7];
  EXPECT_TRUE(f.valid);
  EXPECT_DOUBLE_EQ(f.pixel_uv[0], 307.0);
  double x = 0, y = 0;
  vpPixelMeterConversion::convertPoint(camera, 307.0, 200.0, x, y);
  EXPECT_DOUBLE_EQ(f.normalised_xy[0], x);
  EXPECT_DOUBLE_EQ(f.normalised_xy[1], y);
  EXPECT_EQ(f.utime - f.frame_utime, 5000);
  EXPECT_FALSE(features[20].valid);  // the device lost the target
  // Silence: invalid features at the camera rate after 100 ms.
  features.clear();
  for (int k = 0; k < 20; ++k) {
    now += 10'000;
    node.step(now);
    bus.dispatch(0);
  }
  ASSERT_GE(features.size(), 2u);
  ASSERT_LE(features.size(), 4u);
  for (const auto& g : features) EXPECT_FALSE(g.valid);
}

TEST(SerialFeatureNode, VineTrackerRunsOnASerialTrackerAndStopsOnSigterm) {
  testing::PseudoTerminal device;
  const std::string dir = testing::makeTemporaryDirectory("serial_tracker");
  const std::string command = "cd " + std::string(VINE_SOURCE_DIR) + " && exec " + std::string(VINE_BIN_DIR) +
                              "/vine-tracker --lcm-url memq:// --camera config/robot/camera.yaml --source serial:" +
                              device.devicePath() + " >" + dir + "/out 2>" + dir + "/err";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Started (a loaded machine takes a while to load ViSP and OpenCV): it says so.
  for (int k = 0; k < 2000 && testing::readFile(dir + "/out").find("source: serial tracker") == std::string::npos; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int k = 0; k < 30; ++k) {
    device.write(serialTrackerLine({k, 320.0, 240.0, true, 1.0}));
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string out = testing::readFile(dir + "/out");
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out << testing::readFile(dir + "/err");
  EXPECT_NE(out.find("source: serial tracker on " + device.devicePath()), std::string::npos) << out;
  EXPECT_NE(out.find(" 0 bad lines, 0 sequence gaps"), std::string::npos) << out;
}

}  // namespace
}  // namespace vine::nodes
