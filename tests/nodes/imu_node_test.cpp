// The IMU process: BNO055 register protocol against a fake chip on a pseudo-terminal, the
// camera-frame rotation, the sim source, and bad bytes.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "support/fake_bno055.hpp"
#include "support/test_helpers.hpp"
#include "vine/nodes/imu_node.hpp"

namespace vine::nodes {
namespace {

TEST(ImuNode, ReadsGravityFromAFakeBno055AndRotatesItIntoTheCamera) {
  testing::FakeBno055 chip;
  chip.gravity_mps2 = Eigen::Vector3d(0.0, 9.81, 0.0);
  chip.calib_stat = 0b11100100;  // sys 3, gyro 2, accel 1, mag 0
  Bno055Source source(chip.devicePath(), 115200);
  bus::InMemoryBus bus;
  ImuNodeOptions options;
  options.R_CameraImu_rpy_deg = Eigen::Vector3d(0.0, 0.0, 90.0);  // IMU y -> camera -x
  ImuNode node(options, bus, source);
  std::vector<vine_lcm::imu_t> received;
  bus::Subscription<vine_lcm::imu_t> imu(bus, bus::channels::kImu, [&](const vine_lcm::imu_t& m) { received.push_back(m); });
  std::int64_t now = 0;
  for (int k = 0; k < 200; ++k) {  // 1 s at 200 Hz polling
    node.step(now);
    chip.step();
    std::this_thread::sleep_for(std::chrono::microseconds(500));  // the pty delivers asynchronously
    if (k == 100) chip.corrupt_next_burst = true;
    bus.dispatch(0);
    now += 5000;
  }
  EXPECT_TRUE(source.configured());
  EXPECT_EQ(imu.counters().dropped(), 0);
  EXPECT_EQ(node.published(), static_cast<std::int64_t>(received.size()));
  EXPECT_EQ(chip.mode, bno055::kModeNdof);
  ASSERT_GE(received.size(), 90u);  // 100 Hz
  const vine_lcm::imu_t& last = received.back();
  EXPECT_NEAR(last.gravity_camera_mps2[0], -9.81, 1e-9);
  EXPECT_NEAR(last.gravity_camera_mps2[1], 0.0, 1e-9);
  EXPECT_EQ(last.calibration_system, 3);
  EXPECT_EQ(last.calibration_gyro, 2);
  EXPECT_EQ(last.calibration_accel, 1);
  EXPECT_EQ(last.calibration_mag, 0);
  EXPECT_EQ(source.errors(), 1);  // the corrupted burst, counted and skipped
}

TEST(ImuNode, SimSourceRepublishesInTheCameraFrame) {
  bus::InMemoryBus bus;
  SimImuSource source(bus);
  ImuNodeOptions options;
  options.R_CameraImu_rpy_deg = Eigen::Vector3d(180.0, 0.0, 0.0);
  ImuNode node(options, bus, source);
  std::optional<vine_lcm::imu_t> out;
  bus::Subscription<vine_lcm::imu_t> imu(bus, bus::channels::kImu, [&](const vine_lcm::imu_t& m) { out = m; });
  vine_lcm::imu_t raw{};
  raw.gravity_camera_mps2[1] = 9.81;
  raw.orientation_wxyz[0] = 1.0;
  bus::publish(bus, kSimImuRawChannel, raw);
  raw.gravity_camera_mps2[1] = NAN;  // dropped and counted
  bus::publish(bus, kSimImuRawChannel, raw);
  bus.dispatch(0);
  node.step(10000);
  bus.dispatch(0);
  ASSERT_TRUE(out);
  EXPECT_NEAR(out->gravity_camera_mps2[1], -9.81, 1e-9);
  EXPECT_EQ(source.errors(), 1);
}

TEST(Bno055Protocol, RefusesAWrongChipAndGarbage) {
  Bno055Protocol protocol;
  protocol.nextRequest(0);
  const std::uint8_t wrong_chip[] = {bno055::kReadResponse, 1, 0x55};
  protocol.feed(wrong_chip, 3, 1000);
  EXPECT_FALSE(protocol.configured());
  EXPECT_EQ(protocol.errors(), 1);
  protocol.nextRequest(2000);
  const std::uint8_t garbage[] = {0x12, 0x34};
  protocol.feed(garbage, 2, 3000);
  EXPECT_EQ(protocol.errors(), 2);
  EXPECT_FALSE(protocol.nextRequest(3000).empty());  // retries
  EXPECT_TRUE(protocol.nextRequest(3001).empty());   // one request in flight at a time
  EXPECT_FALSE(protocol.nextRequest(3000 + 60000).empty());  // timeout -> retry
  EXPECT_EQ(protocol.errors(), 3);
}

}  // namespace
}  // namespace vine::nodes
