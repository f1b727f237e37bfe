// `vine imu align`: the rotation between the IMU and the camera from static poses: its
// options; the work is vine::tools' (tools/include/vine/tools/imu_align.hpp).
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/imu_align.hpp"

namespace vine::cli {

void addImuCommands(CLI::App& app) {
  CLI::App* imu = app.add_subcommand("imu", "Tip IMU set-up");
  imu->require_subcommand(1);
  auto o = std::make_shared<tools::ImuAlignOptions>();
  CLI::App* align = imu->add_subcommand(
      "align", "Rotation IMU -> camera from static poses: gravity seen by the IMU and gravity in the camera frame "
               "(from a gravity-aligned chessboard's pose), written to the IMU config as R_CameraImu_rpy_deg");
  align->add_option("--poses", o->poses_path,
                    "CSV with header imu_gx,imu_gy,imu_gz,camera_gx,camera_gy,camera_gz (one static pose per row)")
      ->required();
  align->add_option("--imu-config", o->imu_config_path, "IMU YAML to update")->capture_default_str();
  align->add_option("--output", o->output_path, "Write the updated IMU YAML here instead of in place");
  align->callback([o] { printJson(tools::alignImu(*o)); });
}

}  // namespace vine::cli
