#include "vine/tools/imu_align.hpp"

#include <regex>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/rotation_alignment.hpp"
#include "vine/tools/json_support.hpp"

namespace vine::tools {
namespace {

// The IMU config text with R_CameraImu_rpy_deg replaced (or added), other lines untouched.
std::string withRotation(const std::string& text, const Eigen::Vector3d& rpy_deg) {
  const std::string line = "R_CameraImu_rpy_deg: [" + io::formatNumber(rpy_deg[0]) + ", " + io::formatNumber(rpy_deg[1]) +
                           ", " + io::formatNumber(rpy_deg[2]) + "]    # from vine imu align";
  const std::regex existing(R"(^R_CameraImu_rpy_deg:.*$)", std::regex::multiline);
  if (std::regex_search(text, existing)) return std::regex_replace(text, existing, line);
  return text + (text.empty() || text.back() == '\n' ? "" : "\n") + line + "\n";
}

}  // namespace

nlohmann::json alignImu(const ImuAlignOptions& o) {
  static const std::vector<std::string> kColumns = {"imu_gx", "imu_gy", "imu_gz", "camera_gx", "camera_gy", "camera_gz"};
  const io::NumericTable poses = io::readNumericCsv(o.poses_path, kColumns);
  std::vector<Eigen::Vector3d> in_camera, in_imu;
  for (std::size_t r = 0; r < poses.rows(); ++r) {
    in_imu.emplace_back(poses.at(r, 0), poses.at(r, 1), poses.at(r, 2));
    in_camera.emplace_back(poses.at(r, 3), poses.at(r, 4), poses.at(r, 5));
  }
  RotationAlignment alignment;
  try {
    alignment = alignDirections(in_camera, in_imu);  // g_camera = R_CameraImu g_imu
  } catch (const InvalidInput& e) {
    throw InvalidInput(o.poses_path + ": " + e.what());
  }
  const Eigen::Vector3d rpy_deg = nodes::ImuNodeOptions::rpyDegFrom(alignment.R_AB);
  io::loadImuConfig(o.imu_config_path);  // the file must be valid before we touch it
  const std::string updated = withRotation(io::readTextFile(o.imu_config_path), rpy_deg);
  const std::string output = o.output_path.empty() ? o.imu_config_path : o.output_path;
  io::writeTextFileAtomically(output, updated);
  return {{"R_CameraImu", matrixRowsJson(alignment.R_AB)},
             {"R_CameraImu_rpy_deg", {rpy_deg[0], rpy_deg[1], rpy_deg[2]}},
             {"rms_angle_deg", alignment.rms_angle_rad / kRadPerDeg},
             {"poses", poses.rows()},
             {"written", output}};
}


}  // namespace vine::tools
