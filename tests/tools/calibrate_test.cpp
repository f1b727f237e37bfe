// The work of `vine calibrate` as library functions (tools/calibrate.hpp) called directly:
// the shipped synthetic set (data/calibration/) regenerates and fits, the report's figures
// are drawn in the one plotting style (legends and colour bars named with units, PNG and
// PDF), and bad input names the file and line. tests/cli/calibrate_cli_test.cpp runs the
// commands (the same functions) as a user would.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/kinematics.hpp"
#include "vine/tools/calibrate.hpp"

namespace vine::tools {
namespace {

const std::string kSource = VINE_SOURCE_DIR;
const std::string kData = kSource + "/data/calibration";

nlohmann::json figureJson(const std::string& png_path) {
  const std::filesystem::path p(png_path);
  return nlohmann::json::parse(testing::readFile((p.parent_path() / (p.stem().string() + ".json")).string()));
}

// Every series of every panel of a figure's data file.
std::vector<nlohmann::json> seriesOf(const nlohmann::json& figure) {
  std::vector<nlohmann::json> all;
  for (const nlohmann::json& panel : figure.at("panels")) {
    for (const nlohmann::json& s : panel.at("series")) all.push_back(s);
  }
  return all;
}

// The same numbers to 1e-12 (the streams are the same on every platform up to libm rounding).
void expectSameCsv(const std::string& path, const std::string& expected_path, const std::vector<std::string>& columns) {
  const io::NumericTable a = io::readNumericCsv(path, columns), b = io::readNumericCsv(expected_path, columns);
  ASSERT_EQ(a.values.size(), b.values.size()) << path;
  for (std::size_t k = 0; k < a.values.size(); ++k) EXPECT_NEAR(a.values[k], b.values[k], 1e-12) << path << " value " << k;
}

bool hasLabelContaining(const std::vector<nlohmann::json>& series, const std::string& text) {
  for (const nlohmann::json& s : series) {
    if (s.value("label", "").find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(CalibrateTools, TheShippedSetRegeneratesFromItsDocumentedOptions) {
  const std::string dir = testing::makeTemporaryDirectory("calibrate_synth");
  SynthesizeCalibrationOptions o;  // data/calibration/README.md
  o.robot_path = kData + "/true_robot.yaml";
  o.output_dir = dir;
  o.data.random_samples = 50;
  o.data.primary_pressure_kpa = 6.9;
  o.data.alpha = 1.0;
  o.data.noise_m = 0.002;
  o.data.outliers = 3;
  o.data.seed = 2026;
  o.base_in_tracker.R_TrackerBase = rotationFromVectorDeg({25.0, -40.0, 130.0});
  o.base_in_tracker.p_TrackerBase_Tracker = {0.35, -0.2, 0.55};
  runSynthesizeCalibration(o);
  expectSameCsv(dir + "/samples.csv", kData + "/samples.csv", {"alpha", "p1_kpa", "p2_kpa", "p3_kpa", "x_m", "y_m", "z_m"});
  expectSameCsv(dir + "/growth_trials.csv", kData + "/growth_trials.csv", {"pressure_kpa", "length_m", "x_m", "y_m"});
  nlohmann::json truth = nlohmann::json::parse(testing::readFile(dir + "/truth.json"));
  EXPECT_EQ(truth.at("robot"), o.robot_path);  // the shipped file names it from the repository root
  truth["robot"] = "data/calibration/true_robot.yaml";
  EXPECT_EQ(truth, nlohmann::json::parse(testing::readFile(kData + "/truth.json")));
}

TEST(CalibrateTools, FitsTheShippedSetAndDrawsTheReportWithLegendsAndAColourBar) {
  const std::string dir = testing::makeTemporaryDirectory("calibrate_fit");
  CalibrateOptions o;
  o.robot_path = kSource + "/config/robot.yaml";
  o.data_path = kData + "/samples.csv";
  o.output_path = dir + "/fitted.yaml";
  o.report_dir = dir + "/report";
  o.holdout = 0.2;
  const nlohmann::json j = runCalibrate(o);
  EXPECT_EQ(j.at("n_samples").get<int>(), 53);
  EXPECT_LT(j.at("median_error_m").get<double>(), 0.005);  // 2 mm noise per axis: median |n| 3.1 mm
  EXPECT_NO_THROW(io::loadRobotYaml(o.output_path));
  EXPECT_EQ(nlohmann::json::parse(testing::readFile(o.report_dir + "/calibration.json")), j);
  for (const std::string name : {"tips", "errors"}) {
    EXPECT_TRUE(testing::fileExists(o.report_dir + "/" + name + ".png")) << name;
    EXPECT_TRUE(testing::fileExists(o.report_dir + "/" + name + ".pdf")) << name;
  }
  const std::vector<nlohmann::json> tips = seriesOf(figureJson(o.report_dir + "/tips.png"));
  for (const nlohmann::json& s : tips) EXPECT_NE(s.at("kind"), "scatter") << "the older per-point drawing calls";
  EXPECT_TRUE(hasLabelContaining(tips, "[mm]"));  // the colour bar: error with its unit
  EXPECT_TRUE(hasLabelContaining(tips, "held out of the fit"));
  EXPECT_TRUE(hasLabelContaining(tips, "steering surface"));
  const std::vector<nlohmann::json> errors = seriesOf(figureJson(o.report_dir + "/errors.png"));
  EXPECT_TRUE(hasLabelContaining(errors, "fitted"));
  EXPECT_TRUE(hasLabelContaining(errors, "held out of the fit"));
  EXPECT_TRUE(hasLabelContaining(errors, "median"));
}

TEST(CalibrateTools, GrowthAndCurvatureRecoverEq52AndLabelTheirCurves) {
  const std::string dir = testing::makeTemporaryDirectory("calibrate_curvature");
  GrowthOptions g;
  g.data_path = kData + "/growth_trials.csv";
  g.output_path = dir + "/curvature.csv";
  g.plot_path = dir + "/fig15.png";
  EXPECT_EQ(runGrowth(g).at("trials").size(), 4u);
  EXPECT_TRUE(hasLabelContaining(seriesOf(figureJson(g.plot_path)), "constant curvature fit"));
  CurvatureOptions c;
  c.data_path = g.output_path;
  c.robot_path = kData + "/true_robot.yaml";
  c.plot_path = dir + "/fig14.png";
  const nlohmann::json eq52 = runCurvature(c);
  const auto exact = KinematicsModel(io::loadRobotYaml(c.robot_path)).curvatureCoefficients(0);
  EXPECT_LT(std::abs(eq52.at("k1_per_m_kpa").at("value").get<double>() - exact.k1_per_m_kpa),
            3.0 * eq52.at("k1_per_m_kpa").at("std").get<double>());
  const std::vector<nlohmann::json> fig14 = seriesOf(figureJson(c.plot_path));
  EXPECT_TRUE(hasLabelContaining(fig14, "Eq. 52 fit"));
  EXPECT_TRUE(hasLabelContaining(fig14, "the robot file's model"));
  EXPECT_TRUE(hasLabelContaining(fig14, "measured"));
  EXPECT_TRUE(testing::fileExists(dir + "/fig14.pdf"));
}

TEST(CalibrateTools, BadSamplesNameFileLineAndColumnAndWriteNothing) {
  const std::string dir = testing::makeTemporaryDirectory("calibrate_bad");
  const std::string data = dir + "/samples.csv";
  testing::writeFile(data, "alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m\n1,0,0,0,0,0,0.4\n1,nan,0,0,0,0,0.4\n");
  try {
    readTipSamples(data);
    FAIL() << "accepted NaN";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(data + ":3"), std::string::npos) << e.what();
  }
  CalibrateOptions o;
  o.robot_path = kSource + "/config/robot.yaml";
  o.data_path = data;
  o.output_path = dir + "/fitted.yaml";
  o.loss = "square";
  EXPECT_THROW(runCalibrate(o), InvalidInput);
  EXPECT_FALSE(testing::fileExists(o.output_path));
}

}  // namespace
}  // namespace vine::tools
