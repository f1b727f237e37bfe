// `vine camera calibrate` on chessboard views rendered by `vine camera synthesize` through
// the shipped 170 degree fisheye: recovers its intrinsics, writes a camera YAML and a ViSP
// XML file that the other tools read back, drops a view taken with another camera, and
// refuses too few views, images without a board and unreadable images (exit 2, nothing
// written). `vine camera capture` names a missing device.
#include <gtest/gtest.h>

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpXmlParserCamera.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/run_command.hpp"
#include "vine/visp/camera.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/visp/fisheye_camera.hpp"

namespace vine {
namespace {

namespace fs = std::filesystem;
const std::string kCli = VINE_CLI;
const std::string kTrueCamera = std::string(VINE_SOURCE_DIR) + "/config/cameras/tip_fisheye_170.yaml";
const std::string kBoard = " --board 9x6 --square-m 0.03";

/// 20 views through the true camera: ctest's fixture camera_views_synthesize renders them
/// once (tests/CMakeLists.txt, the same command); run alone, the suite renders them here.
class CameraCalibrate : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    views_ = VINE_CAMERA_VIEWS;
    if (testing::fileExists(view(19))) return;
    const testing::CommandResult r = testing::runCommand(kCli + " camera synthesize --camera " + kTrueCamera + kBoard +
                                                         " --views 20 --seed 3 --out " + views_);
    ASSERT_EQ(r.exit_status, 0) << r.err;
  }
  static std::string view(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "/view_%03d.png", i);
    return views_ + name;
  }
  static testing::CommandResult calibrate(const std::string& images, const std::string& output, const std::string& extra = "") {
    return testing::runCommand(kCli + " camera calibrate --images " + images + kBoard + " --output " + output + extra);
  }
  static std::string views_;
};
std::string CameraCalibrate::views_;

/// Largest pixel distance between the two models' projections of rays up to `max_deg` off axis.
double largestProjectionDifferencePx(const KannalaBrandtCamera& a, const KannalaBrandtCamera& b, double max_deg) {
  const vpCameraParameters va = vine::visp::kannalaBrandtParameters(a), vb = vine::visp::kannalaBrandtParameters(b);
  double worst = 0.0;
  for (double deg = 0.0; deg <= max_deg; deg += 2.5) {
    for (double azimuth = 0.0; azimuth < 360.0; azimuth += 30.0) {
      const double t = std::tan(deg * M_PI / 180.0), x = t * std::cos(azimuth * M_PI / 180), y = t * std::sin(azimuth * M_PI / 180);
      double ua = 0, va_ = 0, ub = 0, vb_ = 0;
      vpMeterPixelConversion::convertPoint(va, x, y, ua, va_);
      vpMeterPixelConversion::convertPoint(vb, x, y, ub, vb_);
      worst = std::max(worst, std::hypot(ua - ub, va_ - vb_));
    }
  }
  return worst;
}

TEST_F(CameraCalibrate, RecoversTheSimulatedFisheyeAndWritesFilesTheOtherToolsRead) {
  const std::string out = testing::makeTemporaryDirectory("camera_calibrated");
  const testing::CommandResult r = calibrate(views_, out + "/tip.yaml", " --check " + out + "/check");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const KannalaBrandtCamera truth = visp::loadCameraYaml(kTrueCamera);
  const double px = j.at("px"), py = j.at("py"), u0 = j.at("u0"), v0 = j.at("v0"), rms = j.at("rms_px");
  std::printf("relative errors: px %.2e py %.2e u0 %.2e v0 %.2e; rms %.3f px; %d views; corners to %.1f deg\n",
              px / truth.px - 1, py / truth.py - 1, u0 / truth.u0 - 1, v0 / truth.v0 - 1, rms, j.at("views_used").get<int>(),
              j.at("max_corner_angle_deg").get<double>());
  EXPECT_NEAR(px / truth.px, 1.0, 0.005);
  EXPECT_NEAR(py / truth.py, 1.0, 0.005);
  EXPECT_NEAR(u0 / truth.u0, 1.0, 0.005);
  EXPECT_NEAR(v0 / truth.v0, 1.0, 0.005);
  EXPECT_LT(rms, 0.2);
  EXPECT_EQ(j.at("views_used").get<int>(), 20);
  EXPECT_EQ(j.at("views_rejected").get<int>(), 0);
  EXPECT_EQ(j.at("k").size(), 4u);
  EXPECT_GT(j.at("max_corner_angle_deg").get<double>(), 70.0);  // the views reach far out

  // The camera YAML, as the tracker, servo and simulator load it.
  const KannalaBrandtCamera yaml = visp::loadCameraYaml(out + "/tip.yaml");
  EXPECT_EQ(yaml.px, px);
  EXPECT_EQ(yaml.v0, v0);
  EXPECT_EQ(yaml.kb_coefficients[3], j.at("k")[3].get<double>());
  EXPECT_EQ(yaml.width, 640u);
  EXPECT_EQ(yaml.name, "tip");
  // Where the views reach, the recovered model puts points where the true one does.
  const double difference_px = largestProjectionDifferencePx(yaml, truth, 75.0);
  std::printf("largest projection difference up to 75 deg: %.3f px\n", difference_px);
  EXPECT_LT(difference_px, 0.5);

  // The ViSP XML file, read by vpXmlParserCamera itself.
  vpXmlParserCamera parser;
  vpCameraParameters visp;
  ASSERT_EQ(parser.parse(visp, out + "/tip.xml", "tip", vpCameraParameters::ProjWithKannalaBrandtDistortion),
            vpXmlParserCamera::SEQUENCE_OK);
  EXPECT_NEAR(visp.get_px(), px, 1e-9 * px);
  EXPECT_NEAR(visp.get_u0(), u0, 1e-9 * u0);
  EXPECT_NEAR(visp.getKannalaBrandtDistortionCoefficients()[0], j.at("k")[0].get<double>(), 1e-12);
  EXPECT_EQ(parser.getWidth(), 640u);

  const cv::Mat coverage = cv::imread(out + "/tip_coverage.png");
  EXPECT_EQ(coverage.cols, 640);
  EXPECT_EQ(coverage.rows, 480);
  ASSERT_EQ(j.at("check").size(), 4u);
  for (const nlohmann::json& c : j.at("check")) {
    EXPECT_TRUE(testing::fileExists(c.at("undistorted").get<std::string>()));
    EXPECT_LT(c.at("straightness_rms_px").get<double>(), 0.5) << c.dump();
  }
}

