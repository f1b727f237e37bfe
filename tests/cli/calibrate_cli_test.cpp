// `vine calibrate ...` used as a user would: the shipped synthetic set is fitted back to its
// truth, every option does what it says, the data regenerate from the documented command, and
// every kind of bad input gives exit status 2, one message naming line and column (or key),
// and no output file.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/kinematics.hpp"

namespace vine {
namespace {

using testing::CommandResult;
using testing::fileExists;
using testing::runCommand;

const std::string kVine = VINE_CLI;
const std::string kSource = VINE_SOURCE_DIR;
const std::string kNominal = kSource + "/config/robot.yaml";
const std::string kData = kSource + "/data/calibration";
const std::string kHeader = "alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m\n";
const double kNoiseM = 0.002;  // data/calibration/README.md
// Median of |n| for n ~ N(0, sigma^2 I_3) is 1.538 sigma.
const double kMedianNormPerSigma = 1.5382;

CommandResult vine(const std::string& args) { return runCommand(kVine + " " + args); }

std::string freshDir(const std::string& name) { return testing::makeTemporaryDirectory(name); }

nlohmann::json jsonOf(const CommandResult& r) {
  EXPECT_EQ(r.exit_status, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

void expectBadInput(const CommandResult& r, const std::vector<std::string>& message_parts) {
  EXPECT_EQ(r.exit_status, 2) << r.err;
  for (const std::string& part : message_parts) {
    EXPECT_NE(r.err.find(part), std::string::npos) << "missing '" << part << "' in: " << r.err;
  }
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// `vine calibrate` on `data` (a file path); checks that bad input leaves no output behind.
struct CalibrateRun {
  std::string dir, output, report;
  CommandResult result;
};

CalibrateRun calibrateFile(const std::string& data, const std::string& extra = "",
                  const std::string& robot = kNominal) {
  CalibrateRun run;
  run.dir = freshDir("calibrate");
  run.output = run.dir + "/fitted.yaml";
  run.report = run.dir + "/report";
  run.result = vine("calibrate --robot " + robot + " --data " + data + " --output " + run.output +
                    " --report " + run.report + " " + extra);
  return run;
}

CalibrateRun calibrateText(const std::string& csv, const std::string& extra = "") {
  const std::string path = freshDir("data") + "/samples.csv";
  testing::writeFile(path, csv);
  return calibrateFile(path, extra);
}

void expectNothingWritten(const CalibrateRun& run) {
  EXPECT_FALSE(fileExists(run.output));
  EXPECT_FALSE(fileExists(run.output + ".tmp"));
  EXPECT_FALSE(fileExists(run.report));
}

std::string shippedSamples() { return testing::readFile(kData + "/samples.csv"); }

// The shipped samples with line `line` (1-based, header is 1) replaced.
std::string samplesWithLine(int line, const std::string& replacement) {
  std::string text = shippedSamples();
  std::size_t start = 0;
  for (int k = 1; k < line; ++k) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  return text.replace(start, end - start, replacement);
}

std::string firstRows(int rows) {
  std::string text = shippedSamples();
  std::size_t end = 0;
  for (int k = 0; k <= rows; ++k) end = text.find('\n', end) + 1;
  return text.substr(0, end);
}

double value(const nlohmann::json& j, const std::string& name) {
  return j.at("parameters").at(name).at("value").get<double>();
}
double stdOf(const nlohmann::json& j, const std::string& name) {
  return j.at("parameters").at(name).at("std").get<double>();
}

bool isPng(const std::string& path) {
  return testing::readFile(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
}

// ---- the shipped synthetic set ----

TEST(CliCalibrate, FitsTheShippedSetBackToItsTruthModuloTheGauges) {
  const CalibrateRun run = calibrateFile(kData + "/samples.csv");
  const nlohmann::json j = jsonOf(run.result);
  EXPECT_EQ(j.at("n_samples").get<int>(), 53);
  for (const char* key : {"mean_error_m", "median_error_m", "max_error_m", "parameters",
                          "base_in_tracker", "fixed", "warnings"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_FALSE(j.contains("holdout_mean_error_m"));
  EXPECT_TRUE(j.at("warnings").empty()) << j.at("warnings");
  // Inliers at the noise floor (the median ignores the three outliers).
  EXPECT_LT(j.at("median_error_m").get<double>(), 1.25 * kMedianNormPerSigma * kNoiseM);
  EXPECT_GT(j.at("max_error_m").get<double>(), 0.05);  // an outlier, not fitted away

  // The truth, in the fit's gauge: stiffnesses relative to K, angles relative to psi_1.
  const RobotParameters truth = io::loadRobotYaml(kData + "/true_robot.yaml");
  const RobotParameters nominal = io::loadRobotYaml(kNominal);
  const double scale = nominal.backbone.axial_stiffness_n_per_m / truth.backbone.axial_stiffness_n_per_m;
  const double delta = nominal.spams[0].angle_rad - truth.spams[0].angle_rad;
  std::map<std::string, double> expected = {
      {"backbone.equilibrium_length_m", truth.backbone.equilibrium_length_m},
      {"backbone.bending_stiffness_nm_per_rad", truth.backbone.bending_stiffness_nm_per_rad * scale}};
  for (int i = 0; i < 3; ++i) {
    const std::string spam = "spams[" + std::to_string(i) + "].";
    expected[spam + "equilibrium_length_m"] = truth.spams[i].equilibrium_length_m;
    expected[spam + "stiffness_per_kpa_n_per_m"] = truth.spams[i].stiffness_per_kpa_n_per_m * scale;
    if (i > 0) expected[spam + "angle_rad"] = truth.spams[i].angle_rad + delta;
  }
  ASSERT_EQ(j.at("parameters").size(), expected.size());
  for (const auto& [name, truth_value] : expected) {
    EXPECT_LT(std::abs(value(j, name) - truth_value), 3.0 * stdOf(j, name)) << name;
  }
  EXPECT_EQ(j.at("fixed").at("backbone.axial_stiffness_n_per_m").at("value").get<double>(),
            nominal.backbone.axial_stiffness_n_per_m);
  EXPECT_NE(j.at("fixed").at("spams[0].angle_rad").at("reason").get<std::string>().find("gauge"),
            std::string::npos);
  EXPECT_TRUE(j.at("fixed").contains("backbone.diameter_m"));

  // The registration, rotated back by the angle gauge, is the truth's.
  const nlohmann::json truth_json = nlohmann::json::parse(testing::readFile(kData + "/truth.json"));
  Eigen::Matrix3d R_fit, R_true;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R_fit(r, c) = j.at("base_in_tracker").at("rotation")[r][c].get<double>();
      R_true(r, c) = truth_json.at("base_in_tracker").at("rotation")[r][c].get<double>();
    }
    EXPECT_NEAR(j.at("base_in_tracker").at("translation_m")[r].get<double>(),
                truth_json.at("base_in_tracker").at("translation_m")[r].get<double>(), 0.02);
  }
  const Eigen::Matrix3d R_gauged = R_fit * Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT(Eigen::AngleAxisd(R_gauged.transpose() * R_true).angle(), 0.05);

  // FITTED.yaml is a complete robot file that `vine kinematics` accepts.
  EXPECT_EQ(vine("kinematics fk --robot " + run.output + " --pressures 3,1,0.5").exit_status, 0);
  const RobotParameters fitted = io::loadRobotYaml(run.output);
  EXPECT_NEAR(fitted.backbone.equilibrium_length_m, value(j, "backbone.equilibrium_length_m"), 1e-15);
  EXPECT_EQ(fitted.limits.max_pressure_kpa, nominal.limits.max_pressure_kpa);

  // The report: two PNGs and the same JSON.
  EXPECT_TRUE(isPng(run.report + "/tips.png"));
  EXPECT_TRUE(isPng(run.report + "/errors.png"));
  EXPECT_EQ(nlohmann::json::parse(testing::readFile(run.report + "/calibration.json")), j);
}

// Numbers of two CSV files with the same header, compared to `tolerance`.
void expectSameCsv(const std::string& a, const std::string& b, const std::vector<std::string>& columns,
                   double tolerance) {
  const io::NumericTable ta = io::readNumericCsv(a, columns), tb = io::readNumericCsv(b, columns);
  ASSERT_EQ(ta.values.size(), tb.values.size()) << a << " vs " << b;
  for (std::size_t k = 0; k < ta.values.size(); ++k) {
    EXPECT_NEAR(ta.values[k], tb.values[k], tolerance * (1.0 + std::abs(tb.values[k]))) << a << " #" << k;
  }
}

// The command in data/calibration/README.md regenerates the shipped files.
TEST(CliCalibrate, TheShippedSetRegeneratesFromTheDocumentedCommand) {
  const std::string dir = freshDir("synth");
  const CommandResult r = runCommand(
      "cd " + kSource + " && " + kVine +
      " calibrate synthesize --robot data/calibration/true_robot.yaml --output-dir " + dir +
      " --samples 50 --primary-pressure-kpa 6.9 --alpha 1 --noise-m 0.002 --outliers 3 --seed 2026"
      " --tracker-rotation-vector-deg 25,-40,130 --tracker-translation-m 0.35,-0.2,0.55"
      " --growth-pressures-kpa 1.241,3.827,6.412,8.998 --growth-spam 1 --growth-step-m 0.04"
      " --growth-noise-m 0.003");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  expectSameCsv(dir + "/samples.csv", kData + "/samples.csv",
                {"alpha", "p1_kpa", "p2_kpa", "p3_kpa", "x_m", "y_m", "z_m"}, 1e-12);
  expectSameCsv(dir + "/growth_trials.csv", kData + "/growth_trials.csv",
                {"pressure_kpa", "length_m", "x_m", "y_m"}, 1e-12);
  EXPECT_EQ(nlohmann::json::parse(testing::readFile(dir + "/truth.json")),
            nlohmann::json::parse(testing::readFile(kData + "/truth.json")));
  const std::string curvature = dir + "/curvature.csv";
  ASSERT_EQ(vine("calibrate growth --data " + dir + "/growth_trials.csv --output " + curvature).exit_status, 0);
  expectSameCsv(curvature, kData + "/curvature.csv", {"pressure_kpa", "curvature_per_m"}, 1e-9);
}

TEST(CliCalibrate, GrowthTrialsAndEq52RecoverTheTruthsCurve) {
  const std::string dir = freshDir("curv");
  const nlohmann::json growth = jsonOf(vine("calibrate growth --data " + kData +
                                            "/growth_trials.csv --output " + dir +
                                            "/curvature.csv --plot " + dir + "/fig15.png"));
  ASSERT_EQ(growth.at("trials").size(), 4u);
  const KinematicsModel truth(io::loadRobotYaml(kData + "/true_robot.yaml"));
  const auto exact = truth.curvatureCoefficients(0);
  for (const nlohmann::json& t : growth.at("trials")) {
    const double expected = exact.curvatureAt(t.at("pressure_kpa").get<double>());
    EXPECT_LT(std::abs(t.at("curvature_per_m").at("value").get<double>() - expected),
              3.0 * t.at("curvature_per_m").at("std").get<double>());
  }
  EXPECT_TRUE(isPng(dir + "/fig15.png"));
  const nlohmann::json eq52 = jsonOf(vine("calibrate curvature --data " + dir + "/curvature.csv --robot " +
                                          kData + "/true_robot.yaml --spam 1 --plot " + dir + "/fig14.png"));
  EXPECT_LT(std::abs(eq52.at("k1_per_m_kpa").at("value").get<double>() - exact.k1_per_m_kpa),
            3.0 * eq52.at("k1_per_m_kpa").at("std").get<double>());
  EXPECT_LT(std::abs(eq52.at("k2_per_kpa").at("value").get<double>() - exact.k2_per_kpa),
            3.0 * eq52.at("k2_per_kpa").at("std").get<double>());
  EXPECT_EQ(eq52.at("model").at("k1_per_m_kpa").get<double>(), exact.k1_per_m_kpa);
  EXPECT_EQ(eq52.at("n_samples").get<int>(), 4);
  EXPECT_TRUE(isPng(dir + "/fig14.png"));
}

// ---- options ----

TEST(CliCalibrate, BaseFrameFitsWithoutRegistration) {
  const std::string dir = freshDir("base");
  ASSERT_EQ(vine("calibrate synthesize --robot " + kData + "/true_robot.yaml --output-dir " + dir +
                 " --base-frame --outliers 0 --seed 5").exit_status, 0);
  const CalibrateRun run = calibrateFile(dir + "/samples.csv", "--base-frame");
  const nlohmann::json j = jsonOf(run.result);
  EXPECT_TRUE(j.at("fixed").contains("base_in_tracker"));
  EXPECT_FALSE(j.at("fixed").contains("spams[0].angle_rad"));  // no angle gauge
  EXPECT_TRUE(j.at("parameters").contains("spams[0].angle_rad"));
  EXPECT_EQ(j.at("free_parameters").get<int>(), 11);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(j.at("base_in_tracker").at("rotation")[r][c].get<double>(), r == c);
  }
  const RobotParameters truth = io::loadRobotYaml(kData + "/true_robot.yaml");
  EXPECT_LT(std::abs(value(j, "spams[0].angle_rad") - truth.spams[0].angle_rad), 3 * stdOf(j, "spams[0].angle_rad"));
  EXPECT_LT(j.at("mean_error_m").get<double>(), 1.1 * std::sqrt(8 / M_PI) * kNoiseM);
}

TEST(CliCalibrate, FixAnglesKeepsTheInitialAngles) {
  const CalibrateRun run = calibrateFile(kData + "/samples.csv", "--fix-angles");
  const nlohmann::json j = jsonOf(run.result);
  const RobotParameters nominal = io::loadRobotYaml(kNominal), fitted = io::loadRobotYaml(run.output);
  for (int i = 0; i < 3; ++i) {
    const std::string name = "spams[" + std::to_string(i) + "].angle_rad";
    EXPECT_FALSE(j.at("parameters").contains(name));
    EXPECT_NE(j.at("fixed").at(name).at("reason").get<std::string>().find("fix-angles"), std::string::npos);
    EXPECT_NEAR(fitted.spams[i].angle_rad, nominal.spams[i].angle_rad, 1e-12);
  }
  EXPECT_EQ(j.at("free_parameters").get<int>(), 14);
  // The nominal angles are 6-11 degrees off the truth: the held fit is visibly worse.
  const nlohmann::json free_angles = jsonOf(calibrateFile(kData + "/samples.csv").result);
  EXPECT_GT(j.at("median_error_m").get<double>(), 1.5 * free_angles.at("median_error_m").get<double>());
}

TEST(CliCalibrate, LossHoldoutNoiseAndRegistrationOnlyOptions) {
  const std::string data = kData + "/samples.csv";
  const nlohmann::json plain = jsonOf(calibrateFile(data, "--loss none").result);
  const nlohmann::json cauchy = jsonOf(calibrateFile(data, "--loss cauchy --loss-scale-m 0.005").result);
  EXPECT_EQ(plain.at("loss").at("type"), "none");
  EXPECT_EQ(cauchy.at("loss").at("scale_m").get<double>(), 0.005);
  // The three outliers drag plain least squares; the robust fit keeps the inliers tight.
  EXPECT_GT(plain.at("median_error_m").get<double>(), 1.5 * cauchy.at("median_error_m").get<double>());

  const nlohmann::json holdout = jsonOf(calibrateFile(data, "--holdout 0.2 --seed 3").result);
  EXPECT_EQ(holdout.at("n_holdout_samples").get<int>(), 11);
  EXPECT_EQ(holdout.at("n_fit_samples").get<int>(), 42);
  EXPECT_GT(holdout.at("holdout_mean_error_m").get<double>(), 0.0);
  const nlohmann::json other_seed = jsonOf(calibrateFile(data, "--holdout 0.2 --seed 4").result);
  EXPECT_NE(other_seed.at("holdout_mean_error_m"), holdout.at("holdout_mean_error_m"));

  // --noise-m whitens: the same fit, std devs from the given sigma instead of the residual std
  // (which the three outliers inflate).
  const nlohmann::json known = jsonOf(calibrateFile(data, "--noise-m 0.002").result);
  const nlohmann::json scaled = jsonOf(calibrateFile(data).result);
  EXPECT_EQ(known.at("noise_m").get<double>(), 0.002);
  const double ratio = 0.002 / scaled.at("residual_std_m").get<double>();
  EXPECT_LT(ratio, 0.5);
  for (const auto& [name, estimate] : scaled.at("parameters").items()) {
    EXPECT_NEAR(value(known, name), estimate.at("value").get<double>(),
                1e-6 * std::abs(estimate.at("value").get<double>()));
    EXPECT_NEAR(stdOf(known, name) / estimate.at("std").get<double>(), ratio, 1e-3 * ratio) << name;
  }

  const CalibrateRun registration = calibrateFile(data, "--registration-only", kData + "/true_robot.yaml");
  const nlohmann::json reg = jsonOf(registration.result);
  EXPECT_EQ(reg.at("free_parameters").get<int>(), 6);
  EXPECT_TRUE(reg.at("parameters").empty());
  EXPECT_LT(reg.at("median_error_m").get<double>(), 1.25 * kMedianNormPerSigma * kNoiseM);
}

TEST(CliCalibrate, WhatTheDataCannotIdentifyIsWarnedNotGivenANumber) {
  // sPAM 3 never pressurised: its k_3, l_3_eq and psi_3 change nothing.
  const KinematicsModel truth(io::loadRobotYaml(kData + "/true_robot.yaml"));
  std::string csv = kHeader;
  for (int k = 0; k < 40; ++k) {
    const Pressures p(13.8 * ((k * 7) % 40) / 40.0, 13.8 * ((k * 13) % 40) / 40.0, 0.0);
    const Eigen::Vector3d tip = truth.tipPose(1.0, p).p_BaseTip_Base;
    csv += "1," + std::to_string(p[0]) + "," + std::to_string(p[1]) + ",0," + std::to_string(tip[0]) +
           "," + std::to_string(tip[1]) + "," + std::to_string(tip[2]) + "\n";
  }
  const CalibrateRun run = calibrateText(csv, "--base-frame");
  const nlohmann::json j = jsonOf(run.result);
  ASSERT_EQ(j.at("warnings").size(), 3u) << j.at("warnings");
  for (const nlohmann::json& w : j.at("warnings")) {
    EXPECT_NE(w.get<std::string>().find("spams[2]"), std::string::npos) << w;
  }
  for (const auto& [name, estimate] : j.at("parameters").items()) {
    EXPECT_EQ(estimate.at("std").is_null(), name.rfind("spams[2]", 0) == 0) << name;
  }
  EXPECT_TRUE(fileExists(run.output));  // still a usable fit of what the data show
}

// ---- bad input: exit 2, one message naming line and column (or key), nothing written ----

TEST(CliCalibrateBadInput, MissingColumn) {
  std::string csv = shippedSamples();
  csv.replace(0, kHeader.size() - 1, "alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m");
  const CalibrateRun run = calibrateText(csv);
  expectBadInput(run.result, {"samples.csv:1", "z_m"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, NaNInANumberField) {
  const CalibrateRun run = calibrateText(samplesWithLine(5, "1,2,3,4,0.1,nan,0.3"));
  expectBadInput(run.result, {"samples.csv:5:6", "y_m", "nan"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, TextInANumberField) {
  const CalibrateRun run = calibrateText(samplesWithLine(7, "1,2,three,4,0.1,0.2,0.3"));
  expectBadInput(run.result, {"samples.csv:7:3", "p2_kpa", "three"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, NegativePressureNamesLineAndColumn) {
  const CalibrateRun run = calibrateText(samplesWithLine(4, "1,2,-3,4,0.1,0.2,0.3"));
  expectBadInput(run.result, {"samples.csv:4", "p2_kpa"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, FewerSamplesThanParameters) {
  const CalibrateRun run = calibrateText(firstRows(12));
  expectBadInput(run.result, {"samples.csv", "12 samples", "16 free parameters"});
  expectNothingWritten(run);
  expectBadInput(calibrateText(kHeader).result, {"0 samples"});  // a header alone
}

TEST(CliCalibrateBadInput, AllSamplesAtOnePressure) {
  std::string csv = kHeader;
  for (int k = 0; k < 30; ++k) csv += "1,2,3,4," + std::to_string(0.1 + 1e-4 * k) + ",0.2,0.3\n";
  const CalibrateRun run = calibrateText(csv);
  expectBadInput(run.result, {"samples.csv", "p1_kpa,p2_kpa,p3_kpa", "same pressures", "nothing to identify"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, RobotFileThatFailsValidation) {
  std::string robot = testing::readFile(kNominal);
  const std::string from = "equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}  # psi_i";
  ASSERT_NE(robot.find(from), std::string::npos);
  robot.replace(robot.find(from), from.size(), "equilibrium_length_m: 0.5, stiffness_per_kpa_n_per_m: 15.0}  # psi_i");
  const std::string path = freshDir("robot") + "/robot.yaml";
  testing::writeFile(path, robot);
  const CalibrateRun run = calibrateFile(kData + "/samples.csv", "", path);
  expectBadInput(run.result, {"robot.yaml:13", "spams[0].equilibrium_length_m"});
  expectNothingWritten(run);
}

TEST(CliCalibrateBadInput, BadOptionsAndMissingFiles) {
  const std::string data = kData + "/samples.csv";
  for (const char* extra : {"--loss l2", "--holdout 1.5", "--noise-m -1", "--loss-scale-m 0"}) {
    const CalibrateRun run = calibrateFile(data, extra);
    const std::string flag(extra, std::string(extra).find(' '));
    expectBadInput(run.result, {flag});
    expectNothingWritten(run);
  }
  expectBadInput(vine("calibrate --robot " + kNominal + " --data " + data), {"--output"});
  const CalibrateRun missing = calibrateFile(kData + "/no_such.csv");
  expectBadInput(missing.result, {"no_such.csv"});
  expectNothingWritten(missing);
}

TEST(CliCalibrateBadInput, CurvatureAndGrowthData) {
  const std::string dir = freshDir("badcurv");
  testing::writeFile(dir + "/missing.csv", "pressure_kpa\n1\n2\n3\n");
  expectBadInput(vine("calibrate curvature --data " + dir + "/missing.csv"), {"missing.csv:1", "curvature_per_m"});
  testing::writeFile(dir + "/one.csv", "pressure_kpa,curvature_per_m\n3,1\n3,1.1\n3,0.9\n");
  expectBadInput(vine("calibrate curvature --data " + dir + "/one.csv"), {"one.csv", "pressure_kpa", "nothing to identify"});
  testing::writeFile(dir + "/neg.csv", "pressure_kpa,curvature_per_m\n1,1\n-2,1.5\n3,2\n");
  expectBadInput(vine("calibrate curvature --data " + dir + "/neg.csv --plot " + dir + "/f.png"),
                 {"neg.csv:3", "pressure_kpa"});
  EXPECT_FALSE(fileExists(dir + "/f.png"));
  testing::writeFile(dir + "/negk.csv", "pressure_kpa,curvature_per_m\n1,1\n2,-1.5\n3,2\n");
  expectBadInput(vine("calibrate curvature --data " + dir + "/negk.csv --plot " + dir + "/f.png"),
                 {"negk.csv:3", "curvature_per_m", ">= 0"});
  EXPECT_FALSE(fileExists(dir + "/f.png"));
  testing::writeFile(dir + "/growth.csv", "pressure_kpa,length_m,x_m,y_m\n1,0.04,0.04,0\n1,abc,0.08,0.001\n");
  expectBadInput(vine("calibrate growth --data " + dir + "/growth.csv --output " + dir + "/c.csv"),
                 {"growth.csv:3:2", "length_m"});
  EXPECT_FALSE(fileExists(dir + "/c.csv"));
}

}  // namespace
}  // namespace vine
