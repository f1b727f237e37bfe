#pragma once
// Bosch BNO055 over its UART register protocol (BNO055 datasheet sec. 4.7), non-blocking:
//   write  host: AA 00 <reg> <len> <data...>   chip: EE 01 (WRITE_SUCCESS) or EE <error>
//   read   host: AA 01 <reg> <len>             chip: BB <len> <data...>  or EE <error>
// The driver configures the chip (CONFIG mode, SI units, NDOF fusion mode) and then reads
// one burst of 22 registers from QUA_DATA_W_LSB (0x20) to CALIB_STAT (0x35): quaternion
// (1 = 2^14 LSB), linear acceleration, gravity vector (1 m/s^2 = 100 LSB), temperature and
// calibration status. Responses that do not parse, and timeouts, are counted and retried.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

namespace vine::nodes {

namespace bno055 {
inline constexpr std::uint8_t kStart = 0xAA, kRead = 0x01, kWrite = 0x00;
inline constexpr std::uint8_t kReadResponse = 0xBB, kStatusResponse = 0xEE, kWriteSuccess = 0x01;
inline constexpr std::uint8_t kChipIdRegister = 0x00, kChipId = 0xA0;
inline constexpr std::uint8_t kQuaternionRegister = 0x20, kGravityRegister = 0x2E;
inline constexpr std::uint8_t kCalibStatRegister = 0x35, kUnitSelRegister = 0x3B, kOprModeRegister = 0x3D;
inline constexpr std::uint8_t kModeConfig = 0x00, kModeNdof = 0x0C;
inline constexpr std::uint8_t kBurstLength = kCalibStatRegister - kQuaternionRegister + 1;  // 22
inline constexpr double kGravityLsbPerMps2 = 100.0, kQuaternionLsb = 16384.0;
}  // namespace bno055

struct ImuReading {
  std::int64_t utime = 0;
  Eigen::Vector3d gravity_imu_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::uint8_t calibration_system = 0, calibration_gyro = 0, calibration_accel = 0, calibration_mag = 0;
};

/// Decodes the 22-byte burst from 0x20; false if the values are implausible.
bool decodeBno055Burst(const std::uint8_t* burst, ImuReading& out);

/// The protocol state machine; bytes in and out go through the caller (a serial port).
class Bno055Protocol {
 public:
  /// Bytes to send now (a request), if any is due at `now_us`.
  std::vector<std::uint8_t> nextRequest(std::int64_t now_us);
  /// Feeds received bytes; returns a reading when a data burst completes.
  std::optional<ImuReading> feed(const std::uint8_t* data, std::size_t size, std::int64_t now_us);
  bool configured() const { return stage_ == Stage::kStreaming; }
  std::int64_t errors() const { return errors_; }
  double request_timeout_ms = 50.0;

 private:
  enum class Stage { kCheckChip, kModeConfig, kUnits, kModeNdof, kStreaming };
  void fail();
  Stage stage_ = Stage::kCheckChip;
  bool awaiting_ = false;
  std::int64_t request_utime_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::int64_t errors_ = 0;
};

}  // namespace vine::nodes