TEST_F(CameraCalibrate, DropsAViewTakenWithAnotherLens) {
  const std::string dir = testing::makeTemporaryDirectory("camera_mixed");
  for (int i = 0; i < 12; ++i) fs::copy_file(view(i), dir + "/a_" + std::to_string(100 + i) + ".png");
  KannalaBrandtCamera other = visp::loadCameraYaml(kTrueCamera);
  other.px *= 1.06;
  other.kb_coefficients[0] = 0.05;
  testing::writeFile(dir + "/other.yaml", visp::cameraYamlText(other, "another lens"));
  const std::string other_views = testing::makeTemporaryDirectory("camera_other_views");
  ASSERT_EQ(testing::runCommand(kCli + " camera synthesize --camera " + dir + "/other.yaml" + kBoard +
                                " --views 1 --max-angle-deg 60 --seed 5 --out " + other_views).exit_status, 0);
  fs::rename(other_views + "/view_000.png", dir + "/z_other_lens.png");
  fs::remove(dir + "/other.yaml");
  const std::string out = testing::makeTemporaryDirectory("camera_mixed_out");
  const testing::CommandResult r = calibrate(dir, out + "/cam.yaml");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("views_used").get<int>(), 12);
  EXPECT_EQ(j.at("views_rejected").get<int>(), 1);
  const nlohmann::json& last = j.at("views").back();
  EXPECT_NE(last.at("image").get<std::string>().find("z_other_lens.png"), std::string::npos);
  EXPECT_FALSE(last.at("used").get<bool>());
  EXPECT_LT(j.at("rms_px").get<double>(), 0.2);
}

TEST_F(CameraCalibrate, ReadsEveryNthFrameOfAVideo) {
  const std::string dir = testing::makeTemporaryDirectory("camera_video");
  {
    cv::VideoWriter video(dir + "/views.avi", cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                          cv::Size(640, 480), true);
    ASSERT_TRUE(video.isOpened());
    for (int i = 0; i < 20; ++i) {
      cv::Mat bgr;
      cv::cvtColor(cv::imread(view(i), cv::IMREAD_GRAYSCALE), bgr, cv::COLOR_GRAY2BGR);
      for (int repeat = 0; repeat < 3; ++repeat) video.write(bgr);  // frames 3i, 3i + 1, 3i + 2
    }
  }
  const testing::CommandResult r = calibrate(dir + "/views.avi", dir + "/cam.yaml", " --every 3");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("images").get<int>(), 20);
  EXPECT_EQ(j.at("views_used").get<int>(), 20);
  EXPECT_NE(j.at("views")[1].at("image").get<std::string>().find("views.avi#3"), std::string::npos);
  EXPECT_LT(j.at("rms_px").get<double>(), 0.2);
  EXPECT_NEAR(visp::loadCameraYaml(dir + "/cam.yaml").px / visp::loadCameraYaml(kTrueCamera).px, 1.0, 0.005);
}

