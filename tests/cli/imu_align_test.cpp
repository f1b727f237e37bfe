// `vine imu align`: recovers a known IMU -> camera rotation from simulated static poses with
// noise, writes it into the IMU config (other lines kept) that vine-imu then reads; refuses
// degenerate poses and bad CSV with exit status 2 and nothing written.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <random>

#include "support/run_command.hpp"
#include "vine/io/process_configs.hpp"

namespace vine {
namespace {

std::string posesCsv(const Eigen::Matrix3d& R_CameraImu, int n, double noise_mps2, bool degenerate) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, noise_mps2);
  std::uniform_real_distribution<double> tilt(-1.2, 1.2);
  std::string csv = "imu_gx,imu_gy,imu_gz,camera_gx,camera_gy,camera_gz\n";
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d R_CameraWorld = degenerate ? Eigen::Matrix3d::Identity()
        : (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY())).toRotationMatrix();
    const Eigen::Vector3d g_camera = R_CameraWorld * Eigen::Vector3d(0, 0, -9.81);
    const Eigen::Vector3d g_imu = R_CameraImu.transpose() * g_camera + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    char row[256];
    std::snprintf(row, sizeof row, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", g_imu[0], g_imu[1], g_imu[2], g_camera[0], g_camera[1], g_camera[2]);
    csv += row;
  }
  return csv;
}

TEST(ImuAlign, RecoversAKnownRotationAndUpdatesTheConfig) {
  const std::string dir = testing::makeTemporaryDirectory("imu_align");
  const Eigen::Vector3d rpy_true(12.0, -30.0, 95.0);
  nodes::ImuNodeOptions truth;
  truth.R_CameraImu_rpy_deg = rpy_true;
  testing::writeFile(dir + "/poses.csv", posesCsv(truth.R_CameraImu(), 8, 0.02, false));
  testing::writeFile(dir + "/imu.yaml", "# my IMU\nbackend: sim\nR_CameraImu_rpy_deg: [0, 0, 0]\npublish_rate_hz: 100\n");
  const testing::CommandResult r = testing::runCommand(std::string(VINE_CLI) + " imu align --poses " + dir +
                                                       "/poses.csv --imu-config " + dir + "/imu.yaml");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LT(j.at("rms_angle_deg").get<double>(), 0.5);
  const io::ImuProcessConfig loaded = io::loadImuConfig(dir + "/imu.yaml");
  const Eigen::Matrix3d R = loaded.imu.R_CameraImu();
  EXPECT_LT(Eigen::AngleAxisd(R * truth.R_CameraImu().transpose()).angle() * 180 / M_PI, 0.5);
  const std::string text = testing::readFile(dir + "/imu.yaml");
  EXPECT_NE(text.find("# my IMU\n"), std::string::npos);
  EXPECT_NE(text.find("publish_rate_hz: 100"), std::string::npos);
}

TEST(ImuAlign, RefusesDegeneratePosesAndBadFiles) {
  const std::string dir = testing::makeTemporaryDirectory("imu_align_bad");
  const std::string config = "backend: sim\n";
  testing::writeFile(dir + "/imu.yaml", config);
  testing::writeFile(dir + "/same.csv", posesCsv(Eigen::Matrix3d::Identity(), 5, 0.0, true));
  testing::CommandResult r = testing::runCommand(std::string(VINE_CLI) + " imu align --poses " + dir + "/same.csv --imu-config " + dir + "/imu.yaml");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("do not span two dimensions"), std::string::npos) << r.err;
  testing::writeFile(dir + "/bad.csv", "imu_gx,imu_gy,imu_gz,camera_gx,camera_gy,camera_gz\n1,2,x,4,5,6\n");
  r = testing::runCommand(std::string(VINE_CLI) + " imu align --poses " + dir + "/bad.csv --imu-config " + dir + "/imu.yaml");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("bad.csv:2:3: imu_gz"), std::string::npos) << r.err;
  EXPECT_EQ(testing::readFile(dir + "/imu.yaml"), config);  // untouched
}

}  // namespace
}  // namespace vine
