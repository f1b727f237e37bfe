#include "vine/nodes/bno055.hpp"

#include <cmath>

namespace vine::nodes {
namespace {

std::int16_t int16At(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0]) | (static_cast<std::uint16_t>(p[1]) << 8));
}

std::vector<std::uint8_t> readRequest(std::uint8_t reg, std::uint8_t length) {
  return {bno055::kStart, bno055::kRead, reg, length};
}

std::vector<std::uint8_t> writeRequest(std::uint8_t reg, std::uint8_t value) {
  return {bno055::kStart, bno055::kWrite, reg, 1, value};
}

}  // namespace

bool decodeBno055Burst(const std::uint8_t* burst, ImuReading& out) {
  using namespace bno055;
  const std::uint8_t* q = burst;  // 0x20..0x27: w, x, y, z
  out.orientation = Eigen::Quaterniond(int16At(q) / kQuaternionLsb, int16At(q + 2) / kQuaternionLsb,
                                       int16At(q + 4) / kQuaternionLsb, int16At(q + 6) / kQuaternionLsb);
  const std::uint8_t* g = burst + (kGravityRegister - kQuaternionRegister);
  out.gravity_imu_mps2 = Eigen::Vector3d(int16At(g), int16At(g + 2), int16At(g + 4)) / kGravityLsbPerMps2;
  const std::uint8_t calib = burst[kCalibStatRegister - kQuaternionRegister];
  out.calibration_system = (calib >> 6) & 3;
  out.calibration_gyro = (calib >> 4) & 3;
  out.calibration_accel = (calib >> 2) & 3;
  out.calibration_mag = calib & 3;
  // Gravity magnitude about 9.8 m/s^2 and a unit quaternion, or the burst is not trusted.
  const double g_norm = out.gravity_imu_mps2.norm();
  if (g_norm < 7.0 || g_norm > 12.5 || std::abs(out.orientation.norm() - 1.0) > 0.05) return false;
  out.orientation.normalize();
  return true;
}

void Bno055Protocol::fail() {
  ++errors_;
  awaiting_ = false;
  buffer_.clear();
}

std::vector<std::uint8_t> Bno055Protocol::nextRequest(std::int64_t now_us) {
  if (awaiting_ && (now_us - request_utime_) * 1e-3 > request_timeout_ms) fail();  // timed out
  if (awaiting_) return {};
  awaiting_ = true;
  request_utime_ = now_us;
  buffer_.clear();
  switch (stage_) {
    case Stage::kCheckChip: return readRequest(bno055::kChipIdRegister, 1);
    case Stage::kModeConfig: return writeRequest(bno055::kOprModeRegister, bno055::kModeConfig);
    case Stage::kUnits: return writeRequest(bno055::kUnitSelRegister, 0x00);  // m/s^2, Android orientation
    case Stage::kModeNdof: return writeRequest(bno055::kOprModeRegister, bno055::kModeNdof);
    case Stage::kStreaming: return readRequest(bno055::kQuaternionRegister, bno055::kBurstLength);
  }
  return {};
}

std::optional<ImuReading> Bno055Protocol::feed(const std::uint8_t* data, std::size_t size, std::int64_t now_us) {
  if (!awaiting_) return std::nullopt;  // unsolicited bytes: ignore
  buffer_.insert(buffer_.end(), data, data + size);
  if (buffer_.size() < 2) return std::nullopt;
  const std::uint8_t head = buffer_[0];
  if (head == bno055::kStatusResponse) {  // a write acknowledgement or an error
    const bool ok = buffer_[1] == bno055::kWriteSuccess && stage_ != Stage::kCheckChip && stage_ != Stage::kStreaming;
    if (!ok) {
      fail();
      return std::nullopt;
    }
    stage_ = static_cast<Stage>(static_cast<int>(stage_) + 1);
    awaiting_ = false;
    return std::nullopt;
  }
  if (head != bno055::kReadResponse) {
    fail();
    return std::nullopt;
  }
  const std::size_t length = buffer_[1];
  if (buffer_.size() < 2 + length) return std::nullopt;  // wait for the rest
  awaiting_ = false;
  if (stage_ == Stage::kCheckChip) {
    if (length == 1 && buffer_[2] == bno055::kChipId) {
      stage_ = Stage::kModeConfig;
    } else {
      fail();
    }
    return std::nullopt;
  }
  ImuReading reading;
  reading.utime = now_us;
  if (length != bno055::kBurstLength || buffer_.size() != 2 + length || !decodeBno055Burst(buffer_.data() + 2, reading)) {
    fail();
    return std::nullopt;
  }
  return reading;
}

}  // namespace vine::nodes