TEST_F(CameraCalibrate, WarnsWhenTheCornersMissTheOuterField) {
  const std::string dir = testing::makeTemporaryDirectory("camera_central");
  ASSERT_EQ(testing::runCommand(kCli + " camera synthesize --camera " + kTrueCamera + kBoard +
                                " --views 8 --max-angle-deg 25 --out " + dir + "/views").exit_status, 0);
  const testing::CommandResult r = calibrate(dir + "/views", dir + "/cam.yaml");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_LT(nlohmann::json::parse(r.out).at("max_corner_angle_deg").get<double>(), 70.0);
  EXPECT_NE(r.err.find("of the 85 deg half field: beyond that the model is extrapolated"), std::string::npos) << r.err;
  EXPECT_EQ(calibrate(views_, dir + "/all.yaml").err.find("warning"), std::string::npos);
}

TEST_F(CameraCalibrate, FailsAboveTheRmsLimitWritingNothing) {
  const std::string out = testing::makeTemporaryDirectory("camera_rms_limit") + "/cam.yaml";
  const testing::CommandResult r = calibrate(views_, out, " --max-rms-px 0.001");
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_NE(r.err.find("is above --max-rms-px 0.001; nothing written"), std::string::npos) << r.err;
  EXPECT_FALSE(testing::fileExists(out));
  EXPECT_FALSE(testing::fileExists(fs::path(out).replace_extension(".xml").string()));
}

TEST_F(CameraCalibrate, RefusesTooFewViewsNoBoardAndUnreadableImagesWritingNothing) {
  const std::string out = testing::makeTemporaryDirectory("camera_refused") + "/cam.yaml";
  const auto expectRefused = [&](const std::string& images, const std::string& message) {
    const testing::CommandResult r = calibrate(images, out);
    EXPECT_EQ(r.exit_status, 2) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(testing::fileExists(out));
    EXPECT_FALSE(testing::fileExists(fs::path(out).replace_extension(".xml").string()));
  };
  const std::string few = testing::makeTemporaryDirectory("camera_few");
  for (int i = 0; i < 3; ++i) fs::copy_file(view(i), few + "/v" + std::to_string(i) + ".png");
  expectRefused(few, "too few views: the board was found in 3 image(s), need at least 6");

  const std::string blank = testing::makeTemporaryDirectory("camera_blank");
  cv::imwrite(blank + "/wall.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(120)));
  expectRefused(blank, "no 9x6 board found in any of the 1 image(s)");

  const std::string broken = testing::makeTemporaryDirectory("camera_broken");
  fs::copy_file(view(0), broken + "/good.png");
  testing::writeFile(broken + "/broken.png", "not a PNG");
  expectRefused(broken, "broken.png: cannot read the image");

  expectRefused(broken + "/missing", "missing: no such folder or video file");
  const testing::CommandResult r = testing::runCommand(kCli + " camera calibrate --images " + views_ +
                                                       " --board 9by6 --square-m 0.03 --output " + out);
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("--board: '9by6' is not COLSxROWS"), std::string::npos) << r.err;
  const std::string empty = testing::makeTemporaryDirectory("camera_empty");
  expectRefused(empty, "no images");
}

TEST(CameraCapture, AMissingDeviceIsAClearError) {
  const std::string dir = testing::makeTemporaryDirectory("camera_capture");
  const testing::CommandResult r =
      testing::runCommand(kCli + " camera capture --device /dev/vine_no_camera --board 9x6 --images " + dir + "/kept");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("/dev/vine_no_camera: no such camera device"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/kept"));
  // A device that is not a V4L2 camera.
  const testing::CommandResult not_camera =
      testing::runCommand(kCli + " camera capture --device /dev/null --board 9x6 --images " + dir + "/kept");
  EXPECT_EQ(not_camera.exit_status, 2);
  EXPECT_NE(not_camera.err.find("/dev/null: cannot open the camera"), std::string::npos) << not_camera.err;
  EXPECT_FALSE(fs::exists(dir + "/kept"));
}

TEST(CameraSynthesize, RefusesBadOptions) {
  const std::string dir = testing::makeTemporaryDirectory("camera_synth_bad");
  const std::string base = kCli + " camera synthesize --camera " + kTrueCamera + " --out " + dir + "/views";
  for (const auto& [option, message] : std::vector<std::pair<std::string, std::string>>{
           {" --views 0", "--views: must be in 1..1000"},
           {" --samples 0", "--samples: must be in 1..64"},
           {" --noise-dn -1", "--noise-dn: must be >= 0"},
           {" --square-m 0", "--square-m: must be finite and > 0"},
           {" --board 1x6", "--board: '1x6': each count of inner corners must be in 3..64"}}) {
    const testing::CommandResult r = testing::runCommand(base + option);
    EXPECT_EQ(r.exit_status, 2) << option;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/views"));
}

TEST(CameraCommands, HaveHelp) {
  for (const std::string sub : {"calibrate", "synthesize", "capture"}) {
    const testing::CommandResult r = testing::runCommand(kCli + " camera " + sub + " --help");
    EXPECT_EQ(r.exit_status, 0) << sub;
    EXPECT_NE(r.out.find("--board"), std::string::npos) << sub;
  }
}

}  // namespace
}  // namespace vine
