// The work of `vine camera synthesize | calibrate` as library functions
// (camera_calibration/camera_commands.hpp) called directly: views rendered through a known
// camera calibrate back to it and the files are written; above the rms limit nothing is;
// bad sources name themselves. tests/cli/camera_calibrate_test.cpp runs the commands.
#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

#include <filesystem>

#include "vine/camera_calibration/camera_commands.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::camcal {
namespace {

namespace fs = std::filesystem;
const std::string kTrueCamera = std::string(VINE_SOURCE_DIR) + "/config/cameras/tip_fisheye_170.yaml";

std::string freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vine_camera_commands_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// Twelve views of a 9x6 board (3 cm squares) through the true camera, once for the suite.
const std::string& views() {
  static const std::string dir = [] {
    ChessboardSynthesisOptions o;
    o.camera = kTrueCamera;
    o.out = freshDir("views");
    o.views = 12;
    o.samples = 4;
    o.seed = 3;
    const nlohmann::json written = synthesizeChessboardViews(o);
    EXPECT_EQ(written.at("views").size(), 12u);
    return o.out;
  }();
  return dir;
}

CameraCalibrateOptions calibrateOptions(const std::string& output) {
  CameraCalibrateOptions o;
  o.images = views();
  o.square_m = 0.03;
  o.output = output;
  return o;
}

TEST(CameraCommands, SynthesizedViewsCalibrateBackToTheCameraAndTheFilesAreWritten) {
  const std::string dir = freshDir("fit");
  const CameraCalibrateRun run = calibrateCamera(calibrateOptions(dir + "/fitted.yaml"));
  ASSERT_TRUE(run.passed) << run.report.dump();
  const KannalaBrandtCamera truth = visp::loadCamera(kTrueCamera), fitted = visp::loadCamera(dir + "/fitted.yaml");
  EXPECT_NEAR(fitted.px, truth.px, 0.01 * truth.px);
  EXPECT_NEAR(fitted.u0, truth.u0, 2.0);
  EXPECT_LT(run.report.at("rms_px").get<double>(), 0.5);
  EXPECT_EQ(run.report.at("views_used").get<int>() + run.report.at("views_rejected").get<int>(), 12);
  EXPECT_TRUE(fs::exists(dir + "/fitted.xml"));
  EXPECT_TRUE(fs::exists(dir + "/fitted_coverage.png"));
  EXPECT_EQ(run.report.at("written").size(), 3u);
}

TEST(CameraCommands, AboveTheRmsLimitNothingIsWritten) {
  const std::string dir = freshDir("limit");
  CameraCalibrateOptions o = calibrateOptions(dir + "/fitted.yaml");
  o.max_rms_px = 1e-6;
  const CameraCalibrateRun run = calibrateCamera(o);
  EXPECT_FALSE(run.passed);
  EXPECT_FALSE(run.report.contains("written"));
  EXPECT_FALSE(fs::exists(dir + "/fitted.yaml"));
  EXPECT_FALSE(fs::exists(dir + "/fitted.xml"));
}

TEST(CameraCommands, AMissingSourceAndAnEmptyFolderNameThemselves) {
  const std::string dir = freshDir("bad");
  try {
    readFrames(dir + "/none", 1);
    FAIL() << "read a missing source";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/none: no such folder or video file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readFrames(dir, 1), InvalidInput);  // no images in it
}

}  // namespace
}  // namespace vine::camcal
