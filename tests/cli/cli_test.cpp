// `vine kinematics ...` used as a user would: JSON and CSV out, exit status 2 with one
// message naming file and key (or line and column) on every kind of bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/run_command.hpp"
#include "support/test_helpers.hpp"
#include "vine/io/csv.hpp"
#include "vine/kinematics.hpp"

namespace vine {
namespace {

using testing::CommandResult;
using testing::runCommand;

const std::string kVine = VINE_CLI;
const std::string kRobot = std::string(VINE_SOURCE_DIR) + "/config/robot.yaml";

CommandResult vine(const std::string& args) { return runCommand(kVine + " " + args); }

std::string robotWith(const std::string& from, const std::string& to, const std::string& name) {
  std::string text = testing::readFile(kRobot);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  const std::string path = testing::makeTemporaryDirectory("robot") + "/" + name;
  testing::writeFile(path, text);
  return path;
}

void expectBadInput(const CommandResult& r, const std::string& message_part) {
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find(message_part), std::string::npos) << "stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // One message: a single line.
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(CliKinematics, ForwardKinematicsPrintsOneJsonObject) {
  const CommandResult r = vine("kinematics fk --robot " + kRobot + " --alpha 0.8 --pressures 3,1,0.5");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const KinematicsModel model(RobotParameters::paperDefault());
  const ArcParameters arc = model.arcParameters(0.8, Pressures(3, 1, 0.5));
  const TipPose pose = model.tipPose(0.8, Pressures(3, 1, 0.5));
  EXPECT_EQ(j.at("phi_rad").get<double>(), arc.phi_rad);  // exact: round-trip precision
  EXPECT_EQ(j.at("theta_rad").get<double>(), arc.theta_rad);
  EXPECT_EQ(j.at("length_m").get<double>(), arc.length_m);
  EXPECT_EQ(j.at("spam_lengths_m").size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(j.at("tip_position_m")[i].get<double>(), pose.p_BaseTip_Base[i]);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(j.at("tip_rotation")[i][k].get<double>(), pose.R_BaseTip(i, k));
  }
}

TEST(CliKinematics, JacobianPrintsSixRowsOfFour) {
  const CommandResult r = vine("kinematics jacobian --robot " + kRobot + " --alpha 1 --pressures 0,0,0");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out).at("jacobian");
  ASSERT_EQ(j.size(), 6u);
  const PhysicalJacobian J = KinematicsModel(RobotParameters::paperDefault()).physicalJacobian(1, Pressures::Zero());
  for (int row = 0; row < 6; ++row) {
    ASSERT_EQ(j[row].size(), 4u);
    for (int col = 0; col < 4; ++col) EXPECT_EQ(j[row][col].get<double>(), J(row, col));
  }
}

TEST(CliKinematics, BatchMatchesSingleCallsExactly) {
  const std::string dir = testing::makeTemporaryDirectory("batch");
  testing::writeFile(dir + "/in.csv", "alpha,p1_kpa,p2_kpa,p3_kpa\n1,0,0,0\n0.3,13.8,0,2.5\n0.75,1.24,0.1,0.01\n");
  const CommandResult r = vine("kinematics fk --robot " + kRobot + " --input " + dir + "/in.csv --output " + dir + "/out.csv");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const io::NumericTable out = io::readNumericCsv(
      dir + "/out.csv", {"alpha", "p1_kpa", "p2_kpa", "p3_kpa", "phi_rad", "theta_rad", "length_m", "x_m", "y_m", "z_m"});
  ASSERT_EQ(out.rows(), 3u);
  const KinematicsModel model(RobotParameters::paperDefault());
  for (std::size_t row = 0; row < 3; ++row) {
    const Pressures p(out.at(row, 1), out.at(row, 2), out.at(row, 3));
    const ArcParameters arc = model.arcParameters(out.at(row, 0), p);
    const TipPose pose = model.tipPose(out.at(row, 0), p);
    EXPECT_EQ(out.at(row, 4), arc.phi_rad);
    EXPECT_EQ(out.at(row, 5), arc.theta_rad);
    EXPECT_EQ(out.at(row, 6), arc.length_m);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out.at(row, 7 + k), pose.p_BaseTip_Base[k]);
  }
}

