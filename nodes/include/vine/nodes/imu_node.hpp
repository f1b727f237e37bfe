#pragma once
// The tip IMU process: BNO055 gravity (and fused orientation) rotated into the camera frame
// by R_CameraImu (from `vine imu align` or the config), published on VINE_IMU at 100 Hz.
// Sources: a BNO055 on a serial line, or the simulator's raw IMU (VINE_SIM_IMU_RAW, IMU frame).
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/bno055.hpp"
#include "vine/nodes/rate_schedule.hpp"
#include "vine/nodes/serial_line.hpp"

namespace vine::nodes {

inline constexpr const char* kSimImuRawChannel = "VINE_SIM_IMU_RAW";

class ImuSource {
 public:
  virtual ~ImuSource() = default;
  virtual std::optional<ImuReading> poll(std::int64_t now_us) = 0;
  virtual std::int64_t errors() const = 0;
};

class Bno055Source final : public ImuSource {
 public:
  Bno055Source(const std::string& device_path, int baud);
  std::optional<ImuReading> poll(std::int64_t now_us) override;
  std::int64_t errors() const override { return protocol_.errors(); }
  bool configured() const { return protocol_.configured(); }

 private:
  SerialPort port_;
  Bno055Protocol protocol_;
  std::vector<std::uint8_t> bytes_;
};

/// The simulator's IMU in the IMU frame (imu_t on VINE_SIM_IMU_RAW).
class SimImuSource final : public ImuSource {
 public:
  explicit SimImuSource(bus::MessageBus& bus);
  std::optional<ImuReading> poll(std::int64_t now_us) override;
  std::int64_t errors() const override { return raw_.counters().dropped(); }

 private:
  std::optional<vine_lcm::imu_t> pending_;
  bus::Subscription<vine_lcm::imu_t> raw_;
};

struct ImuNodeOptions {
  double publish_rate_hz = 100.0;
  Eigen::Vector3d R_CameraImu_rpy_deg = Eigen::Vector3d::Zero();  // roll, pitch, yaw (x, y, z)
  void validate() const;
  Eigen::Matrix3d R_CameraImu() const;  // Rz(yaw) Ry(pitch) Rx(roll)
  static Eigen::Vector3d rpyDegFrom(const Eigen::Matrix3d& R_CameraImu);  // the inverse
};

class ImuNode {
 public:
  ImuNode(const ImuNodeOptions& options, bus::MessageBus& bus, ImuSource& source);
  void step(std::int64_t now_us);
  std::int64_t published() const { return sequence_; }

 private:
  ImuNodeOptions options_;
  Eigen::Matrix3d R_CameraImu_;
  bus::MessageBus& bus_;
  ImuSource& source_;
  std::optional<ImuReading> latest_;
  RateSchedule publish_schedule_;
  std::int64_t sequence_ = 0;
};

}  // namespace vine::nodes
