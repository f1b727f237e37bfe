#include "vine/nodes/imu_node.hpp"

#include <algorithm>
#include <cmath>

#include "vine/config_error.hpp"

namespace vine::nodes {

Bno055Source::Bno055Source(const std::string& device_path, int baud) : port_(device_path, baud) {}

std::optional<ImuReading> Bno055Source::poll(std::int64_t now_us) {
  bytes_.clear();
  port_.readAvailable(bytes_);
  std::optional<ImuReading> reading;
  if (!bytes_.empty()) reading = protocol_.feed(bytes_.data(), bytes_.size(), now_us);
  const std::vector<std::uint8_t> request = protocol_.nextRequest(now_us);
  if (!request.empty()) port_.writeBytes(request.data(), request.size());
  return reading;
}

SimImuSource::SimImuSource(bus::MessageBus& bus)
    : raw_(bus, kSimImuRawChannel, [this](const vine_lcm::imu_t& m) { pending_ = m; }) {}

std::optional<ImuReading> SimImuSource::poll(std::int64_t now_us) {
  if (!pending_) return std::nullopt;
  ImuReading r;
  r.utime = now_us;
  r.gravity_imu_mps2 = Eigen::Vector3d(pending_->gravity_camera_mps2[0], pending_->gravity_camera_mps2[1],
                                       pending_->gravity_camera_mps2[2]);
  r.orientation = Eigen::Quaterniond(pending_->orientation_wxyz[0], pending_->orientation_wxyz[1],
                                     pending_->orientation_wxyz[2], pending_->orientation_wxyz[3]);
  r.calibration_system = static_cast<std::uint8_t>(pending_->calibration_system);
  r.calibration_gyro = static_cast<std::uint8_t>(pending_->calibration_gyro);
  r.calibration_accel = static_cast<std::uint8_t>(pending_->calibration_accel);
  r.calibration_mag = static_cast<std::uint8_t>(pending_->calibration_mag);
  pending_.reset();
  return r;
}

void ImuNodeOptions::validate() const {
  if (!std::isfinite(publish_rate_hz) || publish_rate_hz <= 0.0) {
    throw ConfigError("publish_rate_hz", "must be finite and > 0");
  }
  if (!R_CameraImu_rpy_deg.allFinite()) throw ConfigError("R_CameraImu_rpy_deg", "must be finite");
}

Eigen::Matrix3d ImuNodeOptions::R_CameraImu() const {
  const Eigen::Vector3d r = R_CameraImu_rpy_deg * (M_PI / 180.0);
  return (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d ImuNodeOptions::rpyDegFrom(const Eigen::Matrix3d& R) {
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return Eigen::Vector3d(roll, pitch, yaw) * (180.0 / M_PI);
}

ImuNode::ImuNode(const ImuNodeOptions& options, bus::MessageBus& bus, ImuSource& source)
    : options_(options), bus_(bus), source_(source), publish_schedule_(options.publish_rate_hz) {
  options_.validate();
  R_CameraImu_ = options_.R_CameraImu();
}

void ImuNode::step(std::int64_t now_us) {
  if (std::optional<ImuReading> reading = source_.poll(now_us)) latest_ = reading;
  if (!latest_ || !publish_schedule_.due(now_us)) return;
  vine_lcm::imu_t m{};
  m.utime = now_us;
  m.sequence = ++sequence_;
  const Eigen::Vector3d g_camera = R_CameraImu_ * latest_->gravity_imu_mps2;
  for (int k = 0; k < 3; ++k) m.gravity_camera_mps2[k] = g_camera[k];
  const Eigen::Quaterniond q = latest_->orientation;
  m.orientation_wxyz[0] = q.w();
  m.orientation_wxyz[1] = q.x();
  m.orientation_wxyz[2] = q.y();
  m.orientation_wxyz[3] = q.z();
  m.calibration_system = static_cast<std::int8_t>(latest_->calibration_system);
  m.calibration_gyro = static_cast<std::int8_t>(latest_->calibration_gyro);
  m.calibration_accel = static_cast<std::int8_t>(latest_->calibration_accel);
  m.calibration_mag = static_cast<std::int8_t>(latest_->calibration_mag);
  bus::publish(bus_, bus::channels::kImu, m);
}

}  // namespace vine::nodes