TEST(CliKinematics, StreamAnswersEachRowAsTheBatchDoes) {
  const std::string dir = testing::makeTemporaryDirectory("fkstream");
  const std::string rows = "alpha,p1_kpa,p2_kpa,p3_kpa\n0.8,3,1,0.5\n1,0,0,0\n0.5,13.8,0,2\n";
  testing::writeFile(dir + "/in.csv", rows);
  ASSERT_EQ(vine("kinematics fk --robot " + kRobot + " --input " + dir + "/in.csv --output " + dir + "/batch.csv").exit_status, 0);
  const CommandResult stream = runCommand(kVine + " kinematics fk --robot " + kRobot + " --input - --output - < " + dir + "/in.csv");
  EXPECT_EQ(stream.exit_status, 0) << stream.err;
  EXPECT_EQ(stream.out, testing::readFile(dir + "/batch.csv"));
  const CommandResult bad = runCommand("printf 'alpha,p1_kpa,p2_kpa,p3_kpa\\n1,0,0,0\\n1,nan,0,0\\n' | " + kVine +
                                       " kinematics fk --robot " + kRobot + " --input - --output -");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.err.find("stdin:3:2: p1_kpa: 'nan' is not a finite number"), std::string::npos) << bad.err;
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --input - --output " + dir + "/x.csv"), "--input - and --output - go together");
}

