#pragma once
// The work of `vine imu align` (apps/vine/imu_command.cpp holds its options): the rotation
// between the IMU and the camera from static poses (gravity seen by each), written to the IMU
// config as R_CameraImu_rpy_deg with its other lines untouched.
#include <nlohmann/json.hpp>
#include <string>

namespace vine::tools {

struct ImuAlignOptions {
  std::string poses_path;  // CSV imu_gx,imu_gy,imu_gz,camera_gx,camera_gy,camera_gz
  std::string imu_config_path = "config/imu.yaml";
  std::string output_path;  // default: the IMU config, updated in place
};

/// Fits and writes the rotation; returns the JSON the command prints. The IMU config must be
/// valid before it is touched; bad input throws vine::InvalidInput naming the file.
nlohmann::json alignImu(const ImuAlignOptions& options);

}  // namespace vine::tools