TEST(CliKinematics, WorkspaceWritesCsvPlyAndPicture) {
  const std::string dir = testing::makeTemporaryDirectory("ws");
  const std::string robot_2m = std::string(VINE_SOURCE_DIR) + "/config/robots/robot_2m.yaml";
  CommandResult r = vine("kinematics workspace --robot " + robot_2m + " --samples 5000 --output " + dir + "/ws.csv --plot " + dir + "/ws.png");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const io::NumericTable t = io::readNumericCsv(dir + "/ws.csv", {"alpha", "p1_kpa", "p2_kpa", "p3_kpa", "x_m", "y_m", "z_m"});
  EXPECT_EQ(t.rows(), 5000u);
  const std::string png = testing::readFile(dir + "/ws.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  r = vine("kinematics workspace --robot " + robot_2m + " --samples 100 --alpha 1 --output " + dir + "/ws.ply");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::string ply = testing::readFile(dir + "/ws.ply");
  EXPECT_EQ(ply.rfind("ply\nformat ascii 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("element vertex 100\n"), std::string::npos);
  EXPECT_EQ(std::count(ply.begin(), ply.end(), '\n'), 100 + 9);
}

TEST(CliKinematics, CurvatureReportsEq52Coefficients) {
  const CommandResult r = vine("kinematics curvature --robot " + kRobot + " --spam 2 --points 5");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto c = KinematicsModel(RobotParameters::paperDefault()).curvatureCoefficients(1);
  EXPECT_EQ(j.at("k1_per_m_kpa").get<double>(), c.k1_per_m_kpa);
  EXPECT_EQ(j.at("samples").size(), 5u);
}

TEST(CliKinematics, HelpExitsZero) {
  const CommandResult r = vine("kinematics fk --help");
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_NE(r.out.find("--pressures"), std::string::npos);
}

TEST(CliKinematicsBadInput, RobotFileProblemsNameFileAndKey) {
  struct Case { const char* from; const char* to; const char* message; };
  const Case cases[] = {
      {"  axial_stiffness_n_per_m: 500.0      # K\n", "", "missing key 'backbone.axial_stiffness_n_per_m'"},
      {"  alpha_min: 0.05", "  alpha_min: 0.05\n  colour: 3", "unknown key 'limits.colour'"},
      {"bending_stiffness_nm_per_rad: 0.045", "bending_stiffness_nm_per_rad: -0.045", ":11: backbone.bending_stiffness_nm_per_rad: must be finite and > 0"},
      {"diameter_m: 0.048", "diameter_m: 0", ":8: backbone.diameter_m: must be finite and > 0"},
      {"max_pressure_kpa: 13.8", "max_pressure_kpa: .inf", "limits.max_pressure_kpa: must be finite"},
      {"{angle_deg: 90.0, equilibrium_length_m: 0.357", "{angle_deg: 90.0, equilibrium_length_m: 0.5", "spams[0].equilibrium_length_m: must be < backbone.equilibrium_length_m"},
      {"  - {angle_deg: 330.0, equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}\n", "", "spams: must be a list of exactly 3 sPAMs (found 2)"},
  };
  for (const Case& c : cases) {
    const std::string path = robotWith(c.from, c.to, "robot.yaml");
    SCOPED_TRACE(c.message);
    expectBadInput(vine("kinematics fk --robot " + path + " --alpha 1 --pressures 0,0,0"), path);
    expectBadInput(vine("kinematics jacobian --robot " + path + " --alpha 1 --pressures 0,0,0"), c.message);
  }
  expectBadInput(vine("kinematics fk --robot /no/such/robot.yaml"), "/no/such/robot.yaml: cannot open");
}

TEST(CliKinematicsBadInput, JointsOutsideLimits) {
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --pressures 0,14,0"), "p2_kpa: 14 is outside [0, 13.8] kPa");
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --pressures 0,-1,0 --extrapolate"), "never negative");
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --alpha 1.2"), "alpha: 1.2 is outside [0.05, 1]");
  expectBadInput(vine("kinematics jacobian --robot " + kRobot + " --pressures 1,2"), "--pressures: expected three pressures");
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --pressures 1,x,2"), "--pressures: p2 'x' is not a number");
  const CommandResult beyond = vine("kinematics fk --robot " + kRobot + " --alpha 1.2 --pressures 0,20,0 --extrapolate");
  EXPECT_EQ(beyond.exit_status, 0) << beyond.err;
}

TEST(CliKinematicsBadInput, MalformedCsvRowsNameLineAndColumnAndWriteNothing) {
  const std::string dir = testing::makeTemporaryDirectory("badcsv");
  struct Case { const char* text; const char* message; };
  const Case cases[] = {
      {"alpha,p1_kpa,p2_kpa,p3_kpa\n1,0,0,0\n1,0,abc,0\n", "in.csv:3:3: p2_kpa: 'abc' is not a finite number"},
      {"alpha,p1_kpa,p2_kpa,p3_kpa\n1,0,0\n", "in.csv:2:4: expected 4 fields, found 3"},
      {"alpha,p1_kpa,p2_kpa\n1,0,0\n", "in.csv:1: missing column 'p3_kpa'"},
      {"alpha,p1_kpa,p2_kpa,p3_kpa\n1,0,0,0\n0.5,0,20,0\n", "in.csv:3: p2_kpa: 20 is outside [0, 13.8] kPa"},
      {"alpha,p1_kpa,p2_kpa,p3_kpa\n1,nan,0,0\n", "in.csv:2:2: p1_kpa: 'nan' is not a finite number"},
  };
  for (const Case& c : cases) {
    testing::writeFile(dir + "/in.csv", c.text);
    expectBadInput(vine("kinematics fk --robot " + kRobot + " --input " + dir + "/in.csv --output " + dir + "/out.csv"), c.message);
    EXPECT_FALSE(testing::fileExists(dir + "/out.csv"));
    EXPECT_FALSE(testing::fileExists(dir + "/out.csv.tmp"));
  }
  expectBadInput(vine("kinematics workspace --robot " + kRobot + " --samples 10 --output " + dir + "/ws.txt"), "must end in .csv or .ply");
  expectBadInput(vine("kinematics workspace --robot " + kRobot + " --samples 0 --output " + dir + "/ws.csv"), "samples: must be > 0");
  EXPECT_FALSE(testing::fileExists(dir + "/ws.csv"));
  expectBadInput(vine("kinematics fk --robot " + kRobot + " --bogus"), "--bogus");
}

TEST(CliBadInput, UnknownCommandIsNamedWithTheClosestOne) {
  expectBadInput(vine("kinematik fk"), "vine: unknown command 'kinematik' (did you mean 'kinematics'?)");
  expectBadInput(vine("kinematik"), "vine: unknown command 'kinematik' (did you mean 'kinematics'?)");
  expectBadInput(vine("kinematics fkk --robot " + kRobot), "vine kinematics: unknown command 'fkk' (did you mean 'fk'?)");
  expectBadInput(vine("zzzzzz"), "vine: unknown command 'zzzzzz'");
  EXPECT_EQ(vine("zzzzzz").err.find("did you mean"), std::string::npos);
}

TEST(CliBadInput, MisspelledRobotKeyIsNamedBesideTheMissingOne) {
  const std::string path = robotWith("  bending_stiffness_nm_per_rad:", "  bending_stifness_nm_per_rad:", "typo.yaml");
  expectBadInput(vine("kinematics fk --robot " + path),
                 "missing key 'backbone.bending_stiffness_nm_per_rad': unknown key 'backbone.bending_stifness_nm_per_rad' "
                 "instead (did you mean 'bending_stiffness_nm_per_rad'?)");
}

TEST(CliBadInput, GrowRateMustBeAFiniteNumber) {
  expectBadInput(vine("op grow --rate nan --lcm-url memq://"), "grow: --rate must be a finite number");
  expectBadInput(vine("op grow --rate -1 --lcm-url memq://"), "grow: --rate must be >= 0");
  expectBadInput(vine("op grow --rate 0.01 --duration inf --lcm-url memq://"), "grow: --duration must be a finite number");
}

}  // namespace
}  // namespace vine
